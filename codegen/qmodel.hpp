#pragma once
// The quantised flight model: every number the emitted code holds, with its
// format, decided once by codegen/quantise.cpp and read by the emitter, the
// integer reference interpreter and the report. Formats follow
// docs/integer-spec.md: int16 tensors at Q(frac), accumulators int32 or int64.
#include <cstdint>
#include <string>
#include <vector>

#include "target/fixed.hpp"

namespace jezero::codegen {

enum class QAct { None, LeakyRelu, Relu, Tanh, Sigmoid };
const char* qact_name(QAct a);

// What the report says about one int16 tensor.
struct TensorInfo {
  std::string name;
  int size = 0;  // values
  int frac = 0;  // Q(frac): real = q * 2^-frac
  int word_bits =
      16;  // int16, 24 for a wide tensor (int32 storage), 32 for the wide pre-activations
  double calib_max = 0.0;        // max |float value| over the calibration data
  double interval_max = 0.0;     // max |value| proved by interval arithmetic from the input bounds
  std::int64_t saturated = 0;    // integer values that saturated on the calibration data
  std::int64_t samples = 0;      // integer values seen on the calibration data
  double format_max() const;     // largest representable |value|
  double headroom_bits() const;  // log2(format_max / calib_max)
};

// Conv 3x3 (stride 1, pad 1) or dense, followed by `act`. For None /
// LeakyRelu / Relu the stored output is the activation of the exact
// accumulator, rounded by acc_frac - out_frac bits and saturated, so
// out_frac is chosen from the post-activation range; for Tanh / Sigmoid
// out_frac is 12 (the table input) and a table gives the Q15 post-activation.
struct QLayer {
  enum class Kind { Conv, Dense } kind = Kind::Dense;
  std::string name;
  int in = 0, out = 0;  // dense: widths; conv: channels
  int px = 0;           // conv: square input/output size in px
  int in_frac = 0, w_frac = 0, out_frac = 0;
  // 16, or target::kWideBits: the output is a wide tensor (int24 in int32,
  // 8 more fraction bits than int16 over the same range; docs/integer-spec.md).
  int out_bits = 16;
  bool acc64 = false;      // int64 accumulator (the range analysis demands it)
  double acc_bound = 0.0;  // proved max |accumulator| (+ rounding), in LSBs
  // Sign-aware proof (exact integers, from the input tensor's [lo, hi] in
  // LSBs): every partial sum of the accumulator lies in [acc_lo, acc_hi].
  // acc64 is false when that range fits int32.
  std::int64_t acc_lo = 0, acc_hi = 0;
  // With acc64: int32 partial sums over blocks of `block` inputs (conv:
  // input channels, 9 taps each) widened into the int64 accumulator, proved
  // to fit int32 block by block; 0 = int64 for every product.
  int block = 0;
  // Dense with acc64: each block is summed as 2^8 sum x (w >> 8) + sum x (w & 255),
  // two int32 sums (target::dot_split), proved block by block.
  bool split = false;
  // Conv with int64 per product (block 0): the block (channels) of the same
  // split sums, proved as well, which target::conv3x3 uses on vector targets
  // (target::kVectorInt32); 0 when not even one channel fits.
  int split_block = 0;
  std::vector<std::int16_t> w;  // conv [out][in][3][3], dense [out][in]
  std::vector<std::int64_t> b;  // out, at Q(in_frac + w_frac)
  QAct act = QAct::None;
  int acc_frac() const { return in_frac + w_frac; }
  int shift() const { return acc_frac() - out_frac; }
  int post_frac() const { return act == QAct::Tanh || act == QAct::Sigmoid ? 15 : out_frac; }
  std::int64_t macs() const;
  // How the report and the array comments name split_block ("" when 0).
  std::string split_note() const;
  std::int64_t params() const { return static_cast<std::int64_t>(w.size() + b.size()); }
};

// The rescale rule through one head layer, for DeepSHAP.
struct QShapLayer {
  int m_frac = 0;          // format of the multipliers M_l w.r.t. this layer's input
  bool acc64 = false;      // accumulator of M_l = G W
  double acc_bound = 0.0;  // LSBs
  int block = 0;           // with acc64: int32 blocks of this many k (as QLayer::block)
  // The pre-activation kept wide for the rescale rule: int32 at Q(wide_frac).
  int wide_frac = 0;
  std::vector<std::int32_t> bg_wide;  // background [N][out] wide pre-activations (activated layers)
  std::vector<std::int16_t> bg_post;  // background [N][out] tanh outputs, Q15 (tanh layer only)
};

// One network of an agent's band: the convs over each frame, the extractor
// and the actor head, with the report's view of their tensors.
struct QNetwork {
  std::vector<QLayer> conv;       // over each frame (uint8 HWC in, the 1/255 folded in)
  std::vector<QLayer> extractor;  // dense, over [current maps | previous maps] CHW
  std::vector<QLayer> head;       // features -> actions (the actor head)
  std::vector<TensorInfo> tensors;
};

// The agent's own network (the QNetwork base: the one DeepSHAP explains and
// the detector watches) and what explains it.
struct QAgent : QNetwork {
  int index = 1;
  std::int32_t alt_min_cm = INT32_MIN;  // inclusive; INT32_MIN = open
  std::int32_t alt_max_cm = INT32_MAX;  // exclusive; INT32_MAX = open
  int frame_gap_steps = 1;              // frame_prev is this many control periods old
  // The other draws of an ensemble (nn::AgentModel::ensemble), each
  // quantised on its own calibration maxima: the band's actions are the
  // rounded mean of the Q15 actions of the agent's network and of these
  // (docs/integer-spec.md, "The ensemble mean"). Empty: one network.
  std::vector<QNetwork> draws;
  std::vector<QShapLayer> shap;  // one per head layer
  // This agent's DeepSHAP background: features at its features format and
  // Q16 weights summing to 65536.
  int background = 0;                        // N
  std::vector<std::int16_t> bg_features;     // [N][F]
  std::vector<std::int32_t> bg_weights_q16;  // N
  // Largest |bundle background feature - its int16 value|: 0 when the bundle
  // stores the background on a grid the features format holds (nn/deepshap.hpp
  // kBackgroundGridBits); else float and fixed DeepSHAP explain against
  // slightly different backgrounds, and the report says so.
  double bg_rounding_max = 0.0;
  int detector = 0;  // the detector that watches it: QFlight::detectors[detector]
  int networks() const { return 1 + static_cast<int>(draws.size()); }
};

struct QDetector {
  // "detector" when one watches every agent, "detectorK" for agent K's own:
  // the prefix of its tensors and of its generated symbols.
  std::string name = "detector";
  int features = 0, hidden = 0;
  int x_frac = 0, w_frac = 0, r_frac = 0;  // acc frac = x_frac + w_frac = 15 + r_frac
  bool acc64 = false;
  double acc_bound = 0.0;
  target::LstmPlan plan = target::LstmPlan::Int64;  // how the gates are summed (lstm_step)
  std::vector<std::int16_t> w;  // [4H][F], gates i, o, f, c (emitted gate-minor)
  std::vector<std::int16_t> r;  // [4H][H]
  std::vector<std::int64_t> b;  // 4H at Q(acc frac)
  std::vector<QLayer> head;     // dense ReLU, dense Sigmoid
  std::vector<TensorInfo> tensors;
  std::int16_t attack_threshold_q15 = 16384;  // attack when p_attack (Q15) > it
  int acc_frac() const { return x_frac + w_frac; }
  int shift() const { return acc_frac() - 12; }
  // The plan in words, for the report and the generated array's comment.
  std::string plan_note() const;
};

struct QFlight {
  std::string bundle_sha256;  // of the manifest
  int px = 24, channels = 3, features = 16, actions = 3;
  std::vector<QAgent> agents;
  int shap_frac = 0;  // format of the SHAP values (and the detector input)
  TensorInfo shap_info;
  // The change the detectors read (detector_reads_change only), in the SHAP
  // format: sat16(shap - shap_prev).
  TensorInfo shap_change_info;
  std::vector<QDetector> detectors;       // one for every agent, or one per agent
  std::int32_t alarm_weight_q15 = 32768;  // the executive's alarm average: newest frame's weight
  // The executive's persistence check: an attack when at least alarm_at_least
  // of the last alarm_of_last judged frames were above the threshold.
  std::int32_t alarm_at_least = 1, alarm_of_last = 1;
  // The detectors read the A SHAP rows, then (when true) the A rows of their
  // change since the same agent's step before, saturated to int16
  // (nn::Bundle::detector_reads_change).
  bool detector_reads_change = false;
  int detector_steps() const { return detector_reads_change ? 2 * actions : actions; }
  const QDetector& detector_of(const QAgent& a) const {
    return detectors.at(static_cast<std::size_t>(a.detector));
  }
  std::vector<std::int16_t> tanh_table, sigmoid_table;  // kTableEntries each
  double thrust_xy_max_n = 0.0, thrust_z_max_n = 0.0;   // N
};

}  // namespace jezero::codegen
