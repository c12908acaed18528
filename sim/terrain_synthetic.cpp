// The seeded Jezero-like DTM (paper Sec. 3.1.1): the crater floor with the
// western rim, the delta fan to the north-west, impact craters whose sizes
// follow a truncated power law, dust / basalt albedo and a baked hillshade.
// Boulders and sub-grid texture are drawn by the camera (SurfaceDetail).
#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <stdexcept>

#include "sim/terrain.hpp"
#include "sim/terrain_surface.hpp"

namespace jezero::sim {
namespace {

double smoothstep(double a, double b, double x) {
  const double t = std::clamp((x - a) / (b - a), 0.0, 1.0);
  return t * t * (3.0 - 2.0 * t);
}

// Uniform in [0, 1) from the engine's bits: std::uniform_real_distribution is
// not the same on every standard library, this is.
double uniform(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

struct Crater {
  double x_m, y_m;  // m, centre
  double radius_m;  // m
  double depth_m;   // m, floor below the pre-impact surface
  double rim_m;     // m, rim above it
};

// Diameters from the cumulative law N(>D) ~ D^-k truncated to [dmin, dmax],
// by inverting its CDF.
std::vector<Crater> draw_craters(const TerrainParams& p, std::mt19937_64& rng) {
  const double area_km2 = p.extent_x_m * p.extent_y_m * 1e-6;
  const auto n = static_cast<std::size_t>(std::lround(p.crater_density_per_km2 * area_km2));
  const double k = p.crater_power_law;
  const double tail = std::pow(p.crater_min_diameter_m / p.crater_max_diameter_m, k);
  std::vector<Crater> out;
  out.reserve(n);
  for (std::size_t c = 0; c < n; ++c) {
    const double u = uniform(rng);
    const double d = p.crater_min_diameter_m * std::pow(1.0 - u * (1.0 - tail), -1.0 / k);
    const double x = (uniform(rng) - 0.5) * p.extent_x_m;
    const double y = (uniform(rng) - 0.5) * p.extent_y_m;
    // Older craters are shallower and their rims worn (fresh: depth/D = 0.2).
    const double fresh = 0.25 + 0.75 * uniform(rng) * uniform(rng);
    out.push_back({x, y, 0.5 * d, 0.2 * d * fresh, 0.04 * d * fresh});
  }
  return out;
}

}  // namespace

Terrain Terrain::synthetic(const TerrainParams& p) {
  if (!(p.grid_spacing_m > 0.0) || !(p.extent_x_m > p.grid_spacing_m) ||
      !(p.extent_y_m > p.grid_spacing_m)) {
    throw std::invalid_argument("TerrainParams: extent must exceed grid spacing > 0");
  }
  TerrainGrid g;
  g.spacing_m = p.grid_spacing_m;
  g.nx = static_cast<int>(std::floor(p.extent_x_m / p.grid_spacing_m)) + 1;
  g.ny = static_cast<int>(std::floor(p.extent_y_m / p.grid_spacing_m)) + 1;
  g.x0_m = -0.5 * (g.nx - 1) * g.spacing_m;
  g.y0_m = -0.5 * (g.ny - 1) * g.spacing_m;
  const std::size_t n = static_cast<std::size_t>(g.nx) * g.ny;
  std::vector<double> h(n, 0.0);
  std::vector<float> albedo(n, 1.0F);
  const std::uint64_t seed = p.seed;

  // Jezero is a 45 km crater; the site lies on its floor a few km east of the
  // western rim, so the rim rises along the west edge of the 14 km box.
  const double rim_radius = 22500.0;
  const double cx = -0.5 * p.extent_x_m + 1500.0 + rim_radius;
  // The delta fan spreads from an apex beyond the north-west corner.
  const double fx = -0.5 * p.extent_x_m + 1200.0;
  const double fy = 0.5 * p.extent_y_m - 600.0;
  const double fan_radius = 0.38 * p.extent_x_m;
  for (int j = 0; j < g.ny; ++j) {
    for (int i = 0; i < g.nx; ++i) {
      const double x = g.x0_m + i * g.spacing_m;
      const double y = g.y0_m + j * g.spacing_m;
      const std::size_t k = static_cast<std::size_t>(i) + static_cast<std::size_t>(j) * g.nx;
      // Rolling floor plains.
      double z = 12.0 * surface::fbm(x, y, 2400.0, 7, 0.5, seed + 1);
      // Rim: a wobbly circle; the wall is rough.
      const double r = std::hypot(x - cx, y) + 500.0 * surface::fbm(x, y, 3000.0, 3, 0.5, seed + 2);
      const double rim = smoothstep(rim_radius - 3500.0, rim_radius, r);
      z += p.rim_height_m * rim * (1.0 + 0.25 * surface::fbm(x, y, 400.0, 4, 0.55, seed + 3));
      // Delta: a lobate plateau ending in a scarp, lighter sediments.
      const double ang = std::atan2(y - fy, x - fx);
      const double lobe =
          fan_radius * (1.0 + 0.18 * surface::fbm(40.0 * ang, 0.0, 4.0, 3, 0.5, seed + 4));
      const double rf = std::hypot(x - fx, y - fy);
      const double fan = 1.0 - smoothstep(0.82 * lobe, lobe, rf);
      z += p.delta_height_m * fan * (1.0 - 0.3 * rf / fan_radius);
      h[k] = z;
      albedo[k] = static_cast<float>((1.0 + 0.12 * fan) * (1.0 - 0.08 * rim));
    }
  }

  std::mt19937_64 rng(seed);
  for (const Crater& c : draw_craters(p, rng)) {
    const double reach = 2.5 * c.radius_m;  // ejecta blanket
    const int i0 =
        std::max(0, static_cast<int>(std::floor((c.x_m - reach - g.x0_m) / g.spacing_m)));
    const int i1 =
        std::min(g.nx - 1, static_cast<int>(std::ceil((c.x_m + reach - g.x0_m) / g.spacing_m)));
    const int j0 =
        std::max(0, static_cast<int>(std::floor((c.y_m - reach - g.y0_m) / g.spacing_m)));
    const int j1 =
        std::min(g.ny - 1, static_cast<int>(std::ceil((c.y_m + reach - g.y0_m) / g.spacing_m)));
    for (int j = j0; j <= j1; ++j) {
      for (int i = i0; i <= i1; ++i) {
        const double q =
            std::hypot(g.x0_m + i * g.spacing_m - c.x_m, g.y0_m + j * g.spacing_m - c.y_m) /
            c.radius_m;
        if (q > 2.5) continue;
        const std::size_t k = static_cast<std::size_t>(i) + static_cast<std::size_t>(j) * g.nx;
        if (q < 1.0) {
          h[k] += c.depth_m * (q * q - 1.0) + c.rim_m;     // bowl meeting the rim at q = 1
          albedo[k] *= static_cast<float>(0.9 + 0.1 * q);  // dark floor fill
        } else {
          h[k] += c.rim_m / (q * q * q);  // ejecta thinning as r^-3
          albedo[k] *= static_cast<float>(1.0 + 0.06 * (2.5 - q) / 1.5);
        }
      }
    }
  }

  // The landing ellipse: posts within flat_radius_m plus one and a half posts
  // are exactly 0 (so the bilinear height is 0 anywhere within flat_radius_m),
  // blending out over another flat_radius_m.
  g.height_m.resize(n);
  const double flat = p.flat_radius_m + 1.5 * g.spacing_m;
  for (int j = 0; j < g.ny; ++j) {
    for (int i = 0; i < g.nx; ++i) {
      const std::size_t k = static_cast<std::size_t>(i) + static_cast<std::size_t>(j) * g.nx;
      const double r = std::hypot(g.x0_m + i * g.spacing_m, g.y0_m + j * g.spacing_m);
      const double w = p.flat_radius_m > 0.0 ? smoothstep(flat, flat + p.flat_radius_m, r) : 1.0;
      g.height_m[k] = static_cast<float>(h[k] * w);
    }
  }
  g.rgba.assign(4 * n, 255);
  surface::paint(g, seed, albedo);
  return from_grid(std::move(g), SurfaceDetail{true, seed, p.boulder_density_per_km2,
                                               p.marker_contrast, p.marker_radius_m});
}

}  // namespace jezero::sim
