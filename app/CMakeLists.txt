# The jezero command-line tool: entry point and wiring only; each subcommand
# is a thin layer over the library of its room.
add_executable(jezero
  main.cpp
  cmd_render.cpp
  cmd_bench.cpp
  cmd_fly.cpp
  cmd_inspect.cpp
  cmd_explain.cpp
  cmd_codegen.cpp
  cmd_train.cpp
  cmd_eval.cpp
  cmd_ensemble.cpp
  cmd_wcet.cpp
  flight_inputs.cpp
  bench_infer.cpp
  cmd_train_detector.cpp
  cmd_experiment.cpp
  cmd_verify.cpp
  cmd_pipeline.cpp
  cmd_probe.cpp
)
target_link_libraries(jezero PRIVATE jezero_sim jezero_nn jezero_codegen jezero_trainer jezero_wcet jezero_verify opencv_dnn opencv_imgcodecs opencv_imgproc CLI11::CLI11 spdlog::spdlog nlohmann_json::nlohmann_json)
# build/jezero: the path the README commands use.
set_target_properties(jezero PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
# jezero wcet builds target/host/harness from the source tree.
target_compile_definitions(jezero PRIVATE JEZERO_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
jezero_warnings(jezero)
