#include "verify/closed_loop.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <utility>

#include "common/input_error.hpp"
#include "common/rng.hpp"
#include "nn/deepshap.hpp"
#include "nn/export.hpp"
#include "nn/frame_input.hpp"
#include "nn/tensor.hpp"
#include "target/alarm_filter.hpp"
#include "verify/camera_frame.hpp"

namespace jezero::verify {
namespace {

// The altitude the flight computer is given, in whole cm (floor): the
// generated switch (agent k at or above its floor) then picks the band the
// simulator's agent_for_altitude picks (above agent1_above_m, below
// agent3_below_m) everywhere but exactly on the upper edge.
std::int32_t altitude_cm(double z_m) {
  const double cm = std::floor(z_m * 100.0);
  return static_cast<std::int32_t>(
      std::clamp(cm, static_cast<double>(std::numeric_limits<std::int32_t>::min()),
                 static_cast<double>(std::numeric_limits<std::int32_t>::max())));
}

}  // namespace

std::string to_string(Pilot p) { return p == Pilot::kFloat ? "float" : "fixed"; }

void StepTally::add(const StepTally& o) {
  steps += o.steps;
  for (int i = 0; i < 3; ++i)
    thrust_error_max_n[static_cast<std::size_t>(i)] =
        std::max(thrust_error_max_n[static_cast<std::size_t>(i)],
                 o.thrust_error_max_n[static_cast<std::size_t>(i)]);
  thrust_error_sum_n += o.thrust_error_sum_n;
  steps_over_bound += o.steps_over_bound;
  agent_mismatches += o.agent_mismatches;
  detector_steps += o.detector_steps;
  detector_agree += o.detector_agree;
  float_flags += o.float_flags;
  fixed_flags += o.fixed_flags;
  p_attack_error_max = std::max(p_attack_error_max, o.p_attack_error_max);
}

nlohmann::json StepTally::to_json() const {
  return {{"steps", steps},
          {"thrust_error_max_n", thrust_error_max_n},
          {"thrust_error_sum_n", thrust_error_sum_n},
          {"steps_over_bound", steps_over_bound},
          {"agent_mismatches", agent_mismatches},
          {"detector_steps", detector_steps},
          {"detector_agree", detector_agree},
          {"float_flags", float_flags},
          {"fixed_flags", fixed_flags},
          {"p_attack_error_max", p_attack_error_max}};
}

StepTally StepTally::from_json(const nlohmann::json& j) {
  StepTally t;
  t.steps = j.at("steps").get<std::int64_t>();
  t.thrust_error_max_n = j.at("thrust_error_max_n").get<std::array<double, 3>>();
  t.thrust_error_sum_n = j.at("thrust_error_sum_n").get<double>();
  t.steps_over_bound = j.at("steps_over_bound").get<std::int64_t>();
  t.agent_mismatches = j.at("agent_mismatches").get<std::int64_t>();
  t.detector_steps = j.at("detector_steps").get<std::int64_t>();
  t.detector_agree = j.at("detector_agree").get<std::int64_t>();
  t.float_flags = j.at("float_flags").get<std::int64_t>();
  t.fixed_flags = j.at("fixed_flags").get<std::int64_t>();
  t.p_attack_error_max = j.at("p_attack_error_max").get<double>();
  return t;
}

nlohmann::json EpisodeResult::to_json() const {
  return {{"run", run},
          {"seed", seed},
          {"pilot", to_string(pilot)},
          {"attack", to_string(attack.kind)},
          {"eps_255", attack.eps_255},
          {"outcome", outcome},
          {"landed", landed},
          {"touchdown_error_m", touchdown_error_m},
          {"touchdown_speed_mps", touchdown_speed_mps},
          {"fuel_kg", fuel_kg},
          {"time_s", time_s},
          {"steps", tally.to_json()}};
}

EpisodeResult EpisodeResult::from_json(const nlohmann::json& j) {
  EpisodeResult r;
  r.run = j.at("run").get<std::int64_t>();
  r.seed = j.at("seed").get<std::uint64_t>();
  r.pilot = j.at("pilot").get<std::string>() == "float" ? Pilot::kFloat : Pilot::kFixed;
  r.attack.kind = attack_kind_from_string(j.at("attack").get<std::string>());
  r.attack.eps_255 = j.at("eps_255").get<double>();
  r.outcome = j.at("outcome").get<std::string>();
  r.landed = j.at("landed").get<bool>();
  r.touchdown_error_m = j.at("touchdown_error_m").get<double>();
  r.touchdown_speed_mps = j.at("touchdown_speed_mps").get<double>();
  r.fuel_kg = j.at("fuel_kg").get<double>();
  r.time_s = j.at("time_s").get<double>();
  r.tally = StepTally::from_json(j.at("steps"));
  return r;
}

ClosedLoop::ClosedLoop(const sim::Scenario& sc, std::shared_ptr<const sim::Terrain> terrain,
                       const nn::Bundle& bundle, const std::string& bundle_label,
                       const FlightLibrary& lib, const LoopSettings& settings)
    : env_(sc, std::move(terrain)),
      lib_(lib),
      settings_(settings),
      scaling_(bundle.action_scaling),
      frame_actor_(bundle.arch.image_px),
      draw_actor_(bundle.arch.image_px),
      fgsm_(bundle.arch.image_px) {
  const shim::FlightConstants& c = lib.constants();
  const int agents = static_cast<int>(bundle.agents.size());
  const int px = bundle.arch.image_px;
  const int features = bundle.arch.extractor_dense.back();
  if (c.agents != agents || c.frame_px != px || c.features != features || c.actions != 3)
    throw InputError(
        bundle_label, "",
        fmt::format("the flight library has {} agents, {} px, {} features, {} "
                    "actions; the bundle {}, {}, {}, 3: not generated from it",
                    c.agents, c.frame_px, c.features, c.actions, agents, px, features));
  if ((c.detector_reads_change != 0) != bundle.detector_reads_change)
    throw InputError(bundle_label, "detector.reads",
                     "the flight library's detectors read another input than the bundle's: not "
                     "generated from it");
  if (sc.camera.image_px != px)
    throw InputError("scenario", "camera.image_px",
                     fmt::format("the bundle expects {} px frames", px));
  for (const nn::DetectorModel& d : bundle.detectors) detectors_.emplace_back(d.graph, d.file);
  band_ = trainer::band_actors(bundle);
  for (const auto& a : bundle.agents) {
    detector_of_.push_back(bundle.detector_index(a.index));
    threshold_.push_back(bundle.detector_threshold(a.index));
    alarm_weight_ = bundle.alarm_average_weight;
    alarm_at_least_ = bundle.alarm_at_least;
    alarm_of_last_ = bundle.alarm_of_last;
    reads_change_ = bundle.detector_reads_change;
    heads_.push_back(nn::actor_head_from_graph(a.graph, a.file));
    backgrounds_.push_back(a.background);
  }
  features_q_.resize(static_cast<std::size_t>(c.features));
  actions_q_.resize(static_cast<std::size_t>(c.actions));
  shap_q_.resize(static_cast<std::size_t>(c.actions * c.features));
}

ClosedLoop::FloatDecision ClosedLoop::float_detector(int agent, const std::vector<float>& f,
                                                     const std::vector<double>* before,
                                                     std::vector<double>& phi) {
  nn::Vec<double> x(static_cast<Eigen::Index>(f.size()));
  for (std::size_t i = 0; i < f.size(); ++i) x(static_cast<Eigen::Index>(i)) = f[i];
  const nn::Mat<double> m = nn::deep_shap(heads_.at(static_cast<std::size_t>(agent - 1)), x,
                                          backgrounds_.at(static_cast<std::size_t>(agent - 1)));
  phi = nn::row_major<double>(m);
  // Detector input [steps, 1, F]: row k holds the SHAP values of action k;
  // a detector that reads the change then gets rows 3..5, their change.
  std::vector<double> rows = nn::detector_input(phi, before, reads_change_);
  const auto steps = static_cast<std::int64_t>(rows.size()) / m.cols();
  nn::Value<double> s{{steps, 1, m.cols()}, std::move(rows)};
  nn::Runner<double>& det = detectors_[detector_of_.at(static_cast<std::size_t>(agent - 1))];
  const double p = det.run({{nn::kShapInput, s}}).at(nn::kAttackProb).data[0];
  return {p, p > threshold_.at(static_cast<std::size_t>(agent - 1))};
}

bool ClosedLoop::FloatAlarm::update(double p, double weight, double threshold, int at_least,
                                    int of_last) {
  average = std::isnan(average) ? p : average + weight * (p - average);
  return persistence.update(average > threshold, at_least, of_last);
}

EpisodeResult ClosedLoop::fly(std::int64_t run, std::uint64_t seed, Pilot pilot,
                              const Attack& attack) {
  EpisodeResult r;
  r.run = run;
  r.seed = seed;
  r.pilot = pilot;
  r.attack = attack;
  env_.reset(seed);
  const double initial_mass = env_.state().mass_kg;
  const double scale_n[3] = {scaling_.thrust_xy_max_n, scaling_.thrust_xy_max_n,
                             scaling_.thrust_z_max_n / 2.0};
  const double action_one = std::ldexp(1.0, lib_.constants().actions_frac);
  const double p_one = std::ldexp(1.0, lib_.constants().attack_frac);
  StepTally& t = r.tally;
  // The executive's decision on both sides: the average of P from this
  // descent's first judged step, at the agent's detector's threshold.
  target::AlarmFilter fixed_alarm;
  target::AlarmPersistence fixed_persistence;
  FloatAlarm float_alarm;
  const shim::FlightConstants& c = lib_.constants();
  // The matrices the detectors judged last, and where: a detector that reads
  // the change gets the same agent's of the step before, else none. Such a
  // detector also runs on the step before each judged one, untallied.
  std::vector<std::int16_t> shap_before(shap_q_.size());
  std::vector<double> phi, phi_before;
  int before_step = -2, before_fixed_agent = 0, before_float_agent = 0;
  const int every = std::max(1, settings_.detector_every);
  while (!env_.done()) {
    copy_frame(env_.observation().current, frame_t_);
    copy_frame(env_.observation().previous, frame_prev_);
    const int agent = env_.agent();
    nn::Actor<float>& actor = band_.actor(agent);
    const std::span<nn::Actor<float>> draws = band_.draws(agent);
    if (attack.kind == AttackKind::kFgsm && attack.active())
      // FGSM on the band's float networks (white box): on the mean action
      // an ensemble flies, rounded back to the camera's uint8 as the
      // tampered camera of trainer/attack_tamper does.
      fgsm_.attack(actor, draws, attack.eps_255, seed, env_.steps(), frame_t_.data(),
                   frame_prev_.data());
    else
      attack_frames(attack, seed, env_.steps(), frame_t_, frame_prev_);
    // The band's action (its draws' mean with the actor's); frame_actor_
    // keeps the actor's own features, what the float DeepSHAP explains.
    const Eigen::Vector3d band_action = trainer::mean_action(
        frame_actor_, draw_actor_, actor, draws, frame_t_.data(), frame_prev_.data());
    const std::int32_t fixed_agent =
        lib_.gnc_step(frame_t_.data(), frame_prev_.data(), altitude_cm(env_.state().p_m.z()),
                      features_q_.data(), actions_q_.data());
    const int step = env_.steps();
    const bool judged = step % every == 0;
    if (judged || (reads_change_ && (step + 1) % every == 0)) {
      std::int16_t p_q15 = 0;
      bool frame_attack = false;
      if (lib_.monitor_step(fixed_agent, features_q_.data(),
                            nn::is_step_after(before_fixed_agent, before_step, fixed_agent, step)
                                ? shap_before.data()
                                : nullptr,
                            shap_q_.data(), &p_q15, &frame_attack) != 0)
        throw std::runtime_error(fmt::format("monitor_step refused agent {}", fixed_agent));
      FloatDecision fd = float_detector(
          agent, frame_actor_.features(),
          nn::is_step_after(before_float_agent, before_step, agent, step) ? &phi_before : nullptr,
          phi);
      shap_before = shap_q_;
      phi_before = phi;
      before_step = step;
      before_fixed_agent = fixed_agent;
      before_float_agent = agent;
      if (judged) {
        const bool fixed_attack = fixed_persistence.update(
            fixed_alarm.update(p_q15, c.alarm_weight_q15) > c.attack_threshold_q15[fixed_agent - 1],
            c.alarm_at_least, c.alarm_of_last);
        fd.attack = float_alarm.update(fd.p_attack, alarm_weight_,
                                       threshold_.at(static_cast<std::size_t>(agent - 1)),
                                       alarm_at_least_, alarm_of_last_);
        ++t.detector_steps;
        t.detector_agree += fd.attack == fixed_attack ? 1 : 0;
        t.float_flags += fd.attack ? 1 : 0;
        t.fixed_flags += fixed_attack ? 1 : 0;
        t.p_attack_error_max =
            std::max(t.p_attack_error_max, std::abs(p_q15 / p_one - fd.p_attack));
      }
    }

    Eigen::Vector3d a_float, a_fixed;
    bool over = false;
    for (int i = 0; i < 3; ++i) {
      a_float(i) = band_action(i);
      a_fixed(i) = actions_q_[static_cast<std::size_t>(i)] / action_one;
      const double err = std::abs(a_fixed(i) - a_float(i)) * scale_n[i];
      auto& m = t.thrust_error_max_n[static_cast<std::size_t>(i)];
      m = std::max(m, err);
      t.thrust_error_sum_n += err;
      over = over || err > settings_.thrust_error_bound_n;
    }
    ++t.steps;
    t.steps_over_bound += over ? 1 : 0;
    t.agent_mismatches += fixed_agent != agent ? 1 : 0;

    env_.step(pilot == Pilot::kFloat ? a_float : a_fixed);
  }
  const sim::LanderState& s = env_.state();
  r.outcome = std::string(sim::to_string(env_.last().outcome));
  r.landed = env_.last().outcome == sim::Outcome::kLanded;
  r.touchdown_error_m = s.p_m.head<2>().norm();
  r.touchdown_speed_mps = s.v_mps.norm();
  r.fuel_kg = initial_mass - s.mass_kg;
  r.time_s = s.time_s;
  return r;
}

}  // namespace jezero::verify
