# sim/: the planetary landing simulator (paper Sec. 3.1), files by pipeline stage.
find_package(assimp REQUIRED)
find_package(GDAL REQUIRED)
find_package(NLopt REQUIRED)

add_library(jezero_sim
  # scenario, physics, reward, episodes
  scenario.cpp
  atmosphere.cpp
  dynamics.cpp
  reward.cpp
  episode.cpp
  landing_env.cpp
  frame_attack.cpp
  baseline_controller.cpp
  flight.cpp
  flight_video.cpp
  fuel_optimal.cpp
  fuel_optimal_transcription.cpp
  # terrain and camera
  terrain.cpp
  terrain_surface.cpp
  terrain_synthetic.cpp
  terrain_io.cpp
  camera.cpp
)
target_include_directories(jezero_sim PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(jezero_sim
  PUBLIC jezero_common Eigen3::Eigen ${OpenCV_LIBS}
  PRIVATE tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json PkgConfig::OSMESA assimp::assimp GDAL::GDAL NLopt::nlopt)
jezero_warnings(jezero_sim)
