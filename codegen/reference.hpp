#pragma once
// The integer reference interpreter: docs/integer-spec.md executed on a
// QFlight with plain loops and wide (int64) arithmetic, written from the
// spec and not from target/fixed.hpp, so that generated code matching it
// bit for bit means something. Rounding is a floor division written with
// `/`, saturation std::clamp, the rescale division the `/` operator.
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "codegen/qmodel.hpp"

namespace jezero::codegen::ref {

// Per tensor name: values that saturated and values seen (calibration report).
struct SatCount {
  std::map<std::string, std::pair<std::int64_t, std::int64_t>> by_tensor;
};

// The spec's operations, exposed for tests with hand-computed values.
std::int64_t round_shift(std::int64_t v, int s);  // round half up of v / 2^s
std::int16_t saturate(std::int64_t v, SatCount* sat = nullptr, const std::string& name = "");
std::int16_t lookup(const std::vector<std::int16_t>& table, std::int16_t x_q12);
// DeepLIFT rescale multipliers (Q14) from the wide pre-activations.
std::int16_t rescale_leaky(std::int64_t z, std::int64_t z0);
std::int16_t rescale_tanh(std::int64_t y, std::int64_t y0, std::int64_t z, std::int64_t z0, int zf);

// The head of one agent, per layer: pre = the stored output (the table input
// for tanh), post = after the table (= pre otherwise), wide = the
// pre-activation at Q(shap[l].wide_frac), int32 range.
struct HeadTrace {
  std::vector<std::vector<std::int16_t>> pre, post;
  std::vector<std::vector<std::int64_t>> wide;
};

// The spec's ensemble mean of n Q15 values summing to `sum`: sum / n rounded
// to nearest, ties away from zero.
std::int16_t mean_round(std::int64_t sum, int n);

// One network. frames: HWC RGB uint8. features: F, actions: A (Q15).
void network(const QFlight& q, const QNetwork& n, const std::uint8_t* frame_t,
             const std::uint8_t* frame_prev, std::int16_t* features, std::int16_t* actions,
             SatCount* sat = nullptr);
// What gnc_step returns: the features of the agent's own network (what
// DeepSHAP explains) and the band's actions, the mean_round of its networks'
// actions when it has draws. `sat` counts the agent's own network only.
void agent(const QFlight& q, const QAgent& a, const std::uint8_t* frame_t,
           const std::uint8_t* frame_prev, std::int16_t* features, std::int16_t* actions,
           SatCount* sat = nullptr);
HeadTrace head(const QFlight& q, const QAgent& a, const std::int16_t* features,
               SatCount* sat = nullptr);
// A x F SHAP values at Q(q.shap_frac), row-major.
void shap(const QFlight& q, const QAgent& a, const std::int16_t* features, std::int16_t* out,
          SatCount* sat = nullptr);
// P(attack) in Q15 from agent `agent`'s A x F SHAP values, by the detector
// that watches it; *attack = p > that detector's threshold. 0 and no attack for an agent
// not in 1..agents (as the generated detector_step). shap_prev: the same
// agent's values one step before, or nullptr (a change of zero); read only
// when q.detector_reads_change.
std::int16_t detector(const QFlight& q, int agent, const std::int16_t* shap,
                      const std::int16_t* shap_prev, bool* attack, SatCount* sat = nullptr);
// The detector's input rows: the A x F values, then (q.detector_reads_change)
// their change, sat16(shap - shap_prev), 0 without shap_prev.
std::vector<std::int16_t> detector_rows(const QFlight& q, const std::int16_t* shap,
                                        const std::int16_t* shap_prev, SatCount* sat = nullptr);

// 1-based agent index flying at this altitude.
int select_agent(const QFlight& q, std::int32_t altitude_cm);

}  // namespace jezero::codegen::ref
