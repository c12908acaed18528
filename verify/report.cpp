#include "verify/report.hpp"

#include <fmt/format.h>

#include <map>

#include "common/stats.hpp"

namespace jezero::verify {
namespace {

struct Group {
  std::vector<const EpisodeResult*> flights;
  StepTally steps;
};

double rate(std::int64_t n, std::int64_t d) { return d > 0 ? static_cast<double>(n) / d : 1.0; }

nlohmann::json landing_json(const Group& g) {
  std::vector<double> err, speed, fuel, err_ok, speed_ok, fuel_ok;
  std::map<std::string, int> outcomes;
  int landed = 0;
  for (const EpisodeResult* r : g.flights) {
    err.push_back(r->touchdown_error_m);
    speed.push_back(r->touchdown_speed_mps);
    fuel.push_back(r->fuel_kg);
    ++outcomes[r->outcome];
    if (r->landed) {
      ++landed;
      err_ok.push_back(r->touchdown_error_m);
      speed_ok.push_back(r->touchdown_speed_mps);
      fuel_ok.push_back(r->fuel_kg);
    }
  }
  const auto n = static_cast<std::int64_t>(g.flights.size());
  return {{"flights", n},
          {"landed", landed},
          {"success_rate", n > 0 ? static_cast<double>(landed) / static_cast<double>(n) : 0.0},
          {"outcomes", outcomes},
          {"all",
           {{"touchdown_error_m", to_json(summarize(err))},
            {"touchdown_speed_mps", to_json(summarize(speed))},
            {"fuel_used_kg", to_json(summarize(fuel))}}},
          {"landed_only",
           {{"touchdown_error_m", to_json(summarize(err_ok))},
            {"touchdown_speed_mps", to_json(summarize(speed_ok))},
            {"fuel_used_kg", to_json(summarize(fuel_ok))}}}};
}

nlohmann::json steps_json(const StepTally& t, double bound_n) {
  const double axis_steps = 3.0 * static_cast<double>(t.steps);
  double max_n = 0;
  for (double m : t.thrust_error_max_n) max_n = std::max(max_n, m);
  return {{"steps", t.steps},
          {"thrust_error_max_n", max_n},
          {"thrust_error_max_n_per_axis", t.thrust_error_max_n},
          {"thrust_error_mean_n", t.steps > 0 ? t.thrust_error_sum_n / axis_steps : 0.0},
          {"thrust_error_bound_n", bound_n},
          {"steps_over_bound", t.steps_over_bound},
          {"agent_mismatches", t.agent_mismatches},
          {"detector_steps", t.detector_steps},
          {"detector_agreement", rate(t.detector_agree, t.detector_steps)},
          {"float_attack_flags", t.float_flags},
          {"fixed_attack_flags", t.fixed_flags},
          {"float_flag_rate", rate(t.float_flags, t.detector_steps)},
          {"fixed_flag_rate", rate(t.fixed_flags, t.detector_steps)},
          {"p_attack_error_max", t.p_attack_error_max}};
}

std::string num(double v) { return fmt::format("{:.4g}", v); }
std::string pct(double v) { return fmt::format("{:.2f} %", 100.0 * v); }

std::string landing_row(const std::string& name, const nlohmann::json& j) {
  const auto& a = j["all"];
  return fmt::format("| {} | {} | {}/{} ({}) | {} / {} | {} / {} | {} |\n", name,
                     j["flights"].get<int>(), j["landed"].get<int>(), j["flights"].get<int>(),
                     pct(j["success_rate"].get<double>()),
                     num(a["touchdown_error_m"]["mean"].get<double>()),
                     num(a["touchdown_error_m"]["p95"].get<double>()),
                     num(a["touchdown_speed_mps"]["mean"].get<double>()),
                     num(a["touchdown_speed_mps"]["p95"].get<double>()),
                     num(a["fuel_used_kg"]["mean"].get<double>()));
}

std::string steps_row(const std::string& name, const nlohmann::json& j) {
  return fmt::format(
      "| {} | {} | {} | {} | {} | {} | {} | {} / {} | {} |\n", name, j["steps"].get<std::int64_t>(),
      num(j["thrust_error_max_n"].get<double>()), num(j["thrust_error_mean_n"].get<double>()),
      j["steps_over_bound"].get<std::int64_t>(), j["agent_mismatches"].get<std::int64_t>(),
      pct(j["detector_agreement"].get<double>()), j["float_attack_flags"].get<std::int64_t>(),
      j["fixed_attack_flags"].get<std::int64_t>(), num(j["p_attack_error_max"].get<double>()));
}

}  // namespace

bool VerifyReport::passed() const {
  for (const auto& c : criteria)
    if (!c.passed) return false;
  return true;
}

std::vector<std::string> VerifyReport::failures() const {
  std::vector<std::string> f;
  for (const auto& c : criteria)
    if (!c.passed) f.push_back(c.name);
  return f;
}

VerifyReport make_report(const ReportContext& ctx, const std::vector<EpisodeResult>& results,
                         const Criteria& cr) {
  std::map<std::string, Group> landing;  // "float clean", ...
  Group clean_steps, attacked_steps, all_steps;
  for (const EpisodeResult& r : results) {
    const bool attacked = r.attack.active();
    landing[to_string(r.pilot) + (attacked ? "_attacked" : "_clean")].flights.push_back(&r);
    (attacked ? attacked_steps : clean_steps).steps.add(r.tally);
    all_steps.steps.add(r.tally);
  }
  const char* groups[] = {"float_clean", "fixed_clean", "float_attacked", "fixed_attacked"};
  nlohmann::json land;
  for (const char* g : groups) land[g] = landing_json(landing[g]);
  const nlohmann::json steps{{"clean", steps_json(clean_steps.steps, cr.thrust_error_max_n)},
                             {"attacked", steps_json(attacked_steps.steps, cr.thrust_error_max_n)},
                             {"all", steps_json(all_steps.steps, cr.thrust_error_max_n)}};

  VerifyReport rep;
  // Both pilots fly each clean initial state; a closed loop that lands 80-90 %
  // of its descents turns rounding-sized action differences into different
  // touchdowns, so single seeds disagree both ways (docs/verify.md). "Not
  // lower" is therefore a paired test on the seeds where exactly one landed.
  // seed -> (float landed, fixed landed); -1 until that pilot has flown it
  std::map<std::uint64_t, std::pair<int, int>> pairs;
  for (const EpisodeResult& r : results) {
    if (r.attack.active()) continue;
    auto& p = pairs.try_emplace(r.seed, -1, -1).first->second;
    (r.pilot == Pilot::kFloat ? p.first : p.second) = r.landed ? 1 : 0;
  }
  int float_only = 0, fixed_only = 0, paired = 0;
  for (const auto& [seed, p] : pairs) {
    if (p.first < 0 || p.second < 0) continue;
    ++paired;
    float_only += p.first == 1 && p.second == 0 ? 1 : 0;
    fixed_only += p.first == 0 && p.second == 1 ? 1 : 0;
  }
  const double p_lower = sign_test_p(float_only, fixed_only);
  rep.criteria.push_back(
      {"fixed_success_not_lower",
       fmt::format("fixed-point pilot lands as often as the float one (clean: {} / {} against {} "
                   "/ {}): of {} paired seeds {} landed by the float pilot only, {} by the "
                   "fixed-point one only; one-sided exact sign test p, fails below the limit",
                   land["fixed_clean"]["landed"].get<std::int64_t>(),
                   land["fixed_clean"]["flights"].get<std::int64_t>(),
                   land["float_clean"]["landed"].get<std::int64_t>(),
                   land["float_clean"]["flights"].get<std::int64_t>(), paired, float_only,
                   fixed_only),
       p_lower, cr.success_test_alpha, p_lower >= cr.success_test_alpha});
  const double agree_clean = steps["clean"]["detector_agreement"].get<double>();
  rep.criteria.push_back({"detector_agreement_clean",
                          "monitor_step and the float detector decide alike on clean steps",
                          agree_clean, cr.detector_agreement_min,
                          agree_clean >= cr.detector_agreement_min});
  if (attacked_steps.steps.detector_steps > 0) {
    const double agree_att = steps["attacked"]["detector_agreement"].get<double>();
    rep.criteria.push_back({"detector_agreement_attacked",
                            "monitor_step and the float detector decide alike on attacked steps",
                            agree_att, cr.detector_agreement_min,
                            agree_att >= cr.detector_agreement_min});
  }
  const double emax = steps["all"]["thrust_error_max_n"].get<double>();
  const double emean = steps["all"]["thrust_error_mean_n"].get<double>();
  rep.criteria.push_back({"thrust_error_max",
                          "largest |fixed - float| thrust, any axis, any step (N) within the "
                          "generator's bound",
                          emax, cr.thrust_error_max_n, emax <= cr.thrust_error_max_n});
  rep.criteria.push_back({"thrust_error_mean",
                          "mean |fixed - float| thrust over axes and steps (N) within the "
                          "generator's bound",
                          emean, cr.thrust_error_mean_n, emean <= cr.thrust_error_mean_n});

  nlohmann::json crit = nlohmann::json::array();
  for (const auto& c : rep.criteria)
    crit.push_back({{"name", c.name},
                    {"what", c.what},
                    {"value", c.value},
                    {"limit", c.limit},
                    {"passed", c.passed}});
  nlohmann::json flights = nlohmann::json::array();
  for (const auto& r : results) flights.push_back(r.to_json());
  rep.json = {{"format", "jezero-verify-report"},
              {"format_version", 1},
              {"bundle", ctx.bundle},
              {"bundle_sha256", ctx.bundle_sha256},
              {"scenario_sha256", ctx.scenario_sha256},
              {"flight_library", ctx.build},
              {"codegen_errors", ctx.codegen_errors},
              {"plan", ctx.plan.to_json()},
              {"attack_note", ctx.plan.attack == AttackKind::kSignNoise
                                  ? "random sign noise of eps clipped to [0, 255] (no gradient)"
                              : ctx.plan.attack == AttackKind::kFgsm
                                  ? "FGSM on the float actor of the band (white box), "
                                    "rounded to uint8"
                                  : to_string(ctx.plan.attack)},
              {"passed", rep.passed()},
              {"criteria", crit},
              {"landing", land},
              {"success_test",
               {{"paired_seeds", paired},
                {"float_only", float_only},
                {"fixed_only", fixed_only},
                {"p", p_lower},
                {"alpha", cr.success_test_alpha}}},
              {"steps", steps},
              {"flights", flights}};

  std::string& m = rep.markdown;
  m += fmt::format("# Closed-loop verification: {}\n\n", ctx.bundle);
  m += fmt::format("**{}**", rep.passed() ? "PASS" : "FAIL");
  if (!rep.passed()) {
    m += ": failed";
    for (const auto& f : rep.failures()) m += " `" + f + "`";
  }
  m += "\n\n";
  m += fmt::format("Bundle sha256 `{}`, scenario sha256 `{}`.\n", ctx.bundle_sha256,
                   ctx.scenario_sha256);
  m += fmt::format(
      "{} initial states from seed {} flown by the float networks and by the generated "
      "fixed-point code; the first {} again under attack ({}, eps {} /255 in turn). "
      "Both controllers run on every step on the same frames; the pilot's action flies; the "
      "two detectors are compared on {}.\n\n",
      ctx.plan.episodes, ctx.plan.first_seed, ctx.plan.attacked_episodes,
      rep.json["attack_note"].get<std::string>(), nlohmann::json(ctx.plan.eps_255).dump(),
      ctx.plan.detector_every <= 1 ? std::string("every step")
                                   : fmt::format("steps 0, {}, {}, ...", ctx.plan.detector_every,
                                                 2 * ctx.plan.detector_every));
  m += "## Pass criteria\n\n| criterion | value | limit | result |\n|---|---|---|---|\n";
  for (const auto& c : rep.criteria)
    m += fmt::format("| {} (`{}`) | {} | {} | {} |\n", c.what, c.name, num(c.value), num(c.limit),
                     c.passed ? "pass" : "**FAIL**");
  m += "\n## Landings\n\n| pilot | flights | landed | touchdown error m (mean / p95) | "
       "touchdown speed m/s (mean / p95) | fuel kg (mean) |\n|---|---|---|---|---|---|\n";
  for (const char* g : groups) m += landing_row(g, land[g]);
  m += "\n## Per step, fixed against float on the same frames\n\n"
       "| steps | count | max thrust err (N) | mean thrust err (N) | steps over bound | agent "
       "mismatches | detector agreement | attack flags float / fixed | max P(attack) err |\n"
       "|---|---|---|---|---|---|---|---|---|\n";
  for (const char* g : {"clean", "attacked", "all"}) m += steps_row(g, steps[g]);
  m += fmt::format("\nThrust-error bound stated by the generator: {} N any axis, {} N mean.\n",
                   num(cr.thrust_error_max_n), num(cr.thrust_error_mean_n));
  if (ctx.codegen_errors.contains("agents")) {
    m += "\n## The generator's own figures (calibration frames, codegen report)\n\n"
         "| agent | frames | max thrust err (N) | mean thrust err (N) | max P(attack) err |\n"
         "|---|---|---|---|---|\n";
    for (const auto& a : ctx.codegen_errors["agents"])
      m += fmt::format("| {} | {} | {} | {} | {} |\n", a["agent"].get<int>(),
                       a["frames"].get<int>(), num(a["thrust_error_max_n"].get<double>()),
                       num(a["thrust_error_mean_n"].get<double>()),
                       num(a["p_attack_error_max"].get<double>()));
  }
  return rep;
}

}  // namespace jezero::verify
