#include "trainer/attack_flight.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

#include "nn/export.hpp"
#include "nn/tensor.hpp"
#include "target/alarm_filter.hpp"
#include "trainer/bundle_scenario.hpp"
#include "trainer/shap_dataset.hpp"

namespace jezero::trainer {

// The scenario, the bundle and the flight code bound alarm_k_of_n alike.
static_assert(sim::kMaxAlarmFrames == nn::kMaxAlarmFrames &&
              nn::kMaxAlarmFrames == target::kMaxAlarmFrames);

BundleAgents BundleAgents::load(const std::filesystem::path& dir, const sim::Scenario& sc) {
  BundleAgents a;
  a.bundle = nn::read_bundle(dir);
  check_frame_gaps(a.bundle, dir.string(), sc);
  a.band = band_actors(a.bundle);
  for (const nn::AgentModel& m : a.bundle.agents)
    a.explainers.emplace_back(nn::actor_head_from_graph(m.graph, m.file),
                              agent_background(a.bundle, m.index));
  return a;
}

std::vector<nn::Detector<float>> bundle_detectors(const nn::Bundle& b) {
  std::vector<nn::Detector<float>> out;
  for (const nn::DetectorModel& d : b.detectors)
    out.push_back(nn::detector_from_graph(d.graph, b.arch, d.file));
  return out;
}

DetectorMonitor::DetectorMonitor(const nn::Bundle& b)
    : detectors_(bundle_detectors(b)),
      alarm_weight_(b.alarm_average_weight),
      alarm_at_least_(b.alarm_at_least),
      alarm_of_last_(b.alarm_of_last),
      reads_change_(b.detector_reads_change) {
  for (const nn::AgentModel& a : b.agents) {
    of_agent_.push_back(b.detector_index(a.index));
    threshold_.push_back(b.detector_threshold(a.index));
  }
}

double DetectorMonitor::threshold(int agent) const {
  if (agent < 1 || agent > static_cast<int>(threshold_.size()))
    throw std::out_of_range("DetectorMonitor: no agent " + std::to_string(agent));
  return threshold_[static_cast<std::size_t>(agent - 1)];
}

double DetectorMonitor::p_attack(int agent, const nn::Mat<float>& shap,
                                 const nn::Mat<float>& previous) {
  if (agent < 1 || agent > static_cast<int>(of_agent_.size()))
    throw std::out_of_range("DetectorMonitor: no agent " + std::to_string(agent));
  if (reads_change_ && (previous.rows() != shap.rows() || previous.cols() != shap.cols()))
    throw std::invalid_argument("DetectorMonitor: previous SHAP matrix of another shape");
  nn::Detector<float>& d = detectors_[of_agent_[static_cast<std::size_t>(agent - 1)]];
  const std::vector<float> rows = nn::row_major<float>(shap),
                           before = reads_change_ ? nn::row_major<float>(previous) : rows;
  column_.resize(static_cast<Eigen::Index>(reads_change_ ? 2 * rows.size() : rows.size()), 1);
  nn::detector_input(rows.data(), before.data(), rows.size(), reads_change_, column_.data());
  return static_cast<double>(d.forward(column_, pass_)(0, 0));
}

double DetectorMonitor::next(int step, int agent, const nn::Mat<float>& shap) {
  const bool chained = nn::is_step_after(last_agent_, last_step_, agent, step);
  const double p = p_attack(agent, shap, chained ? last_ : shap);
  observe(step, agent, shap);
  return p;
}

void DetectorMonitor::observe(int step, int agent, const nn::Mat<float>& shap) {
  last_ = shap;
  last_step_ = step;
  last_agent_ = agent;
}

LoopResult fly_in_loop(sim::LandingEnv& env, std::uint64_t seed, BundleAgents& agents,
                       VisionPolicy& policy, const LoopOptions& o) {
  if (o.recovery == Recovery::kDeadReckoning && (o.navigation == nullptr || o.guidance == nullptr))
    throw std::invalid_argument("fly_in_loop: dead reckoning needs a navigation filter and a law");
  LoopResult res;
  env.set_camera_tamper(o.tamper);
  env.reset(seed);
  if (o.navigation != nullptr) o.navigation->start(env.state().mass_kg);
  Eigen::Vector3d trusted = Eigen::Vector3d::Zero();
  bool have_trusted = false;
  int distrust_left = 0, triggers_in_row = 0;
  // The executive's average of P and its persistence check
  // (target/alarm_filter.hpp), from the first monitored frame.
  double p_average = std::numeric_limits<double>::quiet_NaN();
  target::AlarmPersistence persistence;
  while (!env.done() && (o.stop_at_step < 0 || env.steps() < o.stop_at_step)) {
    FrameRecord fr;
    fr.step = env.steps();
    fr.agent = env.agent();
    fr.attacked = o.tamper != nullptr && o.window.covers(fr.step);
    Eigen::Vector3d a = policy.act(env);
    const auto& f = policy.last_features();
    // A monitor that reads the change needs the frame before the window too.
    const bool judge = o.monitor != nullptr && (!o.monitor_only_in_window || fr.attacked);
    if (o.monitor != nullptr && !judge && o.monitor->reads_change() && o.window.covers(fr.step + 1))
      o.monitor->observe(
          fr.step, fr.agent,
          agents.explainers.at(static_cast<std::size_t>(fr.agent - 1)).explain(f.data()));
    if (judge) {
      fr.p_attack = o.monitor->next(
          fr.step, fr.agent,
          agents.explainers.at(static_cast<std::size_t>(fr.agent - 1)).explain(f.data()));
      p_average = std::isnan(p_average)
                      ? fr.p_attack
                      : p_average + o.monitor->alarm_weight() * (fr.p_attack - p_average);
      fr.p_average = p_average;
      fr.above = p_average > o.monitor->threshold(fr.agent);
      fr.alarm =
          persistence.update(fr.above, o.monitor->alarm_at_least(), o.monitor->alarm_of_last());
    }
    const bool floor_passed =
        std::isnan(o.recovery_threshold) || fr.p_average > o.recovery_threshold;
    const bool suspect = fr.above && floor_passed;
    // What starts the distrust: each suspect frame (the default), or only
    // the executive's alarm, k of the last n.
    const bool trigger = o.distrust_on_alarm ? fr.alarm && floor_passed : suspect;
    triggers_in_row = trigger ? triggers_in_row + 1 : 0;
    const bool recovers =
        o.recovery != Recovery::kNone && ((o.recovery_bands >> (fr.agent - 1)) & 1u) != 0;
    if (recovers && trigger && (distrust_left > 0 || triggers_in_row >= o.confirm_alarms))
      distrust_left = o.distrust_steps;
    // A suspect frame is not flown either, even before an alarm confirms
    // it: the executive flies its recovery command for that step.
    const bool distrust = distrust_left > 0 || (recovers && suspect);
    // The altimeter that chooses the agent is not the camera: it always corrects.
    const double altitude_m = env.state().p_m.z();
    if (o.navigation != nullptr) {
      // A suspect frame, confirmed or not, does not reach the navigation.
      if (distrust || suspect) {
        o.navigation->correct_altitude(altitude_m);
      } else {
        o.navigation->correct(fr.agent, f.data(), altitude_m);
      }
    }
    if (distrust) {
      if (o.recovery == Recovery::kHoldCommand && have_trusted) {
        a = trusted;
        fr.distrusted = true;
      } else if (o.recovery == Recovery::kDeadReckoning && o.navigation->ready()) {
        // v0, the speed the powered descent began at, is the entry phase's
        // hand-over, known before the camera is ever used.
        a = o.guidance->action(o.navigation->estimate(), env.v0_mps());
        fr.distrusted = true;
      }
      distrust_left = std::max(0, distrust_left - 1);
    } else {
      trusted = a;
      have_trusted = true;
    }
    if (o.keep_features) fr.features = f;
    res.frames.push_back(std::move(fr));
    env.step(a);
    if (o.navigation != nullptr) o.navigation->predict(env.dynamics().thrust_from_action(a));
  }
  res.outcome = env.last().outcome;
  res.steps = env.steps();
  env.set_camera_tamper(nullptr);
  return res;
}

}  // namespace jezero::trainer
