#pragma once
// The paper's networks as ONNX-level graphs, with the names the bundle
// contract fixes (docs/model-bundle.md):
//   agent:    inputs  frame_t, frame_prev  [batch, 3, px, px]  RGB in [0, 1]
//             outputs features [batch, F], actions [batch, A] (tanh-squashed mean)
//   detector: input   shap [3, batch, F]  (row k = SHAP values of action k)
//             output  p_attack [batch, 1]
#include <string>

#include "nn/graph.hpp"
#include "nn/networks.hpp"

namespace jezero::nn {

inline constexpr const char* kFrameT = "frame_t";
inline constexpr const char* kFramePrev = "frame_prev";
inline constexpr const char* kFeatures = "features";
inline constexpr const char* kActions = "actions";
inline constexpr const char* kShapInput = "shap";
inline constexpr const char* kAttackProb = "p_attack";

Graph agent_graph(const Actor<float>& actor, const ArchSpec& arch, const std::string& name);
// steps: the LSTM's sequence length, 3 (the SHAP rows) or 6 (then their
// change since the step before; Bundle::detector_reads_change).
Graph detector_graph(const Detector<float>& detector, const std::string& name, int steps = 3);

// The actor head of an agent graph (the nodes from `features` to `actions`:
// Gemm or MatMul+Add, each optionally followed by LeakyRelu(0.01), Relu, Tanh
// or Sigmoid) as a double Mlp, for DeepSHAP. Throws InputError(file, node, ...)
// when the path is anything else.
Mlp<double> actor_head_from_graph(const Graph& g, const std::string& file);

// Rebuilds the training-side networks from graphs that this module wrote
// (initialiser names as in agent_graph/detector_graph); the flight path
// Actor::act then runs a loaded bundle without the interpreter.
Actor<float> actor_from_graph(const Graph& g, const ArchSpec& arch, const std::string& file);
Detector<float> detector_from_graph(const Graph& g, const ArchSpec& arch, const std::string& file);

}  // namespace jezero::nn
