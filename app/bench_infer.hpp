#pragma once
// jezero bench infer BUNDLE (docs/wcet.md): per network, the batch-1
// latency of the generated fixed-point code, of our Eigen float forward
// (nn/) and of OpenCV DNN on the same ONNX file, in one run on one pinned
// core, with ratios; cycles per MAC on the host (TSC) and instructions per
// MAC on the Cortex-M4 / M7 (QEMU -icount) beside the X-CUBE-AI anchor; and
// the DeepSHAP cost against background size (1000 samples, k-means 256, 64,
// 16) beside the detector accuracy each gives on a SHAP data set (--data).
#include <CLI/CLI.hpp>

namespace jezero::app {

void register_bench_infer(CLI::App& bench);

}  // namespace jezero::app
