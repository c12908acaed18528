#include "trainer/vision_policy.hpp"

#include <stdexcept>
#include <string>

#include "nn/export.hpp"
#include "nn/frame_input.hpp"

namespace jezero::trainer {

FrameActor::FrameActor(int px)
    : px_(px), frame_t_(static_cast<std::size_t>(3 * px * px)), frame_prev_(frame_t_.size()) {}

void FrameActor::run(nn::Actor<float>& actor, const std::uint8_t* current,
                     const std::uint8_t* previous) {
  features_.resize(static_cast<std::size_t>(actor.trunk.in()));
  nn::frame_hwc_to_chw(current, px_, frame_t_.data());
  nn::frame_hwc_to_chw(previous, px_, frame_prev_.data());
  actor.act(frame_t_.data(), frame_prev_.data(), features_.data(), action_);
}

BandActors band_actors(const nn::Bundle& b) {
  BandActors out;
  for (const nn::AgentModel& a : b.agents) {
    out.actors.push_back(nn::actor_from_graph(a.graph, b.arch, a.file));
    auto& members = out.ensembles.emplace_back();
    for (const nn::EnsembleMember& e : a.ensemble)
      members.push_back(nn::actor_from_graph(e.graph, b.arch, e.file));
  }
  return out;
}

void BandActors::check(const char* who) const {
  if (actors.empty()) throw std::invalid_argument(std::string(who) + ": no actors");
  if (!ensembles.empty() && ensembles.size() != actors.size())
    throw std::invalid_argument(std::string(who) +
                                ": ensembles must be empty or one list per agent");
}

VisionPolicy::VisionPolicy(BandActors agents, int px)
    : band_(std::move(agents)), run_(px), member_(px) {
  band_.check("VisionPolicy");
}

Eigen::Vector3d mean_action(FrameActor& run, FrameActor& member, nn::Actor<float>& actor,
                            std::span<nn::Actor<float>> draws, const std::uint8_t* current,
                            const std::uint8_t* previous) {
  run.run(actor, current, previous);
  const float* a = run.action();
  Eigen::Vector3d sum(a[0], a[1], a[2]);
  for (nn::Actor<float>& d : draws) {
    member.run(d, current, previous);
    const float* b = member.action();
    sum += Eigen::Vector3d(b[0], b[1], b[2]);
  }
  return sum / static_cast<double>(1 + draws.size());
}

Eigen::Vector3d VisionPolicy::act(const sim::LandingEnv& env) {
  const sim::Observation& o = env.observation();
  return mean_action(run_, member_, band_.actor(env.agent()), band_.draws(env.agent()),
                     o.current.ptr<std::uint8_t>(), o.previous.ptr<std::uint8_t>());
}

}  // namespace jezero::trainer
