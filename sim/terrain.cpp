#include "sim/terrain.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "common/input_error.hpp"

namespace jezero::sim {

Terrain::Terrain(std::shared_ptr<const TerrainGrid> g, SurfaceDetail d)
    : grid_(std::move(g)), detail_(d) {
  const auto [lo, hi] = std::minmax_element(grid_->height_m.begin(), grid_->height_m.end());
  min_h_ = *lo;
  max_h_ = *hi;
}

Terrain Terrain::from_grid(TerrainGrid grid, SurfaceDetail detail) {
  const auto n = static_cast<std::size_t>(grid.nx) * static_cast<std::size_t>(grid.ny);
  if (grid.nx < 2 || grid.ny < 2 || !(grid.spacing_m > 0.0) || grid.height_m.size() != n ||
      grid.rgba.size() != 4 * n) {
    throw std::invalid_argument(
        "TerrainGrid: needs nx, ny >= 2, spacing > 0, nx*ny heights, 4*nx*ny colours");
  }
  return Terrain(std::make_shared<const TerrainGrid>(std::move(grid)), detail);
}

Terrain Terrain::from_scenario(const Scenario& s) {
  const TerrainParams& p = s.terrain;
  if (p.source == "synthetic") return synthetic(p);
  const SurfaceDetail detail{true, p.seed, p.boulder_density_per_km2, p.marker_contrast,
                             p.marker_radius_m};
  const std::filesystem::path file = p.source;
  if (!std::filesystem::exists(file)) {
    throw InputError(file.string(), "",
                     "terrain file not found (from [terrain] source in " + s.file.string() + ")");
  }
  std::string ext = file.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (ext == ".glb" || ext == ".gltf" || ext == ".ply") {
    return load_mesh(file, p.grid_spacing_m, detail);
  }
  if (ext == ".tif" || ext == ".tiff" || ext == ".img") {
    return load_raster(file, p.grid_spacing_m, detail);
  }
  throw InputError(
      file.string(), "",
      "unsupported terrain format '" + ext +
          "': expected a mesh (.glb, .gltf, .ply) or a raster DTM (.tif, .tiff, .img)");
}

double Terrain::height_m(double x_m, double y_m) const {
  const TerrainGrid& g = *grid_;
  const double u = std::clamp((x_m - g.x0_m) / g.spacing_m, 0.0, g.nx - 1.0);
  const double v = std::clamp((y_m - g.y0_m) / g.spacing_m, 0.0, g.ny - 1.0);
  const int i = std::min(static_cast<int>(u), g.nx - 2);
  const int j = std::min(static_cast<int>(v), g.ny - 2);
  const double tx = u - i;
  const double ty = v - j;
  const auto h = [&](int a, int b) {
    return static_cast<double>(g.height_m[a + static_cast<std::size_t>(b) * g.nx]);
  };
  const double a = h(i, j) + (h(i + 1, j) - h(i, j)) * tx;
  const double b = h(i, j + 1) + (h(i + 1, j + 1) - h(i, j + 1)) * tx;
  return a + (b - a) * ty;
}

bool Terrain::contains(double x_m, double y_m) const {
  const TerrainGrid& g = *grid_;
  if (!(x_m >= x_min_m() && x_m <= x_max_m() && y_m >= y_min_m() && y_m <= y_max_m())) {
    return false;
  }
  const auto i = static_cast<std::size_t>(std::lround((x_m - g.x0_m) / g.spacing_m));
  const auto j = static_cast<std::size_t>(std::lround((y_m - g.y0_m) / g.spacing_m));
  return g.rgba[4 * (i + j * g.nx) + 3] != 0;
}

}  // namespace jezero::sim
