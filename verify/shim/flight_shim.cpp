// Compiled by the verifier beside the generated sources into one shared
// object (verify/flight_library.cpp), never into the host tool: it re-exports
// the generated flight API with C linkage and default visibility (the rest
// of the object is built with -fvisibility=hidden, so calls inside it bind
// locally). Flight rules: no heap, no exceptions, fixed loops.
#include <type_traits>

#include "jezero_flight.hpp"
#include "verify/shim/flight_shim_abi.hpp"

namespace g = jezero::generated;
namespace s = jezero::verify::shim;

static_assert(g::kAgents <= s::kMaxAgents, "the shim carries at most kMaxAgents feature formats");

namespace {
// kBackground is one count for all agents (bundle format 1) or one per agent.
template <class T>
constexpr int32_t background_of(const T& counts, int k) {
  if constexpr (std::is_array_v<T>) {
    return counts[k];
  } else {
    return counts;
  }
}
}  // namespace

#define JEZERO_SHIM_EXPORT __attribute__((visibility("default")))

extern "C" {

JEZERO_SHIM_EXPORT void jezero_shim_constants(s::FlightConstants* out) {
  out->shim_abi_version = s::kShimAbiVersion;
  out->frame_px = g::kFramePx;
  out->frame_bytes = g::kFrameBytes;
  out->features = g::kFeatures;
  out->actions = g::kActions;
  out->agents = g::kAgents;
  for (int k = 0; k < s::kMaxAgents; ++k) {
    out->features_frac[k] = k < g::kAgents ? g::kFeaturesFrac[k] : 0;
    out->background[k] = k < g::kAgents ? background_of(g::kBackground, k) : 0;
  }
  out->actions_frac = g::kActionsFrac;
  out->shap_frac = g::kShapFrac;
  out->attack_frac = g::kAttackFrac;
  for (int k = 0; k < s::kMaxAgents; ++k)
    out->attack_threshold_q15[k] = k < g::kAgents ? g::kAttackThresholdQ15[k] : int16_t{0};
  out->alarm_weight_q15 = g::kAlarmWeightQ15;
  out->alarm_at_least = g::kAlarmAtLeast;
  out->alarm_of_last = g::kAlarmOfLast;
  out->detector_reads_change = g::kDetectorReadsChange ? 1 : 0;
  out->thrust_xy_max_n = g::kThrustXyMaxN;
  out->thrust_z_max_n = g::kThrustZMaxN;
  out->gnc_arena_bytes = g::kGncArenaBytes;
  out->monitor_arena_bytes = g::kMonitorArenaBytes;
}

JEZERO_SHIM_EXPORT int32_t jezero_shim_gnc_step(const uint8_t* frame_t, const uint8_t* frame_prev,
                                                int32_t altitude_cm, int16_t* features_out,
                                                int16_t* actions_out) {
  return g::gnc_step(frame_t, frame_prev, altitude_cm, features_out, actions_out);
}

JEZERO_SHIM_EXPORT int32_t jezero_shim_monitor_step(int32_t agent, const int16_t* features,
                                                    const int16_t* shap_prev, int16_t* shap_out,
                                                    int16_t* p_attack_q15, bool* attack) {
  return g::monitor_step(agent, features, shap_prev, shap_out, p_attack_q15, attack);
}

JEZERO_SHIM_EXPORT int32_t jezero_shim_select_agent(int32_t altitude_cm) {
  return g::select_agent(altitude_cm);
}

}  // extern "C"
