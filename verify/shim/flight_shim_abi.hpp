#pragma once
// The C interface between the verifier (host) and a generated flight library
// it compiled and loaded with dlopen. The generated API is C++ in namespace
// jezero::generated; flight_shim.cpp, compiled beside the generated sources
// into the same shared object, re-exports it under these unmangled names so
// that dlsym finds them, and copies the generated constants into one struct
// so the host never needs the generated header. Both sides include this
// file; it follows the flight rules (plain data, fixed sizes).
#include <cstdint>

namespace jezero::verify::shim {

inline constexpr int32_t kShimAbiVersion = 6;
inline constexpr int kMaxAgents = 8;

struct FlightConstants {
  int32_t shim_abi_version;
  int32_t frame_px, frame_bytes, features, actions, agents;
  int32_t background[kMaxAgents];     // DeepSHAP background samples of agent k
  int32_t features_frac[kMaxAgents];  // agent k's features are Q(features_frac[k-1])
  int32_t actions_frac, shap_frac, attack_frac;
  int16_t attack_threshold_q15[kMaxAgents];  // agent k's monitor: attack when P > [k-1]
  int32_t alarm_weight_q15;               // the executive's alarm average (target/alarm_filter.hpp)
  int32_t alarm_at_least, alarm_of_last;  // its persistence check: k of the last n frames
  int32_t detector_reads_change;          // 1: monitor_step reads shap_prev (the change), 0: not
  double thrust_xy_max_n, thrust_z_max_n;  // N
  int32_t gnc_arena_bytes, monitor_arena_bytes;
};

}  // namespace jezero::verify::shim

extern "C" {
// Symbols the shim exports (names looked up with dlsym).
using JezeroShimConstantsFn = void (*)(jezero::verify::shim::FlightConstants* out);
using JezeroShimGncStepFn = int32_t (*)(const uint8_t* frame_t, const uint8_t* frame_prev,
                                        int32_t altitude_cm, int16_t* features_out,
                                        int16_t* actions_out);
using JezeroShimMonitorStepFn = int32_t (*)(int32_t agent, const int16_t* features,
                                            const int16_t* shap_prev, int16_t* shap_out,
                                            int16_t* p_attack_q15, bool* attack);
using JezeroShimSelectAgentFn = int32_t (*)(int32_t altitude_cm);
}

#define JEZERO_SHIM_CONSTANTS "jezero_shim_constants"
#define JEZERO_SHIM_GNC_STEP "jezero_shim_gnc_step"
#define JEZERO_SHIM_MONITOR_STEP "jezero_shim_monitor_step"
#define JEZERO_SHIM_SELECT_AGENT "jezero_shim_select_agent"
