// Runs the generated flight code on random and extreme inputs under UBSan
// (tests/codegen/flight_matrix.sh); any undefined behaviour aborts.
#include <cstdint>
#include <cstdio>

#include "jezero_flight.hpp"

namespace g = jezero::generated;

int main() {
  static uint8_t ft[g::kFrameBytes], fp[g::kFrameBytes];
  int16_t features[g::kFeatures], actions[g::kActions], shap[g::kActions * g::kFeatures],
      before[g::kActions * g::kFeatures] = {};
  uint32_t s = 12345u;
  auto next = [&s] {
    s = s * 1664525u + 1013904223u;
    return s >> 8;
  };
  const int32_t altitudes[] = {INT32_MIN, -100, 0, 2999, 3000, 39999, 40000, INT32_MAX};
  long checksum = 0;
  for (int trial = 0; trial < 60; ++trial) {
    for (int i = 0; i < g::kFrameBytes; ++i) {
      const int mode = trial % 4;
      ft[i] = static_cast<uint8_t>(mode == 0 ? 0 : mode == 1 ? 255 : next() & 255u);
      fp[i] = static_cast<uint8_t>(mode == 3 ? (i & 1 ? 255 : 0) : next() & 255u);
    }
    const int32_t agent = g::gnc_step(ft, fp, altitudes[trial % 8], features, actions);
    int16_t p = 0;
    bool attack = false;
    if (g::monitor_step(agent, features, nullptr, shap, &p, &attack) != 0) return 1;
    checksum += actions[0] + p;
    // The matrix just explained as the next one's step before.
    for (int i = 0; i < g::kActions * g::kFeatures; ++i) before[i] = shap[i];
    // Extreme features and SHAP matrices straight into the monitor.
    for (int i = 0; i < g::kFeatures; ++i)
      features[i] =
          static_cast<int16_t>(trial % 3 == 0   ? 32767
                               : trial % 3 == 1 ? -32768
                                                : static_cast<int>(next() & 0xFFFFu) - 32768);
    for (int i = 0; i < g::kActions * g::kFeatures; ++i)
      shap[i] = static_cast<int16_t>(trial % 2 == 0 ? (i & 1 ? 32767 : -32768)
                                                    : static_cast<int>(next() & 0xFFFFu) - 32768);
    // Extreme changes too: the step before at the other end of the range.
    checksum += g::detector_step(1 + trial % g::kAgents, shap, before);
    checksum += g::detector_step(1 + trial % g::kAgents, shap, nullptr);
    checksum += g::detector_step(0, shap, before);  // no such agent: 0
    if (g::monitor_step(1 + trial % 3, features, before, shap, &p, &attack) != 0) return 1;
  }
  int16_t p = 0;
  bool attack = false;
  if (g::monitor_step(0, features, nullptr, shap, &p, &attack) != g::kErrBadAgent) return 1;
  std::printf("ubsan run clean (checksum %ld)\n", checksum);
  return 0;
}
