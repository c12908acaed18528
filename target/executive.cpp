// The two rate groups of docs/wcet.md (flight code: no heap, exceptions,
// RTTI, recursion or libm).
#include "target/executive.hpp"

namespace jezero::target {

void GncTask::activate(std::int32_t altitude_cm, GncCommand& out) {
  ++cycle_;
  const std::uint8_t* frame_t = frames_[current_];
  // select_agent returns 1..kAgents for every altitude.
  const auto gap =
      static_cast<std::uint32_t>(gen::kFrameGapSteps[gen::select_agent(altitude_cm) - 1]);
  const std::uint32_t back = gap < taken_ ? gap : taken_;
  const std::uint32_t back_slot = current_ >= back ? current_ - back : current_ + kSlots - back;
  const std::uint8_t* frame_prev = hold_ ? frames_[next_slot(current_)] : frames_[back_slot];
  FeaturesMessage& msg = links_.features.back();
  msg.cycle = cycle_;
  msg.agent = gen::gnc_step(frame_t, frame_prev, altitude_cm, msg.features, out.actions_q15);
  out.cycle = cycle_;
  out.agent = msg.agent;
  links_.features.publish();
  if (!hold_) {  // this frame joins the history
    current_ = next_slot(current_);
    taken_ += taken_ + 1U < kSlots ? 1U : 0U;
  }

  if (links_.decision.take()) {
    last_decision_ = links_.decision.front();
    decision_valid_ = true;
  }
  out.decision_valid = decision_valid_;
  out.suspect = decision_valid_ && last_decision_.above;
  out.attack = decision_valid_ && last_decision_.attack;
  out.p_attack_q15 = decision_valid_ ? last_decision_.p_attack_q15 : std::int16_t{0};
  out.decision_age = decision_valid_ ? cycle_ - last_decision_.cycle : 0U;
}

bool MonitorTask::activate() {
  if (!links_.features.take()) {
    ++idle_;
    return false;
  }
  const FeaturesMessage& in = links_.features.front();
  if (last_cycle_ != 0 && in.cycle > last_cycle_ + 1U) skipped_ += in.cycle - last_cycle_ - 1U;
  last_cycle_ = in.cycle;
  DecisionMessage& d = links_.decision.back();
  d.cycle = in.cycle;
  const bool chained = before_valid_ && before_agent_ == in.agent && before_cycle_ + 1U == in.cycle;
  d.status = gen::monitor_step(in.agent, in.features, chained ? before_ : nullptr, d.shap,
                               &d.p_attack_q15, &d.attack);
  before_valid_ = d.status == 0;
  before_agent_ = in.agent;
  before_cycle_ = in.cycle;
  for (int i = 0; i < gen::kActions * gen::kFeatures; ++i) before_[i] = d.shap[i];
  // The decision is on the average of P, at the agent's detector's
  // threshold, confirmed by k of the last n judged frames; a refused agent
  // (status != 0) leaves the average and the history alone.
  if (d.status == 0) {
    d.p_average_q15 = filter_.update(d.p_attack_q15, gen::kAlarmWeightQ15);
    d.above = d.p_average_q15 > gen::kAttackThresholdQ15[in.agent - 1];
    d.attack = persistence_.update(d.above, gen::kAlarmAtLeast, gen::kAlarmOfLast);
  } else {
    d.p_average_q15 = 0;
    d.above = false;
    d.attack = false;
  }
  last_ = d;
  links_.decision.publish();
  ++judged_;
  return true;
}

}  // namespace jezero::target
