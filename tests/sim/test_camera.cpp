// The nadir camera: pinhole geometry against hand-computed pixel positions,
// footprint and black fraction at the terrain edge, determinism, a golden
// frame of the shipped scenario, and visible detail near the ground.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <utility>

#include "common/sha256.hpp"
#include "sim/camera.hpp"
#include "sim/scenario.hpp"
#include "sim/terrain.hpp"

namespace jezero::sim {
namespace {

CameraParams camera_params() {
  CameraParams p;
  p.focal_length_mm = 35.0;
  p.sensor_size_mm = 36.0;
  p.image_px = 24;
  p.render_px = 48;
  p.lost_black_fraction = 0.2;
  return p;
}

// Flat grey ground (height 0), extent [-half, half]^2, with a white square
// [x0, x1] x [y0, y1]; no procedural detail.
Terrain marker_terrain(double half, double spacing, double x0, double x1, double y0, double y1) {
  TerrainGrid g;
  g.nx = g.ny = static_cast<int>(std::lround(2.0 * half / spacing)) + 1;
  g.x0_m = g.y0_m = -half;
  g.spacing_m = spacing;
  const std::size_t n = static_cast<std::size_t>(g.nx) * g.ny;
  g.height_m.assign(n, 0.0F);
  g.rgba.resize(4 * n);
  for (int j = 0; j < g.ny; ++j) {
    for (int i = 0; i < g.nx; ++i) {
      const double x = g.x0_m + i * spacing;
      const double y = g.y0_m + j * spacing;
      const bool on = x >= x0 && x <= x1 && y >= y0 && y <= y1;
      const std::size_t k = static_cast<std::size_t>(i) + static_cast<std::size_t>(j) * g.nx;
      const std::uint8_t v = on ? 250 : 50;
      g.rgba[4 * k] = g.rgba[4 * k + 1] = g.rgba[4 * k + 2] = v;
      g.rgba[4 * k + 3] = 255;
    }
  }
  return Terrain::from_grid(std::move(g), SurfaceDetail{false, 0, 0.0});
}

// Centroid (column, row in pixel-index units) and area (px^2) of the
// brightness above the background.
struct Blob {
  double col, row, area;
};
Blob blob(const cv::Mat& img, double background, double marker) {
  double s = 0.0, sc = 0.0, sr = 0.0;
  for (int r = 0; r < img.rows; ++r) {
    for (int c = 0; c < img.cols; ++c) {
      const double w = (img.at<cv::Vec3b>(r, c)[1] - background) / (marker - background);
      s += w;
      sc += w * c;
      sr += w * r;
    }
  }
  return {sc / s, sr / s, s};
}

void expect_marker_where_pinhole_puts_it(double z, double half, double spacing, double x0,
                                         double x1, double y0, double y1, double cam_x,
                                         double cam_y) {
  const Terrain t = marker_terrain(half, spacing, x0, x1, y0, y1);
  Camera cam(camera_params(), t);
  cv::Mat img;
  const double black = cam.render({cam_x, cam_y, z}, img);
  EXPECT_EQ(black, 0.0);
  const double foot = 2.0 * z * 18.0 / 35.0;  // m
  const double px = foot / 24.0;              // m per output pixel
  // Pixel c spans [c, c + 1) px from the west edge; row r from the north edge.
  const double col = ((0.5 * (x0 + x1)) - (cam_x - 0.5 * foot)) / px - 0.5;
  const double row = ((cam_y + 0.5 * foot) - 0.5 * (y0 + y1)) / px - 0.5;
  const Blob b = blob(img, 50.0, 250.0);
  EXPECT_NEAR(b.col, col, 0.25) << "z " << z;
  EXPECT_NEAR(b.row, row, 0.25) << "z " << z;
  // Posts on [x0, x1] are white and colours are bilinear between posts, so
  // the square's effective width is one spacing more.
  const double area = (x1 - x0 + spacing) * (y1 - y0 + spacing) / (px * px);
  EXPECT_NEAR(b.area, area, 0.08 * area) << "z " << z;
}

TEST(Camera, MarkerAppearsWherePinholePutsItAt1200m) {
  // 100 m x 150 m marker north-east of the target, 5 m posts.
  expect_marker_where_pinhole_puts_it(1200.0, 2000.0, 5.0, 100.0, 200.0, 150.0, 300.0, 0.0, 0.0);
}

TEST(Camera, MarkerAppearsWherePinholePutsItAt50m) {
  // 6 m x 4 m marker south-west of the camera, 0.5 m posts; camera off the origin.
  expect_marker_where_pinhole_puts_it(50.0, 100.0, 0.5, -12.0, -6.0, -9.0, -5.0, 3.0, 2.0);
}

// Flat grey ground with the procedural detail on; `contrast` sets the
// landing-site rings (0: none).
Terrain ringed_terrain(double contrast) {
  Terrain flat = marker_terrain(400.0, 4.0, 0.0, -1.0, 0.0, -1.0);
  TerrainGrid g = flat.grid();
  return Terrain::from_grid(std::move(g), SurfaceDetail{true, 5, 0.0, contrast, 3000.0});
}

// The view from 100 m above the target without rings (first) and with
// contrast 0.3 (second).
std::pair<cv::Mat, cv::Mat> views_over_the_rings() {
  Camera plain(camera_params(), ringed_terrain(0.0));
  Camera ringed(camera_params(), ringed_terrain(0.3));
  std::pair<cv::Mat, cv::Mat> v;
  plain.render({0.0, 0.0, 100.0}, v.first);
  ringed.render({0.0, 0.0, 100.0}, v.second);
  return v;
}

TEST(Camera, LandingSiteRingsAreBrightAtPowersOfTwoMetres) {
  // At 100 m one output pixel is 4.29 m; pixel (row 11, column 19) is
  // centred 32.3 m from the target (log2 r = 5.0: a bright ring), column 22
  // 45.1 m (log2 r = 5.5: between rings). Green carries no tint.
  const auto views = views_over_the_rings();
  const cv::Mat &a = views.first, &b = views.second;
  const auto ratio = [&](int row, int col) {
    return static_cast<double>(b.at<cv::Vec3b>(row, col)[1]) / a.at<cv::Vec3b>(row, col)[1];
  };
  EXPECT_GT(ratio(11, 19), 1.15);
  EXPECT_LT(ratio(11, 22), 0.85);
  // The rings are centred on the target: the same radius west of it agrees.
  EXPECT_NEAR(ratio(11, 4), ratio(11, 19), 0.08);
}

TEST(Camera, LandingSiteRingsFinerThanAPixelFadeToTheMean) {
  // Within a few pixels of the target the rings are narrower than a pixel:
  // drawn, they would alias into noise, so there the view is unchanged.
  const auto views = views_over_the_rings();
  const cv::Mat &a = views.first, &b = views.second;
  for (int row = 11; row <= 12; ++row) {
    for (int col = 11; col <= 12; ++col) {
      EXPECT_EQ(a.at<cv::Vec3b>(row, col), b.at<cv::Vec3b>(row, col)) << row << " " << col;
    }
  }
}

TEST(Camera, FootprintIsTwiceAltitudeTimesHalfSensorOverFocal) {
  const Terrain t = marker_terrain(100.0, 10.0, 0.0, 0.0, 0.0, 0.0);
  const Camera cam(camera_params(), t);
  EXPECT_DOUBLE_EQ(cam.footprint_m(1200.0), 2.0 * 1200.0 * 18.0 / 35.0);
}

TEST(Camera, BlackFractionMeasuresTheViewBeyondTheEdge) {
  const Terrain t = marker_terrain(2000.0, 10.0, 0.0, 0.0, 0.0, 0.0);
  Camera cam(camera_params(), t);
  cv::Mat img;
  const double foot = 2.0 * 1200.0 * 18.0 / 35.0;
  // Half the view beyond the east edge, then a quarter, then a quarter of
  // each of two edges (the corner: 1 - 3/4 * 3/4 black).
  EXPECT_NEAR(cam.render({2000.0, 0.0, 1200.0}, img), 0.5, 1.0 / 24.0 + 1e-9);
  // West half terrain, east half black (the column at the edge may be either).
  for (int c = 0; c < 24; ++c) {
    const cv::Vec3b v = img.at<cv::Vec3b>(5, c);
    if (c <= 10) {
      EXPECT_NE(v, cv::Vec3b(0, 0, 0)) << c;
    } else if (c >= 13) {
      EXPECT_EQ(v, cv::Vec3b(0, 0, 0)) << c;
    }
  }
  EXPECT_NEAR(cam.render({2000.0 - 0.25 * foot, 0.0, 1200.0}, img), 0.25, 1.0 / 24.0 + 1e-9);
  EXPECT_NEAR(cam.render({-2000.0 + 0.25 * foot, 2000.0 - 0.25 * foot, 1200.0}, img), 1.0 - 0.5625,
              2.0 / 24.0);
  EXPECT_EQ(cam.render({10000.0, 0.0, 1200.0}, img), 1.0);
  EXPECT_EQ(cam.render({0.0, 0.0, 1200.0}, img), 0.0);
}

// The shipped scenario's terrain, generated once for the suite.
class ShippedCamera : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    scenario_ = std::make_unique<Scenario>(load_scenario(JEZERO_SOURCE_DIR "/configs/jezero.toml"));
    terrain_ = std::make_unique<Terrain>(Terrain::from_scenario(*scenario_));
  }
  static void TearDownTestSuite() {
    terrain_.reset();
    scenario_.reset();
  }
  static std::string bytes(const cv::Mat& m) {
    EXPECT_TRUE(m.isContinuous());
    return std::string(reinterpret_cast<const char*>(m.data), m.total() * m.elemSize());
  }
  static double stddev(const cv::Mat& m) {
    cv::Scalar mean, sd;
    cv::meanStdDev(m.reshape(1), mean, sd);
    return sd[0];
  }
  static std::unique_ptr<Scenario> scenario_;
  static std::unique_ptr<Terrain> terrain_;
};
std::unique_ptr<Scenario> ShippedCamera::scenario_;
std::unique_ptr<Terrain> ShippedCamera::terrain_;

TEST_F(ShippedCamera, OutputIsImagePxRgbContiguous) {
  Camera cam(scenario_->camera, *terrain_);
  cv::Mat img;
  cam.render({0.0, 0.0, 1500.0}, img);
  EXPECT_EQ(img.type(), CV_8UC3);
  EXPECT_EQ(img.rows, scenario_->camera.image_px);
  EXPECT_EQ(img.cols, scenario_->camera.image_px);
  EXPECT_TRUE(img.isContinuous());
  // Orange: red over green over blue on average.
  const cv::Scalar m = cv::mean(img);
  EXPECT_GT(m[0], m[1]);
  EXPECT_GT(m[1], m[2]);
}

TEST_F(ShippedCamera, SameStateGivesSameBytesAcrossFramesAndCameras) {
  Camera a(scenario_->camera, *terrain_);
  Camera b(scenario_->camera, *terrain_);
  cv::Mat ia, ib, ic, other;
  const Eigen::Vector3d p(321.5, -654.25, 843.0);
  a.render(p, ia);
  b.render({0.0, 0.0, 5.0}, other);  // b's context in between
  a.render({100.0, 100.0, 30.0}, other);
  a.render(p, ic);
  b.render(p, ib);
  EXPECT_EQ(bytes(ia), bytes(ic));
  EXPECT_EQ(bytes(ia), bytes(ib));
  // A moved camera keeps rendering the same.
  Camera moved = std::move(a);
  moved.render(p, ic);
  EXPECT_EQ(bytes(ia), bytes(ic));
}

TEST_F(ShippedCamera, GoldenFrame) {
  // Regenerate with: the same render, print sha256_hex(bytes(img)); it pins the
  // synthetic terrain of configs/jezero.toml, the shaders and llvmpipe.
  Camera cam(scenario_->camera, *terrain_);
  cv::Mat img;
  cam.render({250.0, -120.0, 1200.0}, img);
  EXPECT_EQ(sha256_hex(bytes(img)),
            "9ed95a554ed466d5ea0c16d0d121224f0528ed88c2764f0f58a213a30b741532");
}

TEST_F(ShippedCamera, DetailIsVisibleAndMovesWithTheGroundNearTheSurface) {
  Camera cam(scenario_->camera, *terrain_);
  cv::Mat img, moved;
  for (double z : {1.0, 5.0}) {
    cam.render({40.0, 30.0, z}, img);
    EXPECT_GT(stddev(img), 4.0) << "z " << z;
  }
  // At 5 m a pixel is 0.21 m: 0.2 m east shifts the view by about one pixel.
  cam.render({40.0, 30.0, 5.0}, img);
  cam.render({40.2, 30.0, 5.0}, moved);
  cv::Mat diff;
  cv::absdiff(img, moved, diff);
  EXPECT_GT(cv::mean(diff)[0], 1.0);
  // ... and the shifted image matches the first one shifted by a column (the
  // detail is anchored to the ground, not to the camera).
  cv::Mat a = img.colRange(1, 24), b = moved.colRange(0, 23), d2;
  cv::absdiff(a, b, d2);
  EXPECT_LT(cv::mean(d2)[0], cv::mean(diff)[0]);
}

}  // namespace
}  // namespace jezero::sim
