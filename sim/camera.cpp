#include "sim/camera.hpp"

#define GL_GLEXT_PROTOTYPES 1
#include <GL/gl.h>
#include <GL/glext.h>
#include <GL/osmesa.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <numbers>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "sim/camera_shaders.hpp"
#include "sim/terrain_surface.hpp"

namespace jezero::sim {
namespace {

// Vertices per side of the drawn patch: the level of detail is the finest
// whose patch covering the view fits in this many posts. Colour comes from
// textures, geometry only gives parallax, so few large triangles suffice (at
// 1500 m: 224 m posts; llvmpipe shades 4x4 blocks, so small triangles cost
// more than pixels).
constexpr int kGridMax = 9;
// Posts per side of the tiles whose height range bounds near / far planes.
constexpr int kTile = 32;
// Side of the tileable detail-noise texture, texels.
constexpr int kNoisePx = 256;
// m, periods of the two detail-noise layers: 16 m down to 25 cm, then 1 m
// down to 1.6 cm (each layer holds 4 to 64 cycles per period).
constexpr double kNoisePeriod1 = 64.0;
constexpr double kNoisePeriod2 = 4.0;
constexpr double kNoiseAmp = 0.6;
constexpr double kNoiseAngle1 = 17.0;  // deg
constexpr double kNoiseAngle2 = 61.0;  // deg
// Boulders: one candidate per cell; radii from a power law.
constexpr double kBoulderCell = 12.0;  // m
constexpr double kBoulderRmin = 0.2;   // m
constexpr double kBoulderRmax = 1.8;   // m
// cumulative N(>r) ~ r^-2 (the shader inverts it with one inversesqrt)
// Boulders are drawn while the largest spans this many render pixels or more
// (fainter ones would only cost time: their coverage fades as (2r/px)^2).
constexpr double kBoulderMinPx = 0.5;
// Sun of the baked hillshade (terrain_surface.cpp): azimuth 250 deg, 35 deg up.
constexpr double kSunAz = 250.0 * std::numbers::pi / 180.0;
constexpr double kSunEl = 35.0 * std::numbers::pi / 180.0;

struct Level {
  int nx, ny;      // posts
  int step;        // level-0 posts per post
  GLuint texture;  // R32F heights
};

GLuint compile(GLenum kind, const char* src) {
  const GLuint s = glCreateShader(kind);
  glShaderSource(s, 1, &src, nullptr);
  glCompileShader(s);
  GLint ok = 0;
  glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[4096];
    glGetShaderInfoLog(s, sizeof(log), nullptr, log);
    throw std::runtime_error(std::string("camera shader: ") + log);
  }
  return s;
}

// Tileable fBm: lattice of each octave wraps at its frequency.
std::vector<std::uint8_t> make_noise(std::uint64_t seed, float& mean) {
  std::vector<double> v(static_cast<std::size_t>(kNoisePx) * kNoisePx, 0.0);
  double amp = 1.0;
  double total = 0.0;
  for (int f = 4; f <= 64; f *= 2) {
    const double per = static_cast<double>(kNoisePx) / f;
    for (int y = 0; y < kNoisePx; ++y) {
      for (int x = 0; x < kNoisePx; ++x) {
        const double u = x / per;
        const double w = y / per;
        const int iu = static_cast<int>(u);
        const int iw = static_cast<int>(w);
        const double tu = (u - iu) * (u - iu) * (3 - 2 * (u - iu));
        const double tw = (w - iw) * (w - iw) * (3 - 2 * (w - iw));
        const auto g = [&](int a, int b) {
          return static_cast<double>(
                     surface::hash(a % f, b % f, seed + static_cast<std::uint64_t>(f)) >> 11) *
                 0x1.0p-53;
        };
        const double a = g(iu, iw) + (g(iu + 1, iw) - g(iu, iw)) * tu;
        const double b = g(iu, iw + 1) + (g(iu + 1, iw + 1) - g(iu, iw + 1)) * tu;
        v[static_cast<std::size_t>(x) + static_cast<std::size_t>(y) * kNoisePx] +=
            amp * (a + (b - a) * tw);
      }
    }
    total += amp;
    amp *= 0.85;
  }
  std::vector<std::uint8_t> out(v.size());
  double sum = 0.0;
  for (std::size_t k = 0; k < v.size(); ++k) {
    // Stretch the sum (which clusters near 0.5) to use the 8 bits.
    const double s = std::clamp(0.5 + 2.2 * (v[k] / total - 0.5), 0.0, 1.0);
    out[k] = static_cast<std::uint8_t>(std::lround(255.0 * s));
    sum += out[k];
  }
  mean = static_cast<float>(sum / static_cast<double>(v.size()) / 255.0);
  return out;
}

}  // namespace

struct Camera::Impl {
  Terrain terrain;
  int render_px;
  int image_px;
  double tan_half;  // half sensor / focal length
  OSMesaContext ctx = nullptr;
  std::vector<std::uint8_t> buffer;  // RGBA render_px^2, row 0 = north
  GLuint programs[3] = {0, 0, 0};
  GLuint current = 0;  // program of this frame
  GLuint vao = 0, ibo = 0;
  std::vector<GLuint> colour, noise;  // one texture per mip level
  std::vector<Level> levels;
  std::vector<std::size_t> ibo_offset;  // bytes, per patch width (posts)
  float noise_mean = 0.5F;
  int tiles_x = 0, tiles_y = 0;
  std::vector<float> tile_lo, tile_hi;  // m, height range per tile
  cv::Mat small_rgba;

  Impl(const CameraParams& p, const Terrain& t)
      : terrain(t),
        render_px(p.render_px),
        image_px(p.image_px),
        tan_half(0.5 * p.sensor_size_mm / p.focal_length_mm) {
    if (p.render_px < p.image_px || p.image_px < 1 || !(p.focal_length_mm > 0) ||
        !(p.sensor_size_mm > 0)) {
      throw std::invalid_argument("CameraParams: need render_px >= image_px >= 1, positive optics");
    }
    // llvmpipe takes its thread count when the first context is made; the
    // trainer runs the env on one core beside the learner.
    setenv("LP_NUM_THREADS", "1", 0);
    const int attribs[] = {OSMESA_FORMAT,
                           OSMESA_RGBA,
                           OSMESA_DEPTH_BITS,
                           24,
                           OSMESA_PROFILE,
                           OSMESA_CORE_PROFILE,
                           OSMESA_CONTEXT_MAJOR_VERSION,
                           3,
                           OSMESA_CONTEXT_MINOR_VERSION,
                           3,
                           0};
    ctx = OSMesaCreateContextAttribs(attribs, nullptr);
    if (ctx == nullptr) throw std::runtime_error("OSMesa: cannot create a GL 3.3 core context");
    buffer.assign(static_cast<std::size_t>(4) * render_px * render_px, 0);
    make_current();
    build_programs();
    upload_terrain();
    glViewport(0, 0, render_px, render_px);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LESS);
    glClearColor(0.0F, 0.0F, 0.0F, 1.0F);
    if (glGetError() != GL_NO_ERROR)
      throw std::runtime_error("OSMesa: GL error while setting up the camera");
  }

  ~Impl() {
    if (ctx == nullptr) return;
    make_current();
    for (const Level& l : levels) glDeleteTextures(1, &l.texture);
    glDeleteTextures(static_cast<GLsizei>(colour.size()), colour.data());
    glDeleteTextures(static_cast<GLsizei>(noise.size()), noise.data());
    glDeleteBuffers(1, &ibo);
    glDeleteVertexArrays(1, &vao);
    for (GLuint p : programs) glDeleteProgram(p);
    OSMesaDestroyContext(ctx);
  }
  Impl(const Impl&) = delete;
  Impl& operator=(const Impl&) = delete;

  void make_current() {
    if (OSMesaGetCurrentContext() == ctx) return;
    if (!OSMesaMakeCurrent(ctx, buffer.data(), GL_UNSIGNED_BYTE, render_px, render_px)) {
      throw std::runtime_error("OSMesa: cannot make the camera context current");
    }
  }

  // One program per fragment variant (see camera_shaders.hpp): 0 plain
  // colour, 1 with ground noise, 2 with noise and boulders.
  void build_programs() {
    const SurfaceDetail& d = terrain.detail();
    const char* defines[3] = {"", "#define DETAIL\n", "#define DETAIL\n#define BOULDERS\n"};
    for (int v = 0; v < 3; ++v) {
      const std::string fsrc = std::string("#version 330 core\n") + defines[v] + shaders::kFragment;
      const GLuint vs = compile(GL_VERTEX_SHADER, shaders::kVertex);
      const GLuint fs = compile(GL_FRAGMENT_SHADER, fsrc.c_str());
      const GLuint prog = glCreateProgram();
      glAttachShader(prog, vs);
      glAttachShader(prog, fs);
      glLinkProgram(prog);
      glDeleteShader(vs);
      glDeleteShader(fs);
      GLint ok = 0;
      glGetProgramiv(prog, GL_LINK_STATUS, &ok);
      if (!ok) {
        char log[4096];
        glGetProgramInfoLog(prog, sizeof(log), nullptr, log);
        throw std::runtime_error(std::string("camera shader link: ") + log);
      }
      programs[v] = prog;
      glUseProgram(prog);
      const auto uniform = [&](const char* n) { return glGetUniformLocation(prog, n); };
      glUniform1i(uniform("u_height"), 0);
      glUniform1i(uniform("u_colour"), 1);
      glUniform1i(uniform("u_noise2"), 2);
      glUniform1i(uniform("u_noise1"), 3);
      glUniform1i(uniform("u_stride"), kGridMax);
      glUniform1f(uniform("u_f"), static_cast<float>(1.0 / tan_half));
      glUniform1ui(uniform("u_seed"), static_cast<GLuint>(d.seed ^ (d.seed >> 32)));
      glUniform1f(uniform("u_cell"), static_cast<float>(kBoulderCell));
      glUniform1f(uniform("u_boulder_p"),
                  static_cast<float>(std::min(
                      1.0, d.boulder_density_per_km2 * 1e-6 * kBoulderCell * kBoulderCell)));
      glUniform2f(
          uniform("u_boulder_r"), static_cast<float>(kBoulderRmin),
          static_cast<float>((kBoulderRmin / kBoulderRmax) * (kBoulderRmin / kBoulderRmax)));
      glUniform3f(uniform("u_sun"), static_cast<float>(std::cos(kSunEl) * std::sin(kSunAz)),
                  static_cast<float>(std::cos(kSunEl) * std::cos(kSunAz)),
                  static_cast<float>(std::sin(kSunEl)));
      glUniform2f(uniform("u_shadow"), static_cast<float>(-std::sin(kSunAz)),
                  static_cast<float>(-std::cos(kSunAz)));
      glUniform1f(uniform("u_noise_amp"), static_cast<float>(kNoiseAmp));
      glUniform2f(uniform("u_mark"), static_cast<float>(d.marker_contrast),
                  static_cast<float>(std::max(d.marker_radius_m, 1e-3)));
      // Layer rotations break the alignment of the two lattices with the axes.
      const auto layer = [&](const char* name, double period, double angle_deg) {
        const double r = angle_deg * std::numbers::pi / 180.0;
        const float m[4] = {
            static_cast<float>(std::cos(r) / period), static_cast<float>(std::sin(r) / period),
            static_cast<float>(-std::sin(r) / period), static_cast<float>(std::cos(r) / period)};
        glUniformMatrix2fv(uniform(name), 1, GL_FALSE, m);
      };
      layer("u_n1", kNoisePeriod1, kNoiseAngle1);
      layer("u_n2", kNoisePeriod2, kNoiseAngle2);
    }
    glGenVertexArrays(1, &vao);
    glBindVertexArray(vao);
  }

  GLint loc(const char* name) const { return glGetUniformLocation(current, name); }

  void upload_terrain() {
    const TerrainGrid& g = terrain.grid();
    // Height pyramid: level L post k is level-0 post k * 2^L (the last one
    // clamped to the edge), smoothed [1 2 1] so coarse levels do not alias.
    std::vector<float> cur = g.height_m;
    int nx = g.nx, ny = g.ny, step = 1;
    while (true) {
      Level l{nx, ny, step, 0};
      glGenTextures(1, &l.texture);
      glBindTexture(GL_TEXTURE_2D, l.texture);
      glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
      glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
      glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAX_LEVEL, 0);
      glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
      glTexImage2D(GL_TEXTURE_2D, 0, GL_R32F, nx, ny, 0, GL_RED, GL_FLOAT, cur.data());
      levels.push_back(l);
      if (nx <= kGridMax && ny <= kGridMax) break;
      const int mx = (nx - 1 + 1) / 2 + 1;
      const int my = (ny - 1 + 1) / 2 + 1;
      std::vector<float> next(static_cast<std::size_t>(mx) * my);
      const auto at = [&](int i, int j) {
        return cur[static_cast<std::size_t>(std::clamp(i, 0, nx - 1)) +
                   static_cast<std::size_t>(std::clamp(j, 0, ny - 1)) * nx];
      };
      constexpr float w[3] = {0.25F, 0.5F, 0.25F};
      for (int j = 0; j < my; ++j) {
        for (int i = 0; i < mx; ++i) {
          float s = 0.0F;
          for (int b = -1; b <= 1; ++b) {
            for (int a = -1; a <= 1; ++a) s += w[a + 1] * w[b + 1] * at(2 * i + a, 2 * j + b);
          }
          next[static_cast<std::size_t>(i) + static_cast<std::size_t>(j) * mx] = s;
        }
      }
      cur = std::move(next);
      nx = mx;
      ny = my;
      step *= 2;
    }
    // Colour and detail noise as one texture object per mip level (built here
    // by 2x2 area averaging): binding another object per frame is free, while
    // changing a texture's base level makes Mesa copy the whole texture.
    cv::Mat level(g.ny, g.nx, CV_8UC4, const_cast<std::uint8_t*>(g.rgba.data()));
    colour = upload_levels(level, GL_RGBA8, GL_RGBA, GL_CLAMP_TO_EDGE);
    const std::vector<std::uint8_t> n = make_noise(terrain.detail().seed + 101, noise_mean);
    noise = upload_levels(cv::Mat(kNoisePx, kNoisePx, CV_8UC1, const_cast<std::uint8_t*>(n.data())),
                          GL_R8, GL_RED, GL_REPEAT);
    for (GLuint p : programs) {
      glUseProgram(p);
      glUniform1f(glGetUniformLocation(p, "u_noise_mean"), noise_mean);
    }
    glActiveTexture(GL_TEXTURE0);

    // Index buffers for every patch width w (posts) in one buffer: rows of
    // quads with row stride kGridMax, so the vertex id gives the post.
    std::vector<GLushort> idx;
    ibo_offset.assign(kGridMax + 1, 0);
    for (int w = 2; w <= kGridMax; ++w) {
      ibo_offset[w] = idx.size() * sizeof(GLushort);
      for (int r = 0; r + 1 < kGridMax; ++r) {
        for (int c = 0; c + 1 < w; ++c) {
          const auto a = static_cast<GLushort>(c + r * kGridMax);
          const auto b = static_cast<GLushort>(a + 1);
          const auto d = static_cast<GLushort>(a + kGridMax);
          const auto e = static_cast<GLushort>(d + 1);
          idx.insert(idx.end(), {a, b, e, a, e, d});
        }
      }
    }
    glGenBuffers(1, &ibo);
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, ibo);
    glBufferData(GL_ELEMENT_ARRAY_BUFFER, static_cast<GLsizeiptr>(idx.size() * sizeof(GLushort)),
                 idx.data(), GL_STATIC_DRAW);

    tiles_x = (g.nx + kTile - 1) / kTile;
    tiles_y = (g.ny + kTile - 1) / kTile;
    tile_lo.assign(static_cast<std::size_t>(tiles_x) * tiles_y, 1e30F);
    tile_hi.assign(tile_lo.size(), -1e30F);
    for (int j = 0; j < g.ny; ++j) {
      for (int i = 0; i < g.nx; ++i) {
        const float h =
            g.height_m[static_cast<std::size_t>(i) + static_cast<std::size_t>(j) * g.nx];
        const std::size_t t =
            static_cast<std::size_t>(i / kTile) + static_cast<std::size_t>(j / kTile) * tiles_x;
        tile_lo[t] = std::min(tile_lo[t], h);
        tile_hi[t] = std::max(tile_hi[t], h);
      }
    }
  }

  static std::vector<GLuint> upload_levels(cv::Mat img, GLint internal, GLenum format, GLint wrap) {
    std::vector<GLuint> out;
    while (true) {
      GLuint t = 0;
      glGenTextures(1, &t);
      glBindTexture(GL_TEXTURE_2D, t);
      glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
      glTexImage2D(GL_TEXTURE_2D, 0, internal, img.cols, img.rows, 0, format, GL_UNSIGNED_BYTE,
                   img.data);
      glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAX_LEVEL, 0);
      glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
      glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
      glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, wrap);
      glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, wrap);
      out.push_back(t);
      if (img.cols == 1 && img.rows == 1) break;
      cv::Mat next;
      cv::resize(img, next, cv::Size(std::max(1, img.cols / 2), std::max(1, img.rows / 2)), 0, 0,
                 cv::INTER_AREA);
      img = next;
    }
    return out;
  }

  // Binds to `unit` the finest level whose texels are at least one pixel
  // (`texels_per_px` texels of level 0 per pixel).
  static void bind_level(GLenum unit, const std::vector<GLuint>& levels_of, double texels_per_px) {
    const int l =
        std::clamp(static_cast<int>(std::ceil(std::log2(std::max(texels_per_px, 1e-9)) - 1e-9)), 0,
                   static_cast<int>(levels_of.size()) - 1);
    glActiveTexture(unit);
    glBindTexture(GL_TEXTURE_2D, levels_of[static_cast<std::size_t>(l)]);
  }

  // Draws the terrain patch seen from pos; false when none of it is in view.
  bool draw(const Eigen::Vector3d& pos) {
    const TerrainGrid& g = terrain.grid();
    // Widest view: down to the lowest terrain.
    const double reach = std::max(pos.z() - terrain.min_height_m(), 1e-3) * tan_half;
    const double x_lo = std::max(pos.x() - reach, terrain.x_min_m());
    const double x_hi = std::min(pos.x() + reach, terrain.x_max_m());
    const double y_lo = std::max(pos.y() - reach, terrain.y_min_m());
    const double y_hi = std::min(pos.y() + reach, terrain.y_max_m());
    if (x_lo > x_hi || y_lo > y_hi) return false;
    const double s0 = g.spacing_m;
    // Near / far from the height range of the tiles under the view.
    const int ti0 = static_cast<int>((x_lo - g.x0_m) / s0) / kTile;
    const int ti1 = std::min(tiles_x - 1, static_cast<int>((x_hi - g.x0_m) / s0) / kTile);
    const int tj0 = static_cast<int>((y_lo - g.y0_m) / s0) / kTile;
    const int tj1 = std::min(tiles_y - 1, static_cast<int>((y_hi - g.y0_m) / s0) / kTile);
    float lo = 1e30F, hi = -1e30F;
    for (int tj = tj0; tj <= tj1; ++tj) {
      for (int ti = ti0; ti <= ti1; ++ti) {
        lo = std::min(
            lo, tile_lo[static_cast<std::size_t>(ti) + static_cast<std::size_t>(tj) * tiles_x]);
        hi = std::max(
            hi, tile_hi[static_cast<std::size_t>(ti) + static_cast<std::size_t>(tj) * tiles_x]);
      }
    }
    const double far = std::max(pos.z() - lo, 1e-3) * 1.05 + 1.0;
    const double near = std::max(0.5 * (pos.z() - hi), std::min(1e-3, 0.5 * pos.z()));
    if (far <= near) return false;
    // The finest level whose patch over the view fits in kGridMax posts.
    const Level* lv = nullptr;
    int i0 = 0, j0 = 0, i1 = 0, j1 = 0;
    for (const Level& l : levels) {
      const double s = s0 * l.step;
      i0 = std::clamp(static_cast<int>(std::floor((x_lo - g.x0_m) / s)), 0, l.nx - 1);
      i1 = std::clamp(static_cast<int>(std::ceil((x_hi - g.x0_m) / s)), 0, l.nx - 1);
      j0 = std::clamp(static_cast<int>(std::floor((y_lo - g.y0_m) / s)), 0, l.ny - 1);
      j1 = std::clamp(static_cast<int>(std::ceil((y_hi - g.y0_m) / s)), 0, l.ny - 1);
      lv = &l;
      if (i1 - i0 + 1 <= kGridMax && j1 - j0 + 1 <= kGridMax) break;
    }
    const int w = std::max(2, i1 - i0 + 1);
    const int h = std::max(2, j1 - j0 + 1);
    const double s = s0 * lv->step;
    const double ox = g.x0_m + i0 * s;  // m, world position of the patch's first post
    const double oy = g.y0_m + j0 * s;
    const double below =
        terrain.contains(pos.x(), pos.y()) ? pos.z() - terrain.height_m(pos.x(), pos.y()) : pos.z();
    const double px_m = std::max(below, 1e-3) * 2.0 * tan_half / render_px;
    // Boulders only once they can cover a pixel, noise only with detail on.
    const int variant =
        !terrain.detail().enabled ? 0 : (2.0 * kBoulderRmax / px_m >= kBoulderMinPx ? 2 : 1);
    current = programs[variant];
    glUseProgram(current);
    glBindTexture(GL_TEXTURE_2D, lv->texture);
    glUniform2i(loc("u_texel0"), i0, j0);
    glUniform2i(loc("u_last"), lv->nx - 1, lv->ny - 1);
    glUniform2f(loc("u_edge"), static_cast<float>(terrain.x_max_m() - ox),
                static_cast<float>(terrain.y_max_m() - oy));
    glUniform2f(loc("u_rel0"), static_cast<float>(ox - pos.x()), static_cast<float>(oy - pos.y()));
    glUniform1f(loc("u_cam_z"), static_cast<float>(pos.z()));
    glUniform1f(loc("u_spacing"), static_cast<float>(s));
    glUniform2f(loc("u_depth"), static_cast<float>((far + near) / (far - near)),
                static_cast<float>(-2.0 * far * near / (far - near)));
    const double tex_w = s0 * g.nx;
    const double tex_h = s0 * g.ny;
    glUniform2f(loc("u_uv0"), static_cast<float>((ox - g.x0_m + 0.5 * s0) / tex_w),
                static_cast<float>((oy - g.y0_m + 0.5 * s0) / tex_h));
    glUniform2f(loc("u_uv_scale"), static_cast<float>(1.0 / tex_w),
                static_cast<float>(1.0 / tex_h));
    glUniform4f(loc("u_bounds"), static_cast<float>(terrain.x_min_m() - ox),
                static_cast<float>(terrain.y_min_m() - oy),
                static_cast<float>(terrain.x_max_m() - ox),
                static_cast<float>(terrain.y_max_m() - oy));
    // World anchoring: offsets of the patch origin in each noise layer and in
    // the boulder lattice, taken in double and wrapped to keep float precision.
    const auto offset = [&](GLint u, double period, double angle_deg) {
      const double a = angle_deg * std::numbers::pi / 180.0;
      const double px = (std::cos(a) * ox - std::sin(a) * oy) / period;
      const double py = (std::sin(a) * ox + std::cos(a) * oy) / period;
      glUniform2f(u, static_cast<float>(px - std::floor(px)),
                  static_cast<float>(py - std::floor(py)));
    };
    offset(loc("u_o1"), kNoisePeriod1, kNoiseAngle1);
    offset(loc("u_o2"), kNoisePeriod2, kNoiseAngle2);
    const double cx = std::floor(ox / kBoulderCell);
    const double cy = std::floor(oy / kBoulderCell);
    glUniform2i(loc("u_cell0"), static_cast<int>(cx), static_cast<int>(cy));
    glUniform2f(loc("u_cell_frac"), static_cast<float>(ox / kBoulderCell - cx),
                static_cast<float>(oy / kBoulderCell - cy));
    glUniform1f(loc("u_px_m"), static_cast<float>(px_m));
    glUniform2f(loc("u_origin"), static_cast<float>(ox), static_cast<float>(oy));
    // Nadir view: one pixel footprint for the whole frame, so each texture is
    // sampled bilinearly from one mip level chosen here (per-pixel trilinear
    // filtering costs llvmpipe several times more).
    bind_level(GL_TEXTURE1, colour, px_m / s0);
    bind_level(GL_TEXTURE2, noise, px_m / (kNoisePeriod2 / kNoisePx));
    bind_level(GL_TEXTURE3, noise, px_m / (kNoisePeriod1 / kNoisePx));
    glActiveTexture(GL_TEXTURE0);
    glDrawElements(GL_TRIANGLES, 6 * (w - 1) * (h - 1), GL_UNSIGNED_SHORT,
                   reinterpret_cast<const void*>(ibo_offset[w]));
    return true;
  }

  double render(const Eigen::Vector3d& pos, cv::Mat& out) {
    make_current();
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    draw(pos);
    glFinish();
    const cv::Mat full(render_px, render_px, CV_8UC4, buffer.data());
    cv::resize(full, small_rgba, cv::Size(image_px, image_px), 0, 0, cv::INTER_AREA);
    out.create(image_px, image_px, CV_8UC3);
    cv::cvtColor(small_rgba, out, cv::COLOR_RGBA2RGB);
    int black = 0;
    for (int r = 0; r < image_px; ++r) {
      const auto* p = out.ptr<std::uint8_t>(r);
      for (int c = 0; c < image_px; ++c)
        black += (p[3 * c] | p[3 * c + 1] | p[3 * c + 2]) == 0 ? 1 : 0;
    }
    return static_cast<double>(black) / (static_cast<double>(image_px) * image_px);
  }
};

Camera::Camera(const CameraParams& p, const Terrain& t)
    : params_(p), impl_(std::make_unique<Impl>(p, t)) {}
Camera::~Camera() = default;
Camera::Camera(Camera&&) noexcept = default;
Camera& Camera::operator=(Camera&&) noexcept = default;

double Camera::render(const Eigen::Vector3d& pos_m, cv::Mat& out) {
  if (!impl_) throw std::logic_error("Camera::render on a moved-from camera");
  return impl_->render(pos_m, out);
}

cv::Mat Camera::last_full_frame() const {
  const cv::Mat full(impl_->render_px, impl_->render_px, CV_8UC4, impl_->buffer.data());
  cv::Mat rgb;
  cv::cvtColor(full, rgb, cv::COLOR_RGBA2RGB);
  return rgb;
}

double footprint_m(const CameraParams& c, double distance_m) {
  return 2.0 * distance_m * 0.5 * c.sensor_size_mm / c.focal_length_mm;
}

bool sees_target(const CameraParams& c, const Eigen::Vector3d& p_m) {
  const double half = 0.5 * footprint_m(c, p_m.z());
  return p_m.z() > 0.0 && std::abs(p_m.x()) <= half && std::abs(p_m.y()) <= half;
}

double Camera::footprint_m(double distance_m) const {
  return sim::footprint_m(params_, distance_m);
}

}  // namespace jezero::sim
