#include "trainer/train_run.hpp"

#include <spdlog/spdlog.h>

#include <chrono>
#include <fstream>
#include <optional>

#include "common/atomic_file.hpp"
#include "common/input_error.hpp"
#include "nn/bundle.hpp"
#include "nn/export.hpp"
#include "trainer/agent_training.hpp"
#include "trainer/arch_from_scenario.hpp"
#include "trainer/archive.hpp"
#include "trainer/bundle_scenario.hpp"
#include "trainer/evaluate.hpp"
#include "trainer/learning_curve.hpp"

namespace jezero::trainer {
namespace fs = std::filesystem;
namespace ar = archive;

namespace {

void save_demos(const fs::path& path, const std::vector<BandData>& bands) {
  write_file_atomic(path, [&](std::ostream& o) {
    ar::put_magic(o, "demonstrations");
    for (const BandData& b : bands) save_band(o, b);
  });
  for (std::size_t k = 0; k < bands.size(); ++k) {
    save_handovers(path.string() + ".entries" + std::to_string(k + 1), bands[k].entries);
  }
}

std::vector<BandData> load_demos(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  ar::check_magic(in, "demonstrations");
  std::vector<BandData> bands(3);
  for (std::size_t k = 0; k < bands.size(); ++k) {
    bands[k] = load_band(in);
    bands[k].entries = load_handovers(path.string() + ".entries" + std::to_string(k + 1));
  }
  return bands;
}

// Null when every agent is trained here.
nlohmann::json agents_from_json(const TrainOptions& opt) {
  if (opt.agents_from.empty()) return nullptr;
  nlohmann::json j = {{"bundle", opt.agents_from.string()}, {"retrain_from", opt.retrain_from}};
  if (opt.retrain_to != 3) j["retrain_to"] = opt.retrain_to;  // runs before the key stay resumable
  return j;
}

// The actors of opt.agents_from outside retrain_from .. retrain_to, refused
// (InputError) when they do not fit the scenario's networks or frame gaps.
struct AdoptedAgents {
  std::vector<std::optional<nn::Actor<float>>> actors;   // actors[k - 1] = agent k, if adopted
  std::vector<std::vector<nn::Actor<float>>> ensembles;  // the draws flown beside actors[k - 1]
  std::vector<nlohmann::json> sources;                   // what adopt_agent reports
  bool adopts(int k) const {
    return static_cast<std::size_t>(k - 1) < actors.size() &&
           actors[static_cast<std::size_t>(k - 1)].has_value();
  }
  // The agents after k when all of them are adopted (else none): agent k is
  // then judged by the landings they make from its hand-overs.
  using Actors = std::vector<nn::Actor<float>>;
  Actors after(int k) const {
    Actors out;
    for (int j = k + 1; j <= 3; ++j) {
      if (!adopts(j)) return {};
      out.push_back(*actors[static_cast<std::size_t>(j - 1)]);
    }
    return out;
  }
};

AdoptedAgents adopted_agents(const TrainOptions& opt, const sim::Scenario& sc,
                             const nn::ArchSpec& arch) {
  AdoptedAgents out;
  if (opt.agents_from.empty()) return out;
  // Agent 1 is retrained only below adopted agents: retraining 1 to 3 adopts nothing.
  if (opt.retrain_from < 1 || opt.retrain_from > 3 ||
      (opt.retrain_from == 1 && opt.retrain_to == 3)) {
    throw InputError("--retrain-from", "",
                     "expected 2 or 3 with --agents-from, or 1 with --retrain-to 1 or 2, got " +
                         std::to_string(opt.retrain_from) + " (--retrain-to " +
                         std::to_string(opt.retrain_to) + ")");
  }
  if (opt.retrain_to < opt.retrain_from || opt.retrain_to > 3) {
    throw InputError("--retrain-to", "",
                     "expected " + std::to_string(opt.retrain_from) +
                         " (--retrain-from) to 3, got " + std::to_string(opt.retrain_to));
  }
  const nn::Bundle b = nn::read_bundle(opt.agents_from);
  const fs::path manifest = opt.agents_from / "manifest.json";
  const nn::ArchSpec& a = b.arch;
  if (a.image_px != arch.image_px || a.conv_channels != arch.conv_channels ||
      a.extractor_dense != arch.extractor_dense || a.actor_hidden != arch.actor_hidden ||
      a.actions != arch.actions) {
    throw InputError(
        manifest.string(), "arch",
        "expected the scenario's networks (" + arch.describe() + "), got " + a.describe());
  }
  check_frame_gaps(b, opt.agents_from.string(), sc);
  const int last_adopted = opt.retrain_to < 3 ? 3 : opt.retrain_from - 1;
  if (b.agents.size() < static_cast<std::size_t>(last_adopted)) {
    throw InputError(manifest.string(), "agents",
                     "expected at least " + std::to_string(last_adopted) + " agents");
  }
  out.actors.resize(3);
  out.ensembles.resize(3);
  out.sources.resize(3);
  for (int k = 1; k <= last_adopted; ++k) {
    if (k >= opt.retrain_from && k <= opt.retrain_to) continue;
    const auto i = static_cast<std::size_t>(k - 1);
    const nn::AgentModel& m = b.agents[i];
    // An ensemble above the retrained agents hands over as it flies; below
    // them it would judge them, which flies one network per agent.
    if (!m.ensemble.empty() && k > opt.retrain_to)
      throw InputError(manifest.string(), "agents[" + std::to_string(i) + "].ensemble",
                       "agent " + std::to_string(k) + " is an ensemble of " +
                           std::to_string(m.networks()) +
                           " networks: jezero train adopts ensembles above the retrained agents "
                           "only (--retrain-to " +
                           std::to_string(k) + " or more)");
    out.actors[i] = nn::actor_from_graph(m.graph, arch, (opt.agents_from / m.file).string());
    nlohmann::json files = nlohmann::json::array();
    for (const nn::EnsembleMember& e : m.ensemble) {
      out.ensembles[i].push_back(
          nn::actor_from_graph(e.graph, arch, (opt.agents_from / e.file).string()));
      files.push_back(e.file);
    }
    out.sources[i] = {{"bundle", opt.agents_from.string()}, {"file", m.file}};
    if (!files.empty()) out.sources[i]["ensemble"] = files;
  }
  return out;
}

}  // namespace

nlohmann::json train(const sim::Scenario& sc, std::shared_ptr<const sim::Terrain> terrain,
                     const TrainOptions& opt) {
  const auto t0 = std::chrono::steady_clock::now();
  const RunLayout L{opt.out};
  const std::string preset = opt.preset.empty() ? sc.train.preset : opt.preset;
  if (preset != "fast" && preset != "paper") {
    throw InputError("--preset", "", "expected 'fast' or 'paper', got '" + preset + "'");
  }
  const sim::SacParams& sac = preset == "paper" ? sc.sac : sc.sac_fast;
  const fs::path run_json = L.root / "run.json";
  double earlier_s = 0.0;
  if (fs::exists(L.checkpoints())) {
    if (!opt.resume) {
      throw InputError(
          L.root.string(), "",
          "a run is already here: pass --resume to continue it, or choose another --out");
    }
    std::ifstream in(run_json);
    const nlohmann::json r = nlohmann::json::parse(in);
    if (r.at("scenario_sha256") != sc.sha256) {
      throw InputError(sc.file.string(), "",
                       "differs from the scenario this run was started with (sha256 " +
                           r.at("scenario_sha256").get<std::string>() + ")");
    }
    if (r.at("preset") != preset) {
      throw InputError("--preset", "",
                       "this run was started with preset " + r.at("preset").get<std::string>());
    }
    if (r.value("agents_from", nlohmann::json()) != agents_from_json(opt)) {
      throw InputError(
          "--agents-from", "",
          "this run was started with " + r.value("agents_from", nlohmann::json()).dump() +
              "; resume it with the same --agents-from, --retrain-from and --retrain-to");
    }
    earlier_s = r.value("wall_time_s", 0.0);
    spdlog::info("resuming {} ({:.0f} s trained before)", L.root.string(), earlier_s);
  }
  const nn::ArchSpec arch = arch_from_scenario(sc);
  const AdoptedAgents adopted = adopted_agents(opt, sc, arch);
  fs::create_directories(L.checkpoints());
  auto write_run = [&](const std::string& state) {
    const double wall =
        earlier_s + std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const nlohmann::json r = {{"command", opt.command_line},
                              {"scenario", sc.file.string()},
                              {"scenario_sha256", sc.sha256},
                              {"preset", preset},
                              {"seed", sc.train.seed},
                              {"budget_scale", opt.budget_scale},
                              {"agents_from", agents_from_json(opt)},
                              {"state", state},
                              {"wall_time_s", wall}};
    write_file_atomic(run_json, r.dump(2) + "\n");
    return wall;
  };
  write_run("started");

  sim::LandingEnv env(sc, std::move(terrain));

  std::vector<BandData> demos;
  if (fs::exists(L.demos())) {
    demos = load_demos(L.demos());
    spdlog::info("demonstrations loaded from {}", L.demos().string());
  } else {
    const int n = std::max(1, static_cast<int>(sc.train.demo_episodes * opt.budget_scale));
    demos = collect_demonstrations(env, n, sc.train.demo_action_noise, sc.train.seed);
    save_demos(L.demos(), demos);
  }
  write_run("demonstrations");

  AgentTrainingContext ctx{sc, sac, arch, L, opt.budget_scale, earlier_s};
  std::vector<nn::Actor<float>> actors;
  std::vector<std::vector<nn::Actor<float>>> ensembles;
  std::vector<LearningCurve> curves;
  nlohmann::json reports;
  std::vector<HandOver> starts;
  for (int k = 1; k <= 3; ++k) {
    if (k > 1 && starts.empty()) {
      spdlog::warn(
          "agent {} got no hand-over states from agent {}: it starts from the "
          "demonstrations' band entries",
          k, k - 1);
      starts = demos[static_cast<std::size_t>(k - 1)].entries;
    }
    const auto i = static_cast<std::size_t>(k - 1);
    // "view" judges agent k by its band even above adopted agents.
    const bool by_landing = sc.train.handover_judged_by == "landing";
    AgentResult r = adopted.adopts(k) && !fs::exists(L.actor_done(k))
                        ? adopt_agent(ctx, env, k, *adopted.actors[i], starts, adopted.sources[i],
                                      adopted.ensembles[i])
                        : train_agent(ctx, env, k, demos[i], starts,
                                      by_landing ? adopted.after(k) : AdoptedAgents::Actors{});
    reports["agent" + std::to_string(k)] = r.report;
    starts = std::move(r.next_start_states);
    actors.push_back(std::move(r.actor));
    // An adopted agent keeps its draws (a resumed run loads it as trained:
    // they come from the bundle again); a trained one has none.
    ensembles.push_back(adopted.adopts(k) ? adopted.ensembles[i] : std::vector<nn::Actor<float>>{});
    curves.push_back(std::move(r.curve));
    write_run("agent" + std::to_string(k));
  }
  write_learning_curves_png(L.root / "learning_curves.png", curves);

  // Evaluation: all three with switching by altitude, seeds never trained on.
  const int n_eval =
      std::max(1, static_cast<int>(sc.train.eval_episodes * std::min(1.0, opt.budget_scale * 10)));
  EvaluationResult ev =
      evaluate_agents(sc, env, actors, opt.eval_seed, n_eval, L.eval(), ensembles);

  // The bundle.
  nn::Bundle b;
  b.arch = arch;
  const auto bands = nn::default_bands(sc.episode.agent1_above_m, sc.episode.agent3_below_m, 3);
  for (int k = 1; k <= 3; ++k) {
    nn::AgentModel a;
    a.index = k;
    a.band = bands[static_cast<std::size_t>(k - 1)];
    a.frame_gap_steps = sc.episode.frame_gap_steps[static_cast<std::size_t>(k - 1)];
    a.file = "agent" + std::to_string(k) + ".onnx";
    a.graph =
        nn::agent_graph(actors[static_cast<std::size_t>(k - 1)], arch, "agent" + std::to_string(k));
    for (const nn::Actor<float>& m : ensembles[static_cast<std::size_t>(k - 1)]) {
      const std::string name =
          "agent" + std::to_string(k) + "_draw" + std::to_string(a.networks() + 1);
      a.ensemble.push_back({name + ".onnx", nn::agent_graph(m, arch, name)});
    }
    a.background =
        nn::uniform_background(ev.background_features.at(static_cast<std::size_t>(k - 1)));
    b.agents.push_back(std::move(a));
  }
  nn::Rng drng(sc.train.seed ^ 0xD37EC7ULL);
  nn::Detector<float> detector(arch);  // trained by the attack-detection stage (docs/training.md)
  detector.init(drng);
  b.detectors = {{"detector.onnx", nn::detector_graph(detector, "detector")}};
  b.action_scaling = {sc.lander.thrust_xy_max_n, sc.lander.thrust_z_max_n};
  b.training.command = opt.command_line;
  b.training.seed = sc.train.seed;
  b.training.wall_time_s = write_run("evaluated");
  b.training.evaluation = ev.figures;
  b.scenario_sha256 = sc.sha256;
  nn::write_bundle(L.bundle(), b);
  write_run("done");
  spdlog::info("bundle written to {}", L.bundle().string());
  nlohmann::json out = ev.summary;
  out["training"] = reports;
  write_file_atomic(L.root / "report.json", out.dump(2) + "\n");
  return out;
}

}  // namespace jezero::trainer
