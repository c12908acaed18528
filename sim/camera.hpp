#pragma once
// The lander's nadir camera (paper Sec. 3.1.1): a pinhole looking straight
// down, rendered offscreen by OSMesa (llvmpipe, one thread) at render_px and
// area-averaged to image_px with OpenCV. Only the terrain patch inside the
// view is drawn, at a level of detail chosen by altitude, so a frame costs
// about the same at every altitude (docs/terrain-and-camera.md).
#include <Eigen/Core>
#include <memory>
#include <opencv2/core.hpp>

#include "sim/scenario.hpp"
#include "sim/terrain.hpp"

namespace jezero::sim {

// m, width of the ground seen at distance `distance_m` below a camera with
// optics `c`.
double footprint_m(const CameraParams& c, double distance_m);

// Whether the target (the origin, ground height 0) lies inside the nadir view
// from p_m: |p_xy| within half the footprint at height p_z, on both axes.
bool sees_target(const CameraParams& c, const Eigen::Vector3d& p_m);

class Camera {
 public:
  // Creates its own OSMesa context and uploads the terrain. Keeps a copy of
  // `t` (Terrain shares its grid), so `t` may go away afterwards. Sets
  // LP_NUM_THREADS=1 unless the environment already sets it (llvmpipe reads it
  // when the first context of the process is made).
  Camera(const CameraParams& p, const Terrain& t);
  ~Camera();
  Camera(Camera&&) noexcept;
  Camera& operator=(Camera&&) noexcept;
  Camera(const Camera&) = delete;
  Camera& operator=(const Camera&) = delete;

  // Renders the nadir view from pos_m (target frame: x east, y north, z up,
  // m) into out (CV_8UC3, RGB, image_px x image_px, continuous; row 0 is the
  // north edge, column 0 the west edge). Returns the fraction of pure black
  // (0,0,0) pixels of out: the part of the view beyond the terrain.
  double render(const Eigen::Vector3d& pos_m, cv::Mat& out);
  // The render_px x render_px RGB frame of the last render (before averaging).
  cv::Mat last_full_frame() const;

  // m, width of the ground seen at distance `distance_m` below the camera.
  double footprint_m(double distance_m) const;
  const CameraParams& params() const { return params_; }

 private:
  struct Impl;
  CameraParams params_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace jezero::sim
