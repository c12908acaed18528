# verify/: the verifier, the product's third part (docs/verify.md). Builds a
# bundle's generated flight code into a shared object the host tool loads,
# flies it in closed loop beside the float networks (MPI campaigns), and the
# `jezero pipeline` that links codegen, build, verify and WCET in one report.
find_package(MPI REQUIRED COMPONENTS CXX)
add_library(jezero_verify
  attack.cpp
  campaign.cpp
  closed_loop.cpp
  flight_build.cpp
  flight_library.cpp
  mpi_world.cpp
  pipeline.cpp
  report.cpp
  sim_calibration.cpp
  verify.cpp)
target_include_directories(jezero_verify PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(jezero_verify
  PUBLIC jezero_trainer jezero_codegen jezero_sim jezero_nn jezero_common nlohmann_json::nlohmann_json
  PRIVATE MPI::MPI_CXX spdlog::spdlog ${CMAKE_DL_LIBS})
# The generated code is compiled at run time with the compiler that built us,
# against target/fixed.hpp and the shim in this source tree.
target_compile_definitions(jezero_verify PRIVATE
  JEZERO_SOURCE_DIR="${PROJECT_SOURCE_DIR}" JEZERO_HOST_CXX="${CMAKE_CXX_COMPILER}")
jezero_warnings(jezero_verify)
