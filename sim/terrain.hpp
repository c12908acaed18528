#pragma once
// The landing-site terrain: a regular grid of heights and surface colours in
// the target frame (x east, y north, z up, metres; the target at the origin
// at height 0). Every source (the synthetic Jezero-like generator, a textured
// mesh read through assimp, a raster DTM read through GDAL) is resampled onto
// this one grid, so the camera and the dynamics see one representation.
// docs/terrain-and-camera.md describes the generator and the file formats.
#include <cstdint>
#include <filesystem>
#include <memory>
#include <vector>

#include "sim/scenario.hpp"

namespace jezero::sim {

// Sub-grid surface detail drawn by the camera's fragment shader, anchored in
// world space (it moves with the ground) and fixed by the seed: ground noise
// down to centimetres and boulders, so the view keeps texture down to 1 m.
struct SurfaceDetail {
  bool enabled{};                    // false: only the grid colours (tests of geometry)
  std::uint64_t seed{};              // fixes the noise and the boulder field
  double boulder_density_per_km2{};  // boulders per km^2
  // The landing-site mark (docs/terrain-and-camera.md): albedo rings at
  // radii 2^k m around the target, so the site is recognisable at every
  // altitude. Contrast 0 draws none.
  double marker_contrast{};  // relative albedo amplitude of the rings
  double marker_radius_m{};  // m, the rings fade out by this radius
};

// The grid: posts at x0 + i * spacing (i < nx), y0 + j * spacing (j < ny);
// row j = 0 is the south edge. Heights in metres; colours RGBA8 where alpha is
// coverage (0: no data there, drawn as black, contains() false).
struct TerrainGrid {
  int nx{};                        // posts along x
  int ny{};                        // posts along y
  double x0_m{};                   // m, x of post i = 0
  double y0_m{};                   // m, y of post j = 0
  double spacing_m{};              // m, post spacing on both axes
  std::vector<float> height_m;     // m, nx * ny, index i + j * nx
  std::vector<std::uint8_t> rgba;  // 4 * nx * ny, same order
};

class Terrain {
 public:
  // Synthetic DTM from s.terrain (source == "synthetic"), or the mesh (.glb,
  // .gltf, .ply) or raster (.tif, .tiff, .img) named by s.terrain.source (as
  // load_scenario resolved it against the scenario's folder), resampled at
  // grid_spacing_m. Throws InputError naming the file for a missing file, an
  // unsupported extension, a mesh without texture coordinates or texture,
  // or a terrain that does not cover the target.
  static Terrain from_scenario(const Scenario& s);
  // The seeded generator alone (deterministic per TerrainParams).
  static Terrain synthetic(const TerrainParams& p);
  // A terrain from a grid given by the caller (tests, tools); heights are used
  // as given (no shift to 0 at the target).
  static Terrain from_grid(TerrainGrid grid, SurfaceDetail detail);
  // Reads a textured mesh through assimp; glTF is +y up (x east, -z north),
  // PLY is +z up; the mesh's origin is the target.
  static Terrain load_mesh(const std::filesystem::path& file, double spacing_m,
                           SurfaceDetail detail);
  // Reads band 1 of a raster DTM through GDAL (GeoTIFF, PDS3 .IMG, ...);
  // the raster's centre is the target; colours come from the synthetic
  // palette and a hillshade of the heights.
  static Terrain load_raster(const std::filesystem::path& file, double spacing_m,
                             SurfaceDetail detail);

  // Writes the terrain as a textured mesh through assimp (.glb, .gltf: glTF 2
  // with the colour texture embedded / beside it; .ply: binary PLY with a PNG
  // beside it), atomically. Throws InputError for an unsupported extension.
  void save_mesh(const std::filesystem::path& file) const;

  // m, terrain height at (x, y), bilinear between posts, clamped at the edges.
  double height_m(double x_m, double y_m) const;
  // Inside the extent and covered by data.
  bool contains(double x_m, double y_m) const;

  const TerrainGrid& grid() const { return *grid_; }
  const SurfaceDetail& detail() const { return detail_; }
  double min_height_m() const { return min_h_; }
  double max_height_m() const { return max_h_; }
  double x_min_m() const { return grid_->x0_m; }
  double y_min_m() const { return grid_->y0_m; }
  double x_max_m() const { return grid_->x0_m + (grid_->nx - 1) * grid_->spacing_m; }
  double y_max_m() const { return grid_->y0_m + (grid_->ny - 1) * grid_->spacing_m; }

 private:
  Terrain(std::shared_ptr<const TerrainGrid> g, SurfaceDetail d);
  // The grid is immutable and shared: copying a Terrain is cheap, and a
  // Camera keeps a copy (so the Terrain it was built from may go away).
  std::shared_ptr<const TerrainGrid> grid_;
  SurfaceDetail detail_;
  double min_h_ = 0.0;
  double max_h_ = 0.0;
};

}  // namespace jezero::sim
