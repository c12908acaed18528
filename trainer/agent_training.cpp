#include "trainer/agent_training.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <optional>
#include <sstream>

#include "common/atomic_file.hpp"
#include "common/progress.hpp"
#include "sim/camera.hpp"
#include "trainer/archive.hpp"
#include "trainer/dagger.hpp"
#include "trainer/estimator.hpp"
#include "trainer/frame_chain.hpp"
#include "trainer/learning_curve.hpp"
#include "trainer/own_flight_figures.hpp"
#include "trainer/random_pairs.hpp"
#include "trainer/replay.hpp"
#include "trainer/sac.hpp"
#include "trainer/state_encoding.hpp"
#include "trainer/vision_policy.hpp"

namespace jezero::trainer {
namespace fs = std::filesystem;
namespace ar = archive;

// ---- small persistence helpers -------------------------------------------

void save_actor(const fs::path& path, nn::Actor<float>& a) {
  std::vector<nn::ParamRef<float>> ps;
  a.params(ps);
  write_file_atomic(path, [&](std::ostream& o) {
    ar::put_magic(o, "actor");
    ar::put<std::uint64_t>(o, ps.size());
    for (const auto& p : ps) ar::put_mat(o, *p.value);
  });
}

void load_actor(const fs::path& path, nn::Actor<float>& a) {
  std::ifstream in(path, std::ios::binary);
  ar::check_magic(in, "actor");
  std::vector<nn::ParamRef<float>> ps;
  a.params(ps);
  if (ar::get<std::uint64_t>(in) != ps.size())
    throw std::runtime_error(path.string() + ": architecture differs");
  for (const auto& p : ps) ar::get_mat(in, *p.value);
}

namespace {

// The seed stream of agent 1's DAgger validation flights: apart from the
// SAC (10 + k), selection (20 + k) and DAgger round (30 + 3 r + k) streams.
constexpr std::uint64_t kValidationStream = 1000;

void put_state(std::ostream& o, const sim::LanderState& s) {
  for (int i = 0; i < 3; ++i) ar::put(o, s.p_m[i]);
  for (int i = 0; i < 3; ++i) ar::put(o, s.v_mps[i]);
  ar::put(o, s.mass_kg);
  ar::put(o, s.time_s);
}

sim::LanderState get_state(std::istream& in) {
  sim::LanderState s;
  for (int i = 0; i < 3; ++i) s.p_m[i] = ar::get<double>(in);
  for (int i = 0; i < 3; ++i) s.v_mps[i] = ar::get<double>(in);
  s.mass_kg = ar::get<double>(in);
  s.time_s = ar::get<double>(in);
  return s;
}

}  // namespace

void save_handovers(const fs::path& path, const std::vector<HandOver>& h) {
  write_file_atomic(path, [&](std::ostream& o) {
    ar::put_magic(o, "handovers");
    ar::put<std::uint64_t>(o, h.size());
    for (const auto& x : h) {
      put_state(o, x.state);
      ar::put(o, x.v0_mps);
    }
  });
}

std::vector<HandOver> load_handovers(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  ar::check_magic(in, "handovers");
  std::vector<HandOver> h(ar::get<std::uint64_t>(in));
  for (auto& x : h) {
    x.state = get_state(in);
    x.v0_mps = ar::get<double>(in);
  }
  return h;
}

namespace {

using Clock = std::chrono::steady_clock;

// The frozen extractor's features of an observation, at batch 1.
class FeatureEncoder {
 public:
  FeatureEncoder(nn::Actor<float>& a, int px) : actor_(a), run_(px) {}
  const float* operator()(const std::uint8_t* cur, const std::uint8_t* prev) {
    run_.run(actor_, cur, prev);
    return run_.features().data();
  }

 private:
  nn::Actor<float>& actor_;
  FrameActor run_;
};

// Demonstrations into the replay buffer, features from the frozen extractor;
// returns the replay frame id of each step's current frame.
std::vector<std::int64_t> add_demonstrations(ReplayBuffer& rb, const BandData& d,
                                             FeatureEncoder& enc) {
  std::vector<std::int64_t> cur_ids;
  std::vector<std::int64_t> id(static_cast<std::size_t>(d.frames.frame_count()), -1);
  const std::vector<float> zeros(static_cast<std::size_t>(rb.raw().features), 0.0F);
  auto ensure = [&](std::int32_t f, std::int32_t prev) {
    auto& slot = id[static_cast<std::size_t>(f)];
    if (slot >= 0) return slot;
    const std::int64_t pid = prev >= 0 ? id[static_cast<std::size_t>(prev)] : -1;
    const float* feats = prev >= 0 ? enc(d.frames.frame(f), d.frames.frame(prev)) : zeros.data();
    slot = rb.add_frame(d.frames.frame(f), pid, feats);
    return slot;
  };
  for (const DemoStep& s : d.steps) {
    if (id[static_cast<std::size_t>(s.prev)] < 0) ensure(s.prev, -1);
    Transition t;
    t.frame_prev = id[static_cast<std::size_t>(s.prev)];
    t.frame_t = ensure(s.cur, s.prev);
    t.frame_next = ensure(s.next, s.next_prev);
    t.state.assign(s.state, s.state + kCriticStateDim);
    t.next_state.assign(s.next_state, s.next_state + kCriticStateDim);
    for (int i = 0; i < 3; ++i) t.action[i] = s.action[i];
    t.reward = s.reward;
    t.terminal = s.terminal;
    rb.add(t);
    cur_ids.push_back(t.frame_t);
  }
  return cur_ids;
}

// Behaviour cloning of the baseline on the features the replay buffer holds
// for each step's current frame (ids[i] for d.steps[i]).
double clone_demonstrator(Sac& sac, const ReplayBuffer& rb, const BandData& d,
                          const std::vector<std::int64_t>& ids, int updates, int batch,
                          nn::Rng& rng) {
  const int F = rb.raw().features;
  nn::Mat<float> features(F, static_cast<Eigen::Index>(ids.size()));
  for (std::size_t i = 0; i < ids.size(); ++i)
    std::copy_n(rb.features(ids[i]), F, features.col(static_cast<Eigen::Index>(i)).data());
  return clone_expert(sac, features, d.steps, updates, batch, rng);
}

void save_dense(const fs::path& path, const nn::Dense<float>& d) {
  write_file_atomic(path, [&](std::ostream& o) {
    ar::put_magic(o, "dense");
    ar::put_mat(o, d.W);
    ar::put_mat(o, d.b);
  });
}

void load_dense(const fs::path& path, nn::Dense<float>& d) {
  std::ifstream in(path, std::ios::binary);
  ar::check_magic(in, "dense");
  ar::get_mat(in, d.W);
  ar::get_mat(in, d.b);
}

nlohmann::json estimator_json(const EstimatorReport& er, const sim::TrainParams& tp, int k) {
  nlohmann::json j = {{"train_samples", er.train_samples},
                      {"validation_samples", er.validation_samples},
                      {"epochs", er.epochs},
                      {"train_mse", er.train_loss},
                      {"validation_mse", er.validation_loss},
                      {"validation_rmse_scaled", er.validation_rmse},
                      {"targets", tp.estimator_lateral_position[static_cast<std::size_t>(k - 1)] ==
                                          sim::LateralTarget::kView
                                      ? "p_xy/half view (2), z/s_p, v/s_v (3), v*/s_v (3)"
                                      : "p/s_p (3), v/s_v (3), v*/s_v (3)"},
                      {"scales",
                       {{"s_p_m", tp.position_scale_m[static_cast<std::size_t>(k - 1)]},
                        {"s_v_mps", tp.velocity_scale_mps[static_cast<std::size_t>(k - 1)]}}},
                      {"seconds", er.seconds}};
  if (er.pair_train_samples > 0) {
    j["random_pairs"] = {{"train_samples", er.pair_train_samples},
                         {"validation_samples", er.pair_validation_samples},
                         {"validation_mse", er.pair_validation_loss},
                         {"validation_rmse_scaled", er.pair_validation_rmse}};
  }
  return j;
}

// Where band_flights scores every step: `figures` gets the state, the
// estimate `head` makes of the actor's features and the `labeller`'s action.
struct StepFigures {
  const nn::Dense<float>& head;
  const sim::BaselineController& labeller;
  OwnFlightFigures& figures;
};

// What agent k's flights are judged by. Alone, by its band: a hand-over with
// the target in the next agent's view (agent 3: a landing). With the agents
// after it fixed (adopted from a bundle; later[j] flies band k + 1 + j), by
// the landing those agents make from its hand-over: the hand-overs in view
// that agent 3 does not land from cost the evaluation as much as any other
// failure (docs/training.md, "Retraining the lower agents against a
// bundle's upper ones" and "Agent 2 judged by agent 3's landings").
struct Judge {
  int k;
  const std::vector<nn::Actor<float>>* later = nullptr;  // null: by the band

  bool flies_on() const { return k < 3 && later != nullptr; }
  std::string goal() const {
    if (k == 3) return "landed";
    return flies_on() ? "handed_over/landed" : "handed_over";
  }
  std::string described() const {
    if (!flies_on()) return k < 3 ? "hand over in view" : "land";
    return k == 2 ? "land, agent 3 adopted" : "land, agents 2 and 3 adopted";
  }
  // Hand-overs out of view count when the later agents land from them.
  int count(const std::map<std::string, int>& outcomes) const {
    int c = 0;
    for (const auto& [o, n] : outcomes) {
      if (o == goal() || (flies_on() && o == "handed_over_target_unseen/landed")) c += n;
    }
    return c;
  }
};

// After agent k's hand-over, flies on from the camera with `agents` (agent
// k again, should the lander climb back into its band) until the episode
// ends; returns how it ended.
std::string fly_on(sim::LandingEnv& env, int k, VisionPolicy& agents) {
  for (;;) {
    if (env.agent() < k) return "climbed_out";
    const sim::StepResult& r = env.step(agents.act(env));
    if (r.outcome != sim::Outcome::kRunning) return std::string(sim::to_string(r.outcome));
  }
}

// Flies agent k's mean policy from the camera over its band from `n` start
// states; the states where it enters band k + 1 go to `handed`. With
// `scored` null (the DAgger iterates' validation), only the outcomes count.
// When `judge` flies on, a hand-over's outcome is "handed_over/<how the
// later agents ended it>". With `beside` (an adopted ensemble's other draws),
// the band flies the mean of their actions and the actor's.
std::map<std::string, int> band_flights(sim::LandingEnv& env, const Judge& judge,
                                        nn::Actor<float>& actor, int n,
                                        const std::function<void(int)>& reset,
                                        std::vector<HandOver>& handed, const std::string& what,
                                        const StepFigures* scored,
                                        std::span<nn::Actor<float>> beside = {}) {
  const int k = judge.k;
  std::map<std::string, int> outcomes;
  FrameActor run(env.scenario().camera.image_px), member(env.scenario().camera.image_px);
  nn::Mat<float> features, estimate;
  // Past a hand-over: `actor` in its band, the later agents below it. The
  // bands above k never fly on (leaving band k upwards ends the flight), so
  // `actor` stands in for them too.
  std::optional<VisionPolicy> on;
  if (judge.flies_on()) {
    std::vector<nn::Actor<float>> three;
    for (int j = 1; j <= 3; ++j)
      three.push_back(j <= k ? actor : judge.later->at(static_cast<std::size_t>(j - k - 1)));
    on.emplace(std::move(three), env.scenario().camera.image_px);
  }
  Progress progress(fmt::format("agent {} flights, {} policy", k, what), n, "flights");
  for (int e = 0; e < n; ++e) {
    reset(e);
    std::string outcome;
    while (outcome.empty()) {
      const sim::Observation& o = env.observation();
      const Eigen::Vector3d a =
          mean_action(run, member, actor, beside, o.current.ptr<std::uint8_t>(),
                      o.previous.ptr<std::uint8_t>());
      if (scored != nullptr) {
        features.resize(scored->head.W.cols(), 1);
        std::copy(run.features().begin(), run.features().end(), features.data());
        scored->head.forward(features, estimate);
        // BaselineController::action is within [-1, 1]^3 (its thrust is clamped).
        scored->figures.add(env.state(), env.v0_mps(), estimate.data(), a,
                            scored->labeller.action(env.state(), env.v0_mps()));
      }
      const sim::StepResult& r = env.step(a);
      outcome = band_exit(r, k);
      if (outcome == "handed_over") {
        handed.push_back({env.state(), env.v0_mps()});
        // Agent k + 1 flies by the camera: a hand-over it cannot see the
        // target from is reported apart and does not count for selection.
        if (!sim::sees_target(env.scenario().camera, env.state().p_m))
          outcome = "handed_over_target_unseen";
        if (on) outcome += "/" + fly_on(env, k, *on);
      }
    }
    ++outcomes[outcome];
    progress.update(e + 1, nlohmann::json(outcomes).dump());
  }
  progress.finish(nlohmann::json(outcomes).dump());
  return outcomes;
}

// Flies a DAgger iterate, unmixed, on the validation start states and
// returns its outcomes; the goal's count (`validation_goal`) ranks iterates.
using ValidateIterate = std::function<std::map<std::string, int>(nn::Actor<float>&, int)>;

// Agent 1 starts from the scenario's initial ranges, agent k > 1 from a
// state agent k - 1 handed over (`pick` chooses which).
void reset_to_start(sim::LandingEnv& env, const sim::TrainParams& tp, int k,
                    const std::vector<HandOver>& start_states, std::uint64_t stream,
                    std::uint64_t index, std::size_t pick) {
  if (k == 1 || start_states.empty()) {
    env.reset(training_seed(tp.seed, stream + static_cast<std::uint64_t>(k), index));
  } else {
    const HandOver& h = start_states[pick % start_states.size()];
    env.reset_to(h.state, h.v0_mps);
  }
}

// The selection's start states: the same `selection_episodes` for every
// policy of agent k, trained or adopted.
constexpr std::uint64_t kSelectionStream = 20;

int selection_episodes(const AgentTrainingContext& ctx) {
  return std::max(
      1, static_cast<int>(ctx.scenario.train.demo_episodes * std::min(1.0, ctx.budget_scale * 4)));
}

void save_curve(const fs::path& path, const LearningCurve& curve) {
  write_file_atomic(path, [&](std::ostream& o) {
    ar::put_magic(o, "curve");
    curve.save(o);
  });
}

// The DAgger rounds of agent k (trainer/dagger.hpp), each checkpointed:
// returns the demonstrations plus every labelled on-policy step. `reset`
// starts episode e of a round.
//
// With `validate` set, every iterate (the actor cloned on the data of 0, 1,
// ..., R rounds) is flown without the expert and the best one is left in
// `actor` and `head`, its head already cloned: the caller does not clone
// again. Ross et al.'s guarantee is for the best policy of the sequence, not
// the last, and here the last is often worse (docs/training.md, "The best
// DAgger iterate"). Without it, `actor` holds the last round's extractor and
// the head the caller clones.
BandData run_dagger(const AgentTrainingContext& ctx, sim::LandingEnv& env, const Judge& judge,
                    nn::Actor<float>& actor, nn::Dense<float>& head, Sac& sac,
                    const BandData& demos, const std::function<const FrameSet&()>& pairs,
                    int bc_updates, nn::Rng& rng, nlohmann::json& report,
                    const std::function<void(int, int)>& reset, const ValidateIterate& validate) {
  const int k = judge.k;
  const sim::TrainParams& tp = ctx.scenario.train;
  const fs::path path = ctx.layout.dagger(k);
  BandData data;
  int round = 0;
  if (fs::exists(path)) {
    std::ifstream in(path, std::ios::binary);
    ar::check_magic(in, "dagger");
    round = ar::get<int>(in);
    data = load_band(in);
    load_actor(path.string() + ".actor", actor);
    load_dense(path.string() + ".head", head);
    sac.load(in);
    ar::get_into(in, rng);
    const auto rounds = ar::get_vec<char>(in);
    report["dagger"] = nlohmann::json::parse(std::string(rounds.begin(), rounds.end()));
    spdlog::info("agent {}: resuming DAgger after round {}", k, round);
  } else {
    data = demos;
    report["dagger"] = nlohmann::json::array();
  }
  const auto expert = sim::BaselineController::labeller(ctx.scenario, env.dynamics());
  const auto band = static_cast<std::size_t>(k - 1);
  const int episodes =
      std::max(1, static_cast<int>(tp.dagger_episodes[band] * std::min(1.0, ctx.budget_scale * 4)));
  const fs::path best_actor = path.string() + ".best.actor",
                 best_head = path.string() + ".best.head";
  BestIterate best = BestIterate::from_rounds(report["dagger"]);
  // Flies the iterate trained on `after` rounds; keeps its weights if it is
  // the best so far.
  const auto score = [&](int after) {
    const std::map<std::string, int> o = validate(actor, after);
    const int c = judge.count(o);
    spdlog::info("agent {}: DAgger iterate after {} rounds: {} of the validation flights {}", k,
                 after, c, judge.described());
    const bool kept = best.offer(after, c);
    if (kept && after < tp.dagger_rounds[band]) {
      save_actor(best_actor, actor);
      save_dense(best_head, head);
    }
    return nlohmann::json{{"outcomes", o}, {"goal_count", c}};
  };
  while (round < tp.dagger_rounds[band]) {
    ++round;
    const auto t0 = Clock::now();
    const double bc = clone_expert(sac, features_of(actor.extractor, data.frames), data.steps,
                                   bc_updates, ctx.sac.batch, rng);
    const nlohmann::json validation = validate ? score(round - 1) : nlohmann::json();
    const double beta = std::pow(tp.dagger_expert_share, round);
    const OnPolicyFlights fl = fly_and_label(
        env, k, actor, expert, beta, episodes, [&](int e) { reset(round, e); }, data, rng);
    const EstimatorReport er =
        pretrain_estimator(actor.extractor, head, data.frames, tp, tp.dagger_epochs, rng,
                           fmt::format("agent {} estimator, DAgger round {}", k, round), &pairs());
    report["dagger"].push_back(
        {{"round", round},
         {"expert_share", beta},
         {"behaviour_cloning_mse", bc},
         {"episodes", episodes},
         {"outcomes", fl.outcomes},
         {"samples_added", fl.steps},
         {"samples_total", data.frames.samples()},
         {"estimator", estimator_json(er, tp, k)},
         {"seconds", std::chrono::duration<double>(Clock::now() - t0).count()}});
    if (validate) report["dagger"].back()["validation"] = validation;
    spdlog::info(
        "agent {}: DAgger round {} (beta {:.3f}): {} samples, estimator validation MSE "
        "{:.4f}, flights {}",
        k, round, beta, data.frames.samples(), er.validation_loss,
        nlohmann::json(fl.outcomes).dump());
    save_actor(path.string() + ".actor", actor);
    save_dense(path.string() + ".head", head);
    const std::string rounds = report["dagger"].dump();
    write_file_atomic(path, [&](std::ostream& o) {
      ar::put_magic(o, "dagger");
      ar::put(o, round);
      save_band(o, data);
      sac.save(o);
      ar::put(o, rng);
      ar::put_vec(o, std::vector<char>(rounds.begin(), rounds.end()));
    });
  }
  if (validate) {
    const auto t0 = Clock::now();
    const double bc = clone_expert(sac, features_of(actor.extractor, data.frames), data.steps,
                                   bc_updates, ctx.sac.batch, rng);
    const nlohmann::json last = score(round);
    if (best.after() < round) {
      load_actor(best_actor, actor);
      load_dense(best_head, head);
    }
    report["dagger_choice"] = {
        {"validation_episodes", tp.dagger_validation_episodes[band]},
        {"goal", judge.goal()},
        {"last_iterate", last},
        {"last_behaviour_cloning_mse", bc},
        {"chosen_after_rounds", best.after()},
        {"chosen_goal_count", best.goal_count()},
        {"seconds", std::chrono::duration<double>(Clock::now() - t0).count()}};
    spdlog::info("agent {}: ships the DAgger iterate after {} of {} rounds", k, best.after(),
                 round);
  }
  return data;
}

}  // namespace

AgentResult train_agent(const AgentTrainingContext& ctx, sim::LandingEnv& env, int k,
                        const BandData& demos, const std::vector<HandOver>& start_states,
                        std::vector<nn::Actor<float>> later) {
  const sim::Scenario& sc = ctx.scenario;
  const sim::TrainParams& tp = sc.train;
  const RunLayout& L = ctx.layout;
  const fs::path report_path = L.root / ("agent" + std::to_string(k) + "_report.json");
  AgentResult res{nn::Actor<float>(ctx.arch), {}, {}, {}};
  nn::Actor<float>& actor = res.actor;
  const Judge judge{k, later.empty() ? nullptr : &later};
  nn::Rng rng(tp.seed * 1000003ULL + static_cast<std::uint64_t>(k));
  actor.init(rng);

  if (fs::exists(L.actor_done(k))) {
    load_actor(L.actor_done(k), actor);
    std::ifstream in(report_path);
    res.report = nlohmann::json::parse(in);
    if (k < 3) res.next_start_states = load_handovers(L.handover(k + 1));
    std::ifstream cin(L.curve(k), std::ios::binary);
    ar::check_magic(cin, "curve");
    res.curve = LearningCurve::load(cin);
    spdlog::info("agent {}: trained earlier, loaded", k);
    return res;
  }

  // 1. The extractor as a state estimator; its linear head is kept for the
  // DAgger rounds, which continue its training. The random-state pairs are
  // drawn when a stage first needs them: again on a resume (the same seed
  // gives the same pairs), not at all once the estimator and DAgger are done.
  std::optional<FrameSet> drawn_pairs;
  const std::function<const FrameSet&()> pairs = [&]() -> const FrameSet& {
    if (!drawn_pairs) {
      const auto n = static_cast<int>(tp.estimator_random_pairs[static_cast<std::size_t>(k - 1)] *
                                      std::min(1.0, ctx.budget_scale));
      drawn_pairs = random_state_pairs(sc, env.terrain(), k, n,
                                       tp.seed * 104729ULL + static_cast<std::uint64_t>(k));
    }
    return *drawn_pairs;
  };
  nn::Dense<float> head(ctx.arch.features(), kEstimatorTargets);
  head.init(rng);
  const fs::path head_path = L.estimator(k).string() + ".head";
  if (fs::exists(L.estimator(k))) {
    load_actor(L.estimator(k), actor);
    // The newest head: the last DAgger round's once one is checkpointed (its
    // resume and the selection's figures read it), else the estimator's.
    load_dense(fs::exists(L.dagger(k)) ? fs::path(L.dagger(k).string() + ".head") : head_path,
               head);
    std::ifstream in(report_path);
    res.report = nlohmann::json::parse(in);
    spdlog::info("agent {}: estimator trained earlier, loaded", k);
  } else {
    const EstimatorReport er =
        pretrain_estimator(actor.extractor, head, demos.frames, tp, tp.estimator_epochs, rng,
                           "agent " + std::to_string(k) + " estimator", &pairs());
    res.report["estimator"] = estimator_json(er, tp, k);
    save_dense(head_path, head);
    save_actor(L.estimator(k), actor);
    write_file_atomic(report_path, res.report.dump(2) + "\n");
  }

  // 2. SAC on the frozen features. Its networks are small MLPs: Eigen's
  // second thread costs more to wake per product than it saves (measured:
  // 15 steps/s with 2 threads on the loaded machine), so SAC runs on one.
  const int eigen_threads = Eigen::nbThreads();
  Eigen::setNbThreads(1);
  const int px = sc.camera.image_px;
  const auto env_steps = static_cast<std::int64_t>(
      std::max(1.0, tp.sac_env_steps[static_cast<std::size_t>(k - 1)] * ctx.budget_scale));
  FeatureEncoder enc(actor, px);
  Sac sac(actor, ctx.arch, kCriticStateDim, ctx.sac,
          tp.seed * 7919ULL + static_cast<std::uint64_t>(k));
  auto reset_at_start = [&](std::uint64_t stream, std::uint64_t index, std::size_t pick) {
    reset_to_start(env, tp, k, start_states, stream, index, pick);
  };
  std::int64_t step = 0, episodes = 0;
  LearningCurve curve;
  double earlier_s = 0.0;
  ReplayBuffer rb(1, 3 * px * px, ctx.arch.features(), kCriticStateDim);
  const fs::path pre_sac_path = L.sac(k).string() + ".cloned";
  if (fs::exists(L.sac(k))) {
    std::ifstream in(L.sac(k), std::ios::binary);
    ar::check_magic(in, "sac");
    load_actor(L.sac(k).string() + ".actor", actor);
    sac.load(in);
    rb = ReplayBuffer::load(in);
    ar::get_into(in, rng);
    step = ar::get<std::int64_t>(in);
    episodes = ar::get<std::int64_t>(in);
    earlier_s = ar::get<double>(in);
    curve = LearningCurve::load(in);
    spdlog::info("agent {}: resuming SAC at step {} of {}", k, step, env_steps);
  } else {
    const auto bc_updates = static_cast<int>(tp.bc_updates[static_cast<std::size_t>(k - 1)] *
                                             std::min(1.0, ctx.budget_scale * 10));
    // The iterates are judged on start states DAgger never flies from:
    // agent 1 on seeds of their own stream, agent k > 1 on the odd half of
    // agent k - 1's hand-overs, while DAgger flies from the even half. On
    // the states it trained from, the best iterate was no better on the
    // evaluation (docs/training.md, "The best DAgger iterate").
    const int validation_n = tp.dagger_validation_episodes[static_cast<std::size_t>(k - 1)];
    const bool split = validation_n > 0 && k > 1 && start_states.size() >= 2;
    const std::size_t held_out = split ? start_states.size() / 2 : 0;
    const std::size_t trained_on = start_states.size() - held_out;
    ValidateIterate validate;
    if (validation_n > 0) {
      const int wanted =
          std::max(1, static_cast<int>(validation_n * std::min(1.0, ctx.budget_scale * 4)));
      const int n = split ? std::min(wanted, static_cast<int>(held_out)) : wanted;
      validate = [&, n](nn::Actor<float>& candidate, int after) {
        std::vector<HandOver> handed;
        return band_flights(
            env, judge, candidate, n,
            [&](int e) {
              reset_at_start(
                  kValidationStream, static_cast<std::uint64_t>(e),
                  2 * (static_cast<std::size_t>(e) % std::max<std::size_t>(1, held_out)) + 1);
            },
            handed, fmt::format("DAgger iterate {}", after), nullptr);
      };
    }
    const BandData data = run_dagger(
        ctx, env, judge, actor, head, sac, demos, pairs, bc_updates, rng, res.report,
        [&](int round, int e) {
          const auto pick = static_cast<std::size_t>(rng.next());
          reset_at_start(30 + 3 * static_cast<std::uint64_t>(round), static_cast<std::uint64_t>(e),
                         split ? 2 * (pick % trained_on) : pick);
        },
        validate);
    if (validate) {
      res.report["dagger_choice"]["validation_start_states"] =
          split ? fmt::format(
                      "the odd half of agent {}'s {} hand-overs ({}); DAgger flies from "
                      "the even half",
                      k - 1, start_states.size(), held_out)
                : std::string("seeds of their own stream");
    }
    const int capacity = static_cast<int>(std::min<std::int64_t>(
        ctx.sac.replay_capacity, static_cast<std::int64_t>(data.steps.size()) + env_steps + 16));
    rb = ReplayBuffer(capacity, 3 * px * px, ctx.arch.features(), kCriticStateDim);
    const auto ids = add_demonstrations(rb, data, enc);
    spdlog::info("agent {}: replay seeded with {} demonstrated and labelled steps", k, rb.size());
    if (validate) {
      // run_dagger left the chosen iterate with its cloned head.
      res.report["behaviour_cloning"] = {
          {"updates", bc_updates},
          {"from_dagger_iterate", res.report["dagger_choice"]["chosen_after_rounds"]}};
    } else {
      const double bc = clone_demonstrator(sac, rb, data, ids, bc_updates, ctx.sac.batch, rng);
      res.report["behaviour_cloning"] = {{"updates", bc_updates}, {"final_mse", bc}};
      spdlog::info("agent {}: behaviour cloning of the baseline, {} updates, action MSE {:.4f}", k,
                   bc_updates, bc);
    }
    save_actor(pre_sac_path, actor);
  }

  const auto t_start = Clock::now();
  auto last_ckpt = t_start;
  auto checkpoint = [&] {
    save_actor(L.sac(k).string() + ".actor", actor);
    write_file_atomic(L.sac(k), [&](std::ostream& o) {
      ar::put_magic(o, "sac");
      sac.save(o);
      rb.save(o);
      ar::put(o, rng);
      ar::put(o, step);
      ar::put(o, episodes);
      ar::put(o, earlier_s + std::chrono::duration<double>(Clock::now() - t_start).count());
      curve.save(o);
    });
    last_ckpt = Clock::now();
  };

  FrameChain<std::int64_t> chain;
  double ep_return = 0;
  int ep_steps = 0;
  auto start_episode = [&] {
    reset_at_start(10, static_cast<std::uint64_t>(episodes), rng.next());
    // The frames back to I_(t-k) (after a reset, I_t alone: its own
    // predecessor). Only the newest one's features are read.
    std::int64_t oldest_id = -1;
    const std::uint8_t* oldest = env.observation().previous.ptr<std::uint8_t>();
    chain.enter(env, [&](const std::uint8_t* bytes) {
      const std::int64_t id = rb.add_frame(bytes, oldest_id, enc(bytes, oldest));
      if (oldest_id < 0) oldest_id = id;
      return id;
    });
    ep_return = 0;
    ep_steps = 0;
  };
  start_episode();
  const int warmup = static_cast<int>(tp.sac_warmup_steps * std::min(1.0, ctx.budget_scale));
  Batch batch;
  SacStats stats;
  Progress progress("agent " + std::to_string(k) + " SAC", env_steps, "steps");
  while (step < env_steps) {
    const sim::LanderState before = env.state();
    const std::int64_t cur = chain.current(), prev = chain.previous();
    const Eigen::Vector3f a = sac.explore(rb.features(cur), rng);
    const sim::StepResult& r = env.step(a.cast<double>());
    Transition t;
    t.state.resize(kCriticStateDim);
    t.next_state.resize(kCriticStateDim);
    encode_critic_state(sc, k, before, env.v0_mps(), t.state.data());
    encode_critic_state(sc, k, env.state(), env.v0_mps(), t.next_state.data());
    const sim::Observation& o = env.observation();
    const std::int64_t next =
        rb.add_frame(o.current.ptr<std::uint8_t>(), chain.previous_after(env),
                     enc(o.current.ptr<std::uint8_t>(), o.previous.ptr<std::uint8_t>()));
    chain.push(next, env);
    t.frame_t = cur;
    t.frame_prev = prev;
    t.frame_next = next;
    for (int i = 0; i < 3; ++i) t.action[i] = a[i];
    t.reward = static_cast<float>(r.reward.total());
    t.terminal = sim::is_terminal(r.outcome);
    rb.add(t);
    ep_return += r.reward.total();
    ++ep_steps;
    ++step;
    const bool left = !t.terminal && r.agent != k;
    if (t.terminal || left || r.outcome == sim::Outcome::kTimeLimit) {
      const std::string outcome = left ? (r.agent > k ? "handed_over" : "climbed_out")
                                       : std::string(sim::to_string(r.outcome));
      curve.add(
          {step, ep_return, ep_steps, outcome, stats.critic_loss, stats.alpha, stats.entropy});
      ++episodes;
      start_episode();
    }
    if (rb.size() >= warmup) {
      for (int u = 0; u < tp.sac_updates_per_step; ++u) {
        rb.sample(ctx.sac.batch, rng, batch);
        stats = sac.update(batch);
      }
    }
    progress.update(step, fmt::format("{} updates, {}", sac.updates(), curve.summary(100)));
    if (Clock::now() - last_ckpt > std::chrono::duration<double>(60.0 * tp.checkpoint_minutes)) {
      checkpoint();
    }
  }
  progress.finish(curve.summary(100));
  checkpoint();
  curve.write_csv(L.curve_csv(k));
  save_curve(L.curve(k), curve);
  res.report["sac"] = {{"env_steps", step},
                       {"episodes", episodes},
                       {"updates", sac.updates()},
                       {"batch", ctx.sac.batch},
                       {"replay_capacity", rb.capacity()},
                       {"last_100", curve.summary_json(100)},
                       {"seconds", earlier_s + progress.elapsed_s()}};

  // 3. SAC is kept only where it helps: the cloned (pre-SAC) and the SAC
  // policy fly the same training start states; the one that more often hands
  // over with the target in the next agent's view (or, agent 3, lands) ships,
  // and its hand-over states start agent k + 1.
  {
    nn::Actor<float> cloned(ctx.arch);
    load_actor(pre_sac_path, cloned);
    const int n = selection_episodes(ctx);
    const auto reset = [&](int e) {
      reset_at_start(kSelectionStream, static_cast<std::uint64_t>(e), static_cast<std::size_t>(e));
    };
    std::vector<HandOver> h_sac, h_cloned;
    const auto labeller = sim::BaselineController::labeller(sc, env.dynamics());
    OwnFlightFigures f_sac(sc, k), f_cloned(sc, k);
    const StepFigures s_sac{head, labeller, f_sac}, s_cloned{head, labeller, f_cloned};
    const auto o_sac = band_flights(env, judge, actor, n, reset, h_sac, "SAC", &s_sac);
    const auto o_cloned = band_flights(env, judge, cloned, n, reset, h_cloned, "cloned", &s_cloned);
    const std::string goal = judge.goal();
    const auto count = [&](const std::map<std::string, int>& o) { return judge.count(o); };
    const bool keep_sac = count(o_sac) >= count(o_cloned);
    if (!keep_sac) actor = cloned;
    res.next_start_states = keep_sac ? h_sac : h_cloned;
    res.report["selection"] = {
        {"episodes", n},
        {"goal", goal},
        {"judged_by", judge.described()},
        {"sac", o_sac},
        {"cloned", o_cloned},
        {"own_flights", {{"sac", f_sac.json(h_sac)}, {"cloned", f_cloned.json(h_cloned)}}},
        {"shipped", keep_sac ? "sac" : "cloned"}};
    spdlog::info("agent {}: {} of {} flights {} with SAC, {} cloned: ships the {} policy", k,
                 count(o_sac), n, goal, count(o_cloned), keep_sac ? "SAC" : "cloned");
    if (k < 3) save_handovers(L.handover(k + 1), res.next_start_states);
  }
  Eigen::setNbThreads(eigen_threads);
  write_file_atomic(report_path, res.report.dump(2) + "\n");
  save_actor(L.actor_done(k), actor);
  res.curve = std::move(curve);
  return res;
}

AgentResult adopt_agent(const AgentTrainingContext& ctx, sim::LandingEnv& env, int k,
                        const nn::Actor<float>& actor, const std::vector<HandOver>& start_states,
                        const nlohmann::json& source, std::vector<nn::Actor<float>> ensemble) {
  const RunLayout& L = ctx.layout;
  AgentResult res{actor, {}, {}, {}};
  const int n = selection_episodes(ctx);
  std::vector<HandOver> handed;
  const Judge judge{k};
  const auto outcomes = band_flights(
      env, judge, res.actor, n,
      [&](int e) {
        reset_to_start(env, ctx.scenario.train, k, start_states, kSelectionStream,
                       static_cast<std::uint64_t>(e), static_cast<std::size_t>(e));
      },
      handed, "adopted", nullptr, ensemble);
  res.report["adopted"] = source;
  res.report["selection"] = {
      {"episodes", n}, {"goal", judge.goal()}, {"adopted", outcomes}, {"shipped", "adopted"}};
  spdlog::info("agent {}: adopted from {}; {} of {} flights {}", k, source.at("bundle").dump(),
               judge.count(outcomes), n, judge.described());
  if (k < 3) save_handovers(L.handover(k + 1), handed);
  res.next_start_states = std::move(handed);
  save_curve(L.curve(k), res.curve);
  write_file_atomic(L.root / ("agent" + std::to_string(k) + "_report.json"),
                    res.report.dump(2) + "\n");
  save_actor(L.actor_done(k), res.actor);
  return res;
}

}  // namespace jezero::trainer
