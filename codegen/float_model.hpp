#pragma once
// The bundle's flight networks in double, laid out the way the generator
// quantises them (conv over HWC uint8 frames, dense chains, the actor head,
// the detector), with every intermediate tensor kept: calibration reads
// their ranges and the report compares the fixed-point results with them.
// Checked against nn::Runner<double> in tests/codegen.
#include <cstdint>
#include <string>
#include <vector>

#include "codegen/qmodel.hpp"
#include "nn/bundle.hpp"

namespace jezero::codegen {

struct FDense {
  int in = 0, out = 0;
  std::vector<double> w;  // [out][in]
  std::vector<double> b;  // out
  QAct act = QAct::None;
};

struct FConv {
  int cin = 0, cout = 0, px = 0;
  std::vector<double> w;  // [cout][cin][3][3]
  std::vector<double> b;  // cout
};

struct FAgent {
  int index = 1;
  nn::AltitudeBand band;
  std::vector<FConv> conv;
  std::vector<FDense> extractor, head;
  // The other draws of an ensemble (nn::AgentModel::ensemble), each laid out
  // as this one; their own `draws` stay empty.
  std::vector<FAgent> draws;
  int networks() const { return 1 + static_cast<int>(draws.size()); }
};

struct FDetector {
  int features = 0, hidden = 0;
  std::vector<double> w, r, b;  // [4H][F], [4H][H], 4H (Wb + Rb)
  std::vector<FDense> head;
};

// Every value of one agent forward pass: conv[l] of the current frame then
// the previous one, extractor outputs, head pre- and post-activations.
struct FAgentTrace {
  std::vector<std::vector<double>> conv_t, conv_prev;  // per conv layer, CHW
  std::vector<std::vector<double>> extractor;          // per dense (last = features)
  std::vector<std::vector<double>> head_pre, head_post;
  const std::vector<double>& features() const { return extractor.back(); }
  const std::vector<double>& actions() const { return head_post.back(); }
};

// Only graphs with the layout nn/export.hpp writes (docs/codegen.md). With
// its ensemble's draws.
FAgent float_agent(const nn::Bundle& b, std::size_t agent);
// The bundle's detector k (0-based in b.detectors).
FDetector float_detector(const nn::Bundle& b, std::size_t k);

// frames: HWC RGB uint8, px * px * 3 bytes each.
FAgentTrace run_agent(const FAgent& a, const std::uint8_t* frame_t, const std::uint8_t* frame_prev);
// The band's actions: the mean of the agent's own (`own_actions`, its
// run_agent's on the same frames) and its draws' (what the float policy
// flies, trainer::mean_action).
std::vector<double> band_actions(const FAgent& a, std::vector<double> own_actions,
                                 const std::uint8_t* frame_t, const std::uint8_t* frame_prev);
void run_head(const FAgent& a, const std::vector<double>& features,
              std::vector<std::vector<double>>& pre, std::vector<std::vector<double>>& post);

// DeepSHAP as the integer code computes it (rescale at every nonlinearity,
// multipliers moved back layer by layer, weighted mean over the background),
// recording max |M_l| per head layer into m_max. Returns A x F row-major.
std::vector<double> run_shap(const FAgent& a, const std::vector<double>& features,
                             const nn::Background& bg, std::vector<double>* m_max);

// shap: A x F row-major (row k = step k). Returns P(attack); dense1 (the ReLU
// layer's output) is written when not null.
// shap: the LSTM's rows, F values each (3, or 6 with the change rows).
double run_detector(const FDetector& d, const std::vector<double>& shap,
                    std::vector<double>* dense1 = nullptr);

double act_value(QAct a, double x);

}  // namespace jezero::codegen
