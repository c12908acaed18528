#pragma once
// Calibration, range analysis and quantisation: a model bundle and
// calibration frames in, the QFlight (every integer and format of the
// emitted code) out. Formats come from the calibration maxima (clean and
// attacked frames); accumulator widths from a proof by interval arithmetic
// on the int16-saturated inputs (docs/integer-spec.md, "Range analysis").
#include <cstdint>
#include <vector>

#include "codegen/float_model.hpp"
#include "codegen/qmodel.hpp"
#include "nn/bundle.hpp"

namespace jezero::codegen {

// One observation [I_t, I_(t-1)]: HWC RGB uint8, px * px * 3 bytes each.
struct FramePair {
  std::vector<std::uint8_t> t, prev;
  double eps = 0.0;  // stand-in attack strength (0 = clean), in 1/255 units of the frame
};

struct QuantiseOptions {
  int shap_frames = 64;  // calibration frames per agent that also calibrate DeepSHAP
};

struct Quantised {
  QFlight q;
  std::vector<FAgent> agents;
  std::vector<FDetector> detectors;         // as QFlight::detectors
  std::vector<nn::Background> backgrounds;  // per agent (index agent - 1)
};

// Throws InputError when the bundle is outside what codegen supports and
// std::runtime_error when the range analysis cannot prove an accumulator.
Quantised quantise(const nn::Bundle& b, const std::vector<FramePair>& calibration,
                   const QuantiseOptions& opt = {});

// The generated tanh / sigmoid tables (target/fixed.hpp kTable*).
std::vector<std::int16_t> make_table(QAct f);

// Largest n with max_abs * 2^n <= 32767, clamped to [lo, hi].
int frac_for(double max_abs, int lo, int hi);

}  // namespace jezero::codegen
