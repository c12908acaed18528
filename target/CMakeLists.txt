# target/: what flies. The fixed-point primitives are header-only
# (target/fixed.hpp); generated code and codegen's tests use them.
add_library(jezero_target INTERFACE)
target_include_directories(jezero_target INTERFACE ${PROJECT_SOURCE_DIR})

# target/host/: the WCET harness driver and timing analysis (host rules;
# docs/wcet.md). The harness program itself (target/host/harness) is a
# standalone project built at run time against one bundle's generated code.
find_package(NLopt REQUIRED)
add_library(jezero_wcet
  host/analysis.cpp
  host/evt.cpp
  host/iid.cpp
  host/process.cpp
  host/report.cpp
  host/run.cpp
  host/stack_usage.cpp)
target_include_directories(jezero_wcet PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(jezero_wcet
  PUBLIC jezero_common nlohmann_json::nlohmann_json
  PRIVATE NLopt::nlopt spdlog::spdlog ${OpenCV_LIBS})
jezero_warnings(jezero_wcet)
