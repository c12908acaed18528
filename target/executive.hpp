#pragma once
// The flight executive (docs/wcet.md): two rate groups, one per core, each
// a passive component the platform activates once per control period.
//   GncTask (core 0): the newest camera frame and the one the agent for the
//     altitude pairs it with (kFrameGapSteps of that agent back, from a ring
//     of kFrameHistory frames), extractor and actor head (generated
//     gnc_step); hands the agent and its 16 features to the monitor.
//   MonitorTask (core 1): DeepSHAP of that agent's head and the LSTM detector
//     (generated monitor_step) on the newest features and, for detectors
//     that read it, the change since the same agent's previous cycle; hands
//     the decision back, which the GNC task reports with its next command.
// The two exchange data only through Handover (wait-free, no lock), so a
// slow or stopped monitor never delays the thrust command. Every buffer is
// a fixed array sized by the generated constants; the objects are meant to
// be defined statically, one of each per program (the generated arenas are
// per task, the steps are not reentrant). Compiled together with the
// generated sources of one bundle (their folder on the include path).
// Flight rules: no heap, no exceptions, no RTTI, no recursion, no libm.
#include <cstdint>

#include "jezero_flight.hpp"
#include "target/alarm_filter.hpp"
#include "target/handover.hpp"

namespace jezero::target {

namespace gen = jezero::generated;

// GNC -> monitor: what the monitor explains.
struct FeaturesMessage {
  std::uint32_t cycle = 0;  // GNC activation it came from (1, 2, ...)
  std::int32_t agent = 0;   // 1..kAgents
  std::int16_t features[gen::kFeatures] = {};
};

// Monitor -> GNC: the attack decision on one FeaturesMessage.
struct DecisionMessage {
  std::uint32_t cycle = 0;         // GNC activation whose features were judged
  std::int32_t status = 0;         // monitor_step's: 0, or kErrBadAgent
  std::int16_t p_attack_q15 = 0;   // P(attack) of this frame, Q15
  std::int16_t p_average_q15 = 0;  // its exponential average (kAlarmWeightQ15), Q15
  // p_average above the agent's detector's threshold: this frame is suspect
  // (navigation should not use it).
  bool above = false;
  // The alarm: above in at least kAlarmAtLeast of the last kAlarmOfLast
  // judged frames (target::AlarmPersistence).
  bool attack = false;
  std::int16_t shap[gen::kActions * gen::kFeatures] = {};  // Q(kShapFrac), for telemetry
};

// The two hand-overs, shared by the tasks (define it statically).
struct Links {
  Handover<FeaturesMessage> features;
  Handover<DecisionMessage> decision;
};

// What one GNC activation commands and reports.
struct GncCommand {
  std::uint32_t cycle = 0;
  std::int32_t agent = 0;
  std::int16_t actions_q15[gen::kActions] = {};  // [-1, 1] at Q15 (docs/codegen.md thrust map)
  // The newest decision the monitor has handed back (valid once one exists).
  bool decision_valid = false;
  bool suspect = false;  // the judged frame was above the threshold
  bool attack = false;
  std::int16_t p_attack_q15 = 0;
  std::uint32_t decision_age = 0;  // activations since the judged features (1 = last cycle's)
};

class GncTask {
 public:
  explicit GncTask(Links& links) : links_(links) {}
  // The buffer the camera fills (HWC RGB, kFrameBytes) before the next
  // activation; the frames before it are kept by the task.
  std::uint8_t* camera_frame() { return frames_[current_]; }
  // For harnesses that replay recorded pairs (with hold_frames): the buffer
  // the next activation takes as the previous frame.
  std::uint8_t* previous_frame() { return frames_[next_slot(current_)]; }
  // One control period. The previous frame is the one kFrameGapSteps of the
  // agent back, or the oldest since the first activation when fewer were
  // taken (on the first, the current one: the simulator does the same).
  void activate(std::int32_t altitude_cm, GncCommand& out);
  // Harness support: forget the frame history (next activation is a first).
  void restart() { taken_ = 0; }
  // For replaying recorded pairs: the next activation uses both buffers as
  // they are and does not rotate them afterwards.
  void hold_frames(bool hold) { hold_ = hold; }

 private:
  Links& links_;
  static constexpr std::uint32_t kSlots = gen::kFrameHistory;
  static_assert(kSlots >= 2, "the ring holds the current frame and at least one before it");
  static std::uint32_t next_slot(std::uint32_t s) { return s + 1U == kSlots ? 0U : s + 1U; }

  std::uint8_t frames_[kSlots][gen::kFrameBytes] = {};
  std::uint32_t current_ = 0;  // slot the camera fills
  std::uint32_t taken_ = 0;    // frames before the current one, up to kSlots - 1
  std::uint32_t cycle_ = 0;
  bool hold_ = false;
  DecisionMessage last_decision_{};
  bool decision_valid_ = false;
};

class MonitorTask {
 public:
  explicit MonitorTask(Links& links) : links_(links) {}
  // One monitor period: when the GNC task has handed over fresh features,
  // explain and judge them and hand the decision back (true); otherwise
  // nothing to do (false, counted as idle).
  bool activate();
  std::uint32_t judged() const { return judged_; }
  std::uint32_t idle() const { return idle_; }
  // Cycles the GNC task ran that the monitor never judged (it fell behind).
  std::uint32_t skipped() const { return skipped_; }
  const DecisionMessage& last() const { return last_; }
  // Harness support: the next descent starts the alarm average and its
  // persistence check again, and its first judgement has no step before.
  void restart() {
    filter_.reset();
    persistence_.reset();
    before_valid_ = false;
  }

 private:
  Links& links_;
  AlarmFilter filter_{};
  AlarmPersistence persistence_{};
  // The last judged matrix: the detector reads the change since it when it
  // was the same agent's, one GNC cycle before (kDetectorReadsChange).
  std::int16_t before_[gen::kActions * gen::kFeatures] = {};
  std::int32_t before_agent_ = 0;
  std::uint32_t before_cycle_ = 0;
  bool before_valid_ = false;
  DecisionMessage last_{};
  std::uint32_t last_cycle_ = 0;
  std::uint32_t judged_ = 0, idle_ = 0, skipped_ = 0;
};

}  // namespace jezero::target
