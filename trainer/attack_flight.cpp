#include "trainer/attack_flight.hpp"

#include "nn/export.hpp"
#include "trainer/bundle_scenario.hpp"
#include "trainer/shap_dataset.hpp"

namespace jezero::trainer {

BundleAgents BundleAgents::load(const std::filesystem::path& dir, const sim::Scenario& sc) {
  BundleAgents a;
  a.bundle = nn::read_bundle(dir);
  check_frame_gaps(a.bundle, dir.string(), sc);
  for (const nn::AgentModel& m : a.bundle.agents) {
    a.actors.push_back(nn::actor_from_graph(m.graph, a.bundle.arch, m.file));
    a.explainers.emplace_back(nn::actor_head_from_graph(m.graph, m.file),
                              agent_background(a.bundle, m.index));
  }
  return a;
}

DetectorMonitor::DetectorMonitor(const nn::Detector<float>& detector, double threshold)
    : detector_(detector), threshold_(threshold) {}

double DetectorMonitor::p_attack(const nn::Mat<float>& shap) {
  column_.resize(shap.size(), 1);
  for (Eigen::Index a = 0; a < shap.rows(); ++a)
    for (Eigen::Index f = 0; f < shap.cols(); ++f) column_(a * shap.cols() + f) = shap(a, f);
  return static_cast<double>(detector_.forward(column_, pass_)(0, 0));
}

LoopResult fly_in_loop(sim::LandingEnv& env, std::uint64_t seed, BundleAgents& agents,
                       VisionPolicy& policy, const LoopOptions& o) {
  LoopResult res;
  env.set_camera_tamper(o.tamper);
  env.reset(seed);
  Eigen::Vector3d trusted = Eigen::Vector3d::Zero();
  bool have_trusted = false;
  int hold_left = 0;
  while (!env.done() && (o.stop_at_step < 0 || env.steps() < o.stop_at_step)) {
    FrameRecord fr;
    fr.step = env.steps();
    fr.agent = env.agent();
    fr.attacked = o.tamper != nullptr && o.window.covers(fr.step);
    Eigen::Vector3d a = policy.act(env);
    if (o.monitor != nullptr && (!o.monitor_only_in_window || fr.attacked)) {
      const auto& f = policy.last_features();
      fr.p_attack = o.monitor->p_attack(
          agents.explainers.at(static_cast<std::size_t>(fr.agent - 1)).explain(f.data()));
      fr.alarm = fr.p_attack > o.monitor->threshold();
    }
    if (o.hold_steps > 0) {
      if (fr.alarm) hold_left = o.hold_steps;
      if (hold_left > 0 && have_trusted) {
        a = trusted;
        fr.held = true;
      }
      if (hold_left > 0) {
        --hold_left;
      } else {
        trusted = a;
        have_trusted = true;
      }
    }
    if (o.keep_features) fr.features = policy.last_features();
    res.frames.push_back(std::move(fr));
    env.step(a);
  }
  res.outcome = env.last().outcome;
  res.steps = env.steps();
  env.set_camera_tamper(nullptr);
  return res;
}

}  // namespace jezero::trainer
