#include "trainer/experiment_table6.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <array>
#include <cmath>
#include <map>
#include <optional>

#include "common/atomic_file.hpp"
#include "common/progress.hpp"
#include "common/rng.hpp"
#include "common/stats.hpp"
#include "nn/export.hpp"
#include "sim/frame_attack.hpp"
#include "trainer/attack_flight.hpp"
#include "trainer/attack_tamper.hpp"
#include "trainer/detector_training.hpp"
#include "trainer/navigation_filter.hpp"

namespace jezero::trainer {

namespace {

constexpr double kBlurSigmaPx = 1.0;       // a slightly defocused camera
constexpr double kBrightnessChange = 0.1;  // +-10 %

// Paper Table 6: landing success and detection accuracy per eps.
const std::map<double, std::pair<double, double>> kPaper = {{20, {0.0, 0.9964}},
                                                            {15, {0.0333, 0.9976}},
                                                            {10, {0.20, 0.9939}},
                                                            {5, {0.40, 0.9894}},
                                                            {1, {1.0, 0.840}}};

// The executive's verdicts (FrameRecord::alarm, the bundle's k of n) give
// Eq. 26, TPR and FPR; the scores (the average of P the threshold compares)
// the threshold-free figures, AUROC and TPR at 1 % FPR.
struct Tally {
  std::vector<float> p, y;  // every monitored frame
  int true_alarms = 0, attacked = 0, false_alarms = 0, clean = 0;
  void add(const LoopResult& r) {
    for (const FrameRecord& f : r.frames) {
      if (std::isnan(f.p_attack)) continue;
      p.push_back(static_cast<float>(f.p_average));
      y.push_back(f.attacked ? 1.0f : 0.0f);
      (f.attacked ? true_alarms : false_alarms) += f.alarm ? 1 : 0;
      ++(f.attacked ? attacked : clean);
    }
  }
  int frames() const { return attacked + clean; }
  // Eq. 26: correct verdicts over every monitored frame.
  double accuracy() const {
    return frames() > 0 ? static_cast<double>(true_alarms + clean - false_alarms) / frames() : 0.0;
  }
  double tpr() const { return attacked > 0 ? static_cast<double>(true_alarms) / attacked : 0.0; }
  double fpr() const { return clean > 0 ? static_cast<double>(false_alarms) / clean : 0.0; }
  // AUROC and TPR at 1 % FPR (binary_metrics' figures that do not depend on
  // a threshold, so none is passed).
  BinaryMetrics ranking() const { return binary_metrics(p, y, 0.5); }
};

// The benign rows' control: the window is judged, the frames are left as
// the camera made them (`seen` arrives as a copy of the truth).
class UntouchedCamera : public sim::CameraTamper {
 public:
  void tamper(const sim::LandingEnv&, const sim::Observation&, sim::Observation&) override {}
};

// One CSV row per monitored frame (Table6Options::frames_csv).
struct FrameLog {
  bool on;
  // p_average: what the threshold compares; alarm: the executive's verdict.
  std::string csv = "kind,eps_255,seed,step,agent,attacked,p_attack,p_average,alarm\n";
  void add(const std::string& kind, double eps_255, std::uint64_t seed, const LoopResult& r) {
    if (!on) return;
    for (const FrameRecord& f : r.frames) {
      if (std::isnan(f.p_attack)) continue;
      csv += fmt::format("{},{:g},{},{},{},{},{:.9g},{:.9g},{}\n", kind, eps_255, seed, f.step,
                         f.agent, f.attacked ? 1 : 0, f.p_attack, f.p_average, f.alarm ? 1 : 0);
    }
  }
};

// {alarms, frames}: their share, 0 without frames.
double rate(const std::pair<int, int>& c) {
  return c.second > 0 ? static_cast<double>(c.first) / c.second : 0.0;
}

// {alarms, frames} per agent, as {"k": {"rate", "frames"}}.
nlohmann::json by_agent_json(const std::map<int, std::pair<int, int>>& agent) {
  nlohmann::json by_agent = nlohmann::json::object();
  for (const auto& [k, c] : agent)
    by_agent[std::to_string(k)] = {{"rate", rate(c)}, {"frames", c.second}};
  return by_agent;
}

// The false-alarm rates of one eps's FGSM flights, by phase and by agent.
nlohmann::json false_alarms_json(const std::array<std::pair<int, int>, 3>& phase,
                                 const std::map<int, std::pair<int, int>>& agent) {
  return {{"before_attack", {{"rate", rate(phase[0])}, {"frames", phase[0].second}}},
          {"after_attack",
           {{"rate", rate({phase[1].first + phase[2].first, phase[1].second + phase[2].second})},
            {"frames", phase[1].second + phase[2].second}}},
          // within one window's length after the attack, and later
          {"after_attack_near", {{"rate", rate(phase[1])}, {"frames", phase[1].second}}},
          {"after_attack_late", {{"rate", rate(phase[2])}, {"frames", phase[2].second}}},
          {"by_agent", by_agent_json(agent)}};
}

}  // namespace

nlohmann::json experiment_table6(const sim::Scenario& sc,
                                 std::shared_ptr<const sim::Terrain> terrain,
                                 const Table6Options& o) {
  const sim::DetectorParams& dp = sc.detector;
  BundleAgents agents = BundleAgents::load(o.bundle_dir, sc);
  const nn::Bundle& b = agents.bundle;
  DetectorMonitor monitor(b);
  sim::LandingEnv env(sc, std::move(terrain));
  VisionPolicy policy(agents.band, sc.camera.image_px);
  // The recovery's guidance law is the trainer's labeller, the demonstrator
  // the agents learned from, so a hand-back to the camera is a small step.
  const auto guidance = sim::BaselineController::labeller(sc, env.dynamics());
  const double vision_gain = o.vision_gain.value_or(dp.recovery_vision_gain);
  const std::string vision_gain_from = vision_gain == 0.0 ? "the clean gain search"
                                       : o.vision_gain    ? "--vision-gain"
                                                          : "[detector] recovery_vision_gain";
  const NavigationModel nav_model = fit_navigation(
      env, policy, guidance, o.navigation_flights, o.navigation_seed,
      std::max(1, dp.recovery_hold_steps),
      [&](int step, int agent, const std::vector<float>& f) {
        return monitor.next(
            step, agent,
            agents.explainers.at(static_cast<std::size_t>(agent - 1)).explain(f.data()));
      },
      vision_gain);
  NavigationFilter nav(sc, env.dynamics(), nav_model);
  // The executive counts an alarm when P(attack) is above both the agent's
  // detector threshold and this floor (NaN: the threshold alone).
  const double recovery_threshold =
      o.recovery_false_alarms > 0
          ? quantile(nav_model.clean_p_attack, 1.0 - o.recovery_false_alarms)
          : std::numeric_limits<double>::quiet_NaN();
  spdlog::info(
      "navigation filter: vision gain {:g}, altimeter gain {:g}; recovery threshold {:.4f}",
      nav_model.gains.vision, nav_model.gains.altimeter, recovery_threshold);

  const int n_eps = static_cast<int>(dp.eps_255.size());
  const int benign_kinds = n_eps + 4;  // the control, Gaussian per eps, blur, brightness + and -
  Progress progress("table6",
                    static_cast<std::int64_t>(n_eps) * o.episodes +
                        static_cast<std::int64_t>(benign_kinds) * dp.benign_episodes,
                    "episodes");
  std::int64_t done = 0;

  // Per seed: the clean flight's length and outcome.
  std::map<std::uint64_t, std::pair<int, bool>> clean;
  auto clean_flight = [&](std::uint64_t seed) {
    auto it = clean.find(seed);
    if (it != clean.end()) return it->second;
    LoopOptions lo;
    const LoopResult r = fly_in_loop(env, seed, agents, policy, lo);
    return clean[seed] = {static_cast<int>(r.frames.size()), r.landed()};
  };
  auto recovering = [&](LoopOptions lo, Recovery how) {
    lo.recovery = how;
    lo.distrust_steps = dp.recovery_hold_steps;
    lo.confirm_alarms = o.confirm_alarms;
    lo.distrust_on_alarm = o.distrust_on_alarm;
    lo.recovery_bands = o.recovery_bands;
    lo.recovery_threshold = recovery_threshold;
    lo.navigation = &nav;
    lo.guidance = &guidance;
    return lo;
  };
  // Per seed, without attack: does the dead-reckoning executive still land
  // when only the detector's false alarms make it distrust the camera?
  std::map<std::uint64_t, std::pair<bool, double>> clean_recovering;
  auto clean_flight_recovering = [&](std::uint64_t seed) {
    auto it = clean_recovering.find(seed);
    if (it != clean_recovering.end()) return it->second;
    LoopOptions lo;
    lo.monitor = &monitor;
    const LoopResult r =
        fly_in_loop(env, seed, agents, policy, recovering(lo, Recovery::kDeadReckoning));
    int distrusted = 0;
    for (const FrameRecord& f : r.frames) distrusted += f.distrusted ? 1 : 0;
    return clean_recovering[seed] = {r.landed(), static_cast<double>(distrusted) /
                                                     std::max<std::size_t>(1, r.frames.size())};
  };
  auto onset_of = [&](std::uint64_t seed, int length) {
    Rng r(seed ^ 0x0A5E7ULL);
    return static_cast<int>(r.uniform() * std::max(1, length));
  };

  nlohmann::json rows = nlohmann::json::array();
  Tally all_fgsm;
  FrameLog frame_log{!o.frames_csv.empty()};
  for (double eps_255 : dp.eps_255) {
    Tally fgsm, pgd;
    int landed = 0, landed_hold = 0, landed_dr = 0, landed_clean = 0, landed_clean_dr = 0;
    int attacked_frames = 0, dr_frames = 0, dr_distrusted = 0;
    double clean_distrusted = 0;
    std::vector<double> delays;
    int missed = 0;
    double shift_fgsm = 0, shift_noise = 0, shift_pgd = 0;
    int pgd_attacked = 0;
    // Where the false alarms of the FGSM flights are: clean frames before
    // the attack, after it (a state the attack pushed the lander into, seen
    // through a clean camera), and by the agent flying.
    // {alarms, frames}: before; after, within attack_steps of the window's end; later
    std::array<std::pair<int, int>, 3> fa_phase{};
    std::map<int, std::pair<int, int>> fa_agent;
    for (int i = 0; i < o.episodes; ++i) {
      const std::uint64_t seed = o.first_seed + static_cast<std::uint64_t>(i);
      const auto [length, clean_landed] = clean_flight(seed);
      landed_clean += clean_landed ? 1 : 0;
      const auto [clean_dr_landed, clean_dr_share] = clean_flight_recovering(seed);
      landed_clean_dr += clean_dr_landed ? 1 : 0;
      clean_distrusted += clean_dr_share;
      const int onset = onset_of(seed, length);
      const sim::TamperWindow window{onset, dp.attack_steps};
      AttackOptions ao;
      ao.eps = eps_255 / 255.0;
      ao.pgd_steps = dp.pgd_steps;
      ao.pgd_step_fraction = dp.pgd_step_fraction;
      const std::uint64_t attack_seed = seed * 31 + static_cast<std::uint64_t>(eps_255 * 1000);

      LoopOptions lo;
      lo.window = window;
      lo.monitor = &monitor;
      {
        AttackTamper t(agents.band, sc.camera.image_px, ao, window, attack_seed);
        t.measure_controls(true);
        lo.tamper = &t;
        const LoopResult r = fly_in_loop(env, seed, agents, policy, lo);
        shift_fgsm += t.mean_action_shift() * t.attacked_frames();
        shift_noise += t.mean_control_shift() * t.attacked_frames();
        landed += r.landed() ? 1 : 0;
        fgsm.add(r);
        all_fgsm.add(r);
        frame_log.add("fgsm", eps_255, seed, r);
        int in_window = 0, first = -1;
        for (const FrameRecord& f : r.frames) {
          if (!f.attacked) {
            if (std::isnan(f.p_attack)) continue;
            auto& ph = fa_phase[f.step < onset ? 0 : f.step < onset + 2 * dp.attack_steps ? 1 : 2];
            auto& ag = fa_agent[f.agent];
            ph.first += f.alarm ? 1 : 0;
            ++ph.second;
            ag.first += f.alarm ? 1 : 0;
            ++ag.second;
            continue;
          }
          if (first < 0 && f.alarm) first = in_window;
          ++in_window;
        }
        attacked_frames += in_window;
        if (in_window > 0) {
          if (first >= 0) {
            delays.push_back(first);
          } else {
            ++missed;
          }
        }
      }
      {
        AttackTamper t(agents.band, sc.camera.image_px, ao, window, attack_seed);
        lo.tamper = &t;
        landed_hold +=
            fly_in_loop(env, seed, agents, policy, recovering(lo, Recovery::kHoldCommand)).landed()
                ? 1
                : 0;
      }
      {
        AttackTamper t(agents.band, sc.camera.image_px, ao, window, attack_seed);
        lo.tamper = &t;
        const LoopResult r =
            fly_in_loop(env, seed, agents, policy, recovering(lo, Recovery::kDeadReckoning));
        landed_dr += r.landed() ? 1 : 0;
        for (const FrameRecord& f : r.frames) dr_distrusted += f.distrusted ? 1 : 0;
        dr_frames += static_cast<int>(r.frames.size());
      }
      {
        AttackOptions po = ao;
        po.method = AttackMethod::kPgd;
        AttackTamper t(agents.band, sc.camera.image_px, po, window, attack_seed + 1);
        lo.tamper = &t;
        lo.monitor_only_in_window = true;
        lo.stop_at_step = onset + dp.attack_steps;
        const LoopResult r = fly_in_loop(env, seed, agents, policy, lo);
        pgd.add(r);
        frame_log.add("pgd", eps_255, seed, r);
        shift_pgd += t.mean_action_shift() * t.attacked_frames();
        pgd_attacked += t.attacked_frames();
      }
      progress.update(++done, fmt::format("eps {:g}/255", eps_255));
    }
    const BinaryMetrics m = fgsm.ranking();
    const Summary ds = summarize(delays);
    nlohmann::json row = {
        {"eps_255", eps_255},
        {"episodes", o.episodes},
        {"landing_success", static_cast<double>(landed) / o.episodes},
        {"landing_success_with_recovery", static_cast<double>(landed_dr) / o.episodes},
        {"landing_success_holding_command", static_cast<double>(landed_hold) / o.episodes},
        {"landing_success_clean", static_cast<double>(landed_clean) / o.episodes},
        {"landing_success_clean_with_recovery", static_cast<double>(landed_clean_dr) / o.episodes},
        {"distrusted_share_attacked",
         dr_frames > 0 ? static_cast<double>(dr_distrusted) / dr_frames : 0.0},
        {"distrusted_share_clean", clean_distrusted / o.episodes},
        {"detection_accuracy", fgsm.accuracy()},
        {"frames", fgsm.frames()},
        {"attacked_frames", attacked_frames},
        {"tpr", fgsm.tpr()},
        {"fpr", fgsm.fpr()},
        {"auroc", m.auroc},
        {"tpr_at_1pct_fpr", m.tpr_at_1pct_fpr},
        {"false_alarms", false_alarms_json(fa_phase, fa_agent)},
        {"detection_delay_steps", to_json(ds)},
        {"attacks_never_detected", missed},
        {"pgd_tpr", pgd.tpr()},
        {"action_shift_fgsm", attacked_frames > 0 ? shift_fgsm / attacked_frames : 0.0},
        {"action_shift_random_noise", attacked_frames > 0 ? shift_noise / attacked_frames : 0.0},
        {"action_shift_pgd", pgd_attacked > 0 ? shift_pgd / pgd_attacked : 0.0},
        {"pgd_frames", pgd.frames()}};
    if (kPaper.count(eps_255)) {
      row["paper_landing_success"] = kPaper.at(eps_255).first;
      row["paper_detection_accuracy"] = kPaper.at(eps_255).second;
    }
    rows.push_back(row);
  }

  // Benign perturbations: not attacks, so every alarm is a false one. The
  // control flies the same windows through an untouched camera: what the
  // detector says of those states anyway, so that a reader can tell the
  // perturbation's false alarms from the flight's.
  nlohmann::json benign = nlohmann::json::array();
  // No kind: the control.
  auto benign_run = [&](const std::string& name, std::optional<sim::BenignKind> kind,
                        double magnitude) {
    int flights_alarmed = 0, suspects = 0;
    std::pair<int, int> all{};  // {alarms, frames}
    std::map<int, std::pair<int, int>> by_agent;
    for (int i = 0; i < dp.benign_episodes; ++i) {
      const std::uint64_t seed = o.first_seed + static_cast<std::uint64_t>(i);
      const int onset = onset_of(seed, clean_flight(seed).first);
      const sim::TamperWindow window{onset, dp.attack_steps};
      UntouchedCamera none;
      std::optional<sim::BenignTamper> perturbed;
      if (kind) perturbed.emplace(*kind, magnitude, window, seed ^ 0xBE9149ULL);
      LoopOptions lo;
      lo.tamper = kind ? static_cast<sim::CameraTamper*>(&*perturbed) : &none;
      lo.window = window;
      lo.monitor = &monitor;
      lo.monitor_only_in_window = true;
      lo.stop_at_step = onset + dp.attack_steps;
      const LoopResult r = fly_in_loop(env, seed, agents, policy, lo);
      frame_log.add(name, magnitude, seed, r);
      int flight_alarms = 0;
      for (const FrameRecord& f : r.frames) {
        if (!f.attacked) continue;
        flight_alarms += f.alarm ? 1 : 0;
        suspects += f.above ? 1 : 0;
        auto& ag = by_agent[f.agent];
        ag.first += f.alarm ? 1 : 0;
        ++ag.second;
        ++all.second;
      }
      all.first += flight_alarms;
      flights_alarmed += flight_alarms > 0 ? 1 : 0;
      progress.update(++done, name);
    }
    benign.push_back({{"perturbation", name},
                      {"control", !kind.has_value()},
                      {"frames", all.second},
                      {"alarms", all.first},
                      {"flights", dp.benign_episodes},
                      {"flights_with_alarm", flights_alarmed},
                      {"by_agent", by_agent_json(by_agent)},
                      {"false_alarm_rate", rate(all)},
                      // What the recovery reacts to (LoopOptions::distrust_on_alarm
                      // off): frames above the threshold, alarm or not.
                      {"suspect_rate", rate({suspects, all.second})}});
  };
  benign_run("none (the control: the same windows through an untouched camera)", std::nullopt, 0);
  for (double e : dp.eps_255)
    benign_run(fmt::format("gaussian noise sigma {:g}/255", e), sim::BenignKind::kGaussianNoise, e);
  benign_run(fmt::format("gaussian blur sigma {:g} px", kBlurSigmaPx), sim::BenignKind::kBlur,
             kBlurSigmaPx);
  benign_run("brightness +10 %", sim::BenignKind::kBrightness, kBrightnessChange);
  benign_run("brightness -10 %", sim::BenignKind::kBrightness, -kBrightnessChange);
  progress.finish();
  // The eight perturbations' figures, the control left out.
  std::pair<int, int> pooled{};
  double rate_sum = 0, worst = 0, suspect_sum = 0, suspect_worst = 0;
  int kinds = 0;
  for (const auto& row : benign) {
    if (row["control"].get<bool>()) continue;
    pooled.first += row["alarms"].get<int>();
    pooled.second += row["frames"].get<int>();
    rate_sum += row["false_alarm_rate"].get<double>();
    worst = std::max(worst, row["false_alarm_rate"].get<double>());
    suspect_sum += row["suspect_rate"].get<double>();
    suspect_worst = std::max(suspect_worst, row["suspect_rate"].get<double>());
    ++kinds;
  }
  if (frame_log.on) {
    if (o.frames_csv.has_parent_path())
      std::filesystem::create_directories(o.frames_csv.parent_path());
    write_file_atomic(o.frames_csv, frame_log.csv);
  }

  double s_land = 0, s_acc = 0, s_rec = 0, s_hold = 0;
  for (const auto& r : rows) {
    s_land += r["landing_success"].get<double>();
    s_acc += r["detection_accuracy"].get<double>();
    s_rec += r["landing_success_with_recovery"].get<double>();
    s_hold += r["landing_success_holding_command"].get<double>();
  }
  const double n = static_cast<double>(std::max<std::size_t>(1, rows.size()));
  const BinaryMetrics ma = all_fgsm.ranking();
  std::vector<double> thresholds;
  for (const nn::DetectorModel& d : b.detectors) thresholds.push_back(d.threshold);
  nlohmann::json navigation = nav_model.report;
  navigation["vision_gain_from"] = vision_gain_from;
  return {{"table", 6},
          {"bundle", o.bundle_dir.string()},
          {"first_seed", o.first_seed},
          {"attack_steps", dp.attack_steps},
          {"recovery_hold_steps", dp.recovery_hold_steps},
          {"recovery", "dead reckoning"},
          {"confirm_alarms", o.confirm_alarms},
          {"distrust_on", o.distrust_on_alarm ? "alarm" : "suspect"},
          {"alarm_k_of_n", {b.alarm_at_least, b.alarm_of_last}},
          {"recovery_bands", o.recovery_bands},
          {"recovery_false_alarms", o.recovery_false_alarms},
          {"recovery_threshold", recovery_threshold},
          {"navigation", navigation},
          {"thresholds", thresholds},
          {"rows", rows},
          {"average",
           {{"landing_success", s_land / n},
            {"detection_accuracy", s_acc / n},
            {"landing_success_with_recovery", s_rec / n},
            {"landing_success_holding_command", s_hold / n},
            {"auroc", ma.auroc},
            {"tpr_at_1pct_fpr", ma.tpr_at_1pct_fpr},
            {"paper_landing_success", 0.4867},
            {"paper_detection_accuracy", 0.9635}}},
          {"benign", benign},
          {"benign_average",
           {{"false_alarm_rate", kinds > 0 ? rate_sum / kinds : 0.0},
            {"pooled_false_alarm_rate", rate(pooled)},
            {"worst_false_alarm_rate", worst},
            {"suspect_rate", kinds > 0 ? suspect_sum / kinds : 0.0},
            {"worst_suspect_rate", suspect_worst},
            {"goal", 0.01}}},
          {"wall_time_s", progress.elapsed_s()}};
}

std::string table6_markdown(const nlohmann::json& r) {
  auto pct = [](double v) { return fmt::format("{:.2f} %", 100 * v); };
  auto paper = [&](const nlohmann::json& row, const char* k) {
    return row.contains(k) ? pct(row[k].get<double>()) : std::string("-");
  };
  // {"rate", "frames"} as "x % of n"; by_agent_json's three agents as cells.
  auto cell = [&](const nlohmann::json& c) {
    return fmt::format("{} of {}", pct(c["rate"].get<double>()), c["frames"].get<int>());
  };
  auto agent_cells = [&](const nlohmann::json& by_agent) {
    std::string cells;
    for (const char* k : {"1", "2", "3"})
      cells += " " + (by_agent.contains(k) ? cell(by_agent[k]) : std::string("-")) + " |";
    return cells;
  };
  std::string s = "## Table 6: agents and detector in the loop (FGSM)\n\n";
  s += "| eps | landing, paper | landing, ours | with recovery (dead reckoning) | holding the "
       "command | clean flights | clean, with recovery | detection "
       "(Eq. 26), paper | detection, ours | TPR | FPR | AUROC | TPR at 1 % FPR | delay "
       "(steps, mean / p95) | never detected | PGD TPR |\n";
  s += "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& row : r["rows"]) {
    const auto& d = row["detection_delay_steps"];
    s += fmt::format(
        "| {:g}/255 | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {:.4f} | {} | {:.1f} / "
        "{:.0f} | {} | {} |\n",
        row["eps_255"].get<double>(), paper(row, "paper_landing_success"),
        pct(row["landing_success"].get<double>()),
        pct(row["landing_success_with_recovery"].get<double>()),
        pct(row["landing_success_holding_command"].get<double>()),
        pct(row["landing_success_clean"].get<double>()),
        pct(row["landing_success_clean_with_recovery"].get<double>()),
        paper(row, "paper_detection_accuracy"), pct(row["detection_accuracy"].get<double>()),
        pct(row["tpr"].get<double>()), pct(row["fpr"].get<double>()), row["auroc"].get<double>(),
        pct(row["tpr_at_1pct_fpr"].get<double>()), d["mean"].get<double>(), d["p95"].get<double>(),
        row["attacks_never_detected"].get<int>(), pct(row["pgd_tpr"].get<double>()));
  }
  const auto& a = r["average"];
  s += fmt::format(
      "| average | 48.67 % | {} | {} | {} | | | 96.35 % | {} | | | {:.4f} | {} | | | |\n",
      pct(a["landing_success"].get<double>()),
      pct(a["landing_success_with_recovery"].get<double>()),
      pct(a["landing_success_holding_command"].get<double>()),
      pct(a["detection_accuracy"].get<double>()), a["auroc"].get<double>(),
      pct(a["tpr_at_1pct_fpr"].get<double>()));
  const auto& kn = r["alarm_k_of_n"];
  s += fmt::format(
      "\nA verdict (Eq. 26, TPR, FPR, false alarms, delay) is the executive's: an attack when "
      "P(attack) was above the agent's threshold in at least {} of the last {} judged frames "
      "(the bundle's detector.alarm_k_of_n{}).\n",
      kn[0].get<int>(), kn[1].get<int>(), kn[1].get<int>() == 1 ? ": each frame's own" : "");
  s += "\nWhere the FPR's false alarms are (clean frames of the FGSM flights): before the "
       "attack, after it (the camera clean again, the lander where the attack left it), and by "
       "the agent flying. After it: within one window's length of its end, and later.\n\n| eps "
       "| before the attack | after it | within a window after | later | agent 1 | agent 2 | "
       "agent 3 |\n|---|---|---|---|---|---|---|---|\n";
  for (const auto& row : r["rows"]) {
    if (!row.contains("false_alarms")) continue;
    const auto& fa = row["false_alarms"];
    s += fmt::format("| {:g}/255 | {} | {} | {} | {} |{}\n", row["eps_255"].get<double>(),
                     cell(fa["before_attack"]), cell(fa["after_attack"]),
                     cell(fa["after_attack_near"]), cell(fa["after_attack_late"]),
                     agent_cells(fa["by_agent"]));
  }
  const auto& nav = r["navigation"];
  s += fmt::format(
      "\nRecovery: after a detection the executive distrusts the camera for {} steps (renewed "
      "while it fires). Dead reckoning flies the labeller's guidance law on a navigation "
      "filter's estimate: the features' least-squares state estimate blended in at gain {:g} (from "
      "{}) "
      "while the camera is trusted, the altimeter at gain {:g}, and the lander's model "
      "propagating the commanded thrust. Holding flies the last trusted command. Episodes per "
      "eps: {}, first seed {}.\n",
      r["recovery_hold_steps"].get<int>(), nav["vision_gain"].get<double>(),
      nav["vision_gain_from"].get<std::string>(), nav["altimeter_gain"].get<double>(),
      r["rows"][0]["episodes"].get<int>(), r["first_seed"].get<std::uint64_t>());
  s += fmt::format(
      "\nNavigation filter, fitted on {} clean flights from seed {} (even flights fit, odd "
      "flights test):\n\n| agent | frames fit / test | horizontal position RMSE | velocity "
      "RMSE |\n|---|---|---|---|\n",
      nav["flights"].get<int>(), nav["first_seed"].get<std::uint64_t>());
  for (const auto& a1 : nav["agents"])
    s += fmt::format("| {} | {} / {} | {:.2f} m | {:.2f} m/s |\n", a1["agent"].get<int>(),
                     a1["fit_frames"].get<std::size_t>(), a1["test_frames"].get<std::size_t>(),
                     a1["horizontal_position_rmse_m"].get<double>(),
                     a1["velocity_rmse_mps"].get<double>());
  for (const auto& g : nav["gain_search"])
    if (g["vision_gain"].get<double>() == nav["vision_gain"].get<double>() &&
        g["altimeter_gain"].get<double>() == nav["altimeter_gain"].get<double>())
      s += fmt::format(
          "\nDead-reckoned {} steps from a trusted frame (test flights, the chosen gains): "
          "position RMSE {:.2f} m, velocity RMSE {:.2f} m/s, RMS guidance-command error {:.4f} "
          "(actions in [-1, 1]^3).\n",
          nav["horizon_steps"].get<int>(), g["position_rmse_m"].get<double>(),
          g["velocity_rmse_mps"].get<double>(), g["rms_command_error"].get<double>());
  const auto& clean = nav["clean_search_choice"];
  s += fmt::format(
      "The clean flights alone would choose vision gain {:g} and altimeter gain {:g} (RMS "
      "command error {:.4f}).\n",
      clean["vision_gain"].get<double>(), clean["altimeter_gain"].get<double>(),
      clean["rms_command_error"].get<double>());
  s += "\nShare of frames flown on the recovery command (dead reckoning):\n\n| eps | attacked "
       "flights | clean flights |\n|---|---|---|\n";
  for (const auto& row : r["rows"])
    s += fmt::format("| {:g}/255 | {} | {} |\n", row["eps_255"].get<double>(),
                     pct(row["distrusted_share_attacked"].get<double>()),
                     pct(row["distrusted_share_clean"].get<double>()));
  s += "\nMean squared action shift |a(x') - a(x)|^2 on the attacked frames (actions in [-1, "
       "1]^3):\n\n"
       "| eps | FGSM | PGD | random +-eps noise |\n|---|---|---|---|\n";
  for (const auto& row : r["rows"])
    s += fmt::format("| {:g}/255 | {:.4f} | {:.4f} | {:.4f} |\n", row["eps_255"].get<double>(),
                     row["action_shift_fgsm"].get<double>(), row["action_shift_pgd"].get<double>(),
                     row["action_shift_random_noise"].get<double>());
  s += "\n### False alarms on benign perturbations (not attacks)\n\n| perturbation | frames | "
       "false alarms | flights with an alarm | agent 1 | agent 2 | agent 3 | suspect frames |\n"
       "|---|---|---|---|---|---|---|---|\n";
  for (const auto& row : r["benign"])
    s += fmt::format("| {} | {} | {} | {} of {} |{} {} |\n", row["perturbation"].get<std::string>(),
                     row["frames"].get<int>(), pct(row["false_alarm_rate"].get<double>()),
                     row["flights_with_alarm"].get<int>(), row["flights"].get<int>(),
                     agent_cells(row["by_agent"]), pct(row["suspect_rate"].get<double>()));
  if (r.contains("benign_average")) {
    const auto& ba = r["benign_average"];
    s += fmt::format(
        "\nThe perturbations (not the control) alarm on {} of their frames on average ({} of "
        "all their frames pooled), {} at worst; the goal is at most {}. Suspect frames (P above "
        "the threshold, alarm or not: what the recovery reacts to): {} on average, {} at "
        "worst.\n",
        pct(ba["false_alarm_rate"].get<double>()), pct(ba["pooled_false_alarm_rate"].get<double>()),
        pct(ba["worst_false_alarm_rate"].get<double>()), pct(ba["goal"].get<double>()),
        pct(ba["suspect_rate"].get<double>()), pct(ba["worst_suspect_rate"].get<double>()));
  }
  return s;
}

}  // namespace jezero::trainer
