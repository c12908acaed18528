#pragma once
// An agent flown as an ensemble of its draws (nn::AgentModel::ensemble):
// several trainings of one agent with different seeds make partly
// independent estimation errors, and the mean of their actions lands more
// often than any one of them (docs/training.md, "Agent 2 as an ensemble of
// its draws"). This puts other bundles' networks for an agent beside a base
// bundle's; the base keeps its detectors and DeepSHAP backgrounds, which
// watch the base network's features (the ensemble's first network).
#include <filesystem>
#include <string>
#include <vector>

#include "nn/bundle.hpp"

namespace jezero::trainer {

struct EnsembleDraw {
  int agent = 2;                 // 1-based
  std::filesystem::path bundle;  // whose agent `agent` joins the base's
};

// Parses "K:BUNDLE" (the command line's --add); an InputError names `option`.
EnsembleDraw parse_ensemble_draw(const std::string& text, const std::string& option);

// The base bundle with each draw's network added to its agent's ensemble,
// in order, named agentK_drawN.onnx (N = 2, 3, ... after the base's own).
// Refuses, naming the file and field, a draw whose architecture, altitude
// band or frame gap differs from the base agent's, or whose network is
// already in the ensemble.
nn::Bundle assemble_ensemble(const std::filesystem::path& base,
                             const std::vector<EnsembleDraw>& draws);

}  // namespace jezero::trainer
