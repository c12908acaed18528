#include "verify/verify.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <chrono>

#include "codegen/report.hpp"
#include "common/atomic_file.hpp"
#include "common/sha256.hpp"
#include "nn/bundle.hpp"
#include "sim/terrain.hpp"
#include "trainer/bundle_scenario.hpp"

namespace jezero::verify {

VerifyOutcome verify_library(const VerifyOptions& o, const FlightBuild& build,
                             const MpiWorld& world) {
  const sim::Scenario sc = sim::load_scenario(o.scenario);
  const nn::Bundle bundle = nn::read_bundle(o.bundle);
  if (!bundle.scenario_sha256.empty() && bundle.scenario_sha256 != sc.sha256 && world.root())
    spdlog::warn("{} was trained on scenario sha256 {}, verifying it on {} ({})", o.bundle.string(),
                 bundle.scenario_sha256.substr(0, 12), o.scenario.string(),
                 sc.sha256.substr(0, 12));
  trainer::check_frame_gaps(bundle, o.bundle.string(), sc);
  CampaignPlan plan = o.plan;
  if (plan.eps_255.empty()) plan.eps_255 = sc.detector.eps_255;
  const std::vector<PlannedRun> runs = plan_runs(plan);

  const FlightLibrary lib(build.library);
  auto terrain = std::make_shared<const sim::Terrain>(sim::Terrain::from_scenario(sc));
  LoopSettings ls;
  ls.thrust_error_bound_n = codegen::kMaxThrustErrorN;
  ls.detector_every = plan.detector_every;
  ClosedLoop loop(sc, terrain, bundle, o.bundle.string(), lib, ls);

  // Finished flights are kept per (flight library, plan): a different bundle
  // or plan never resumes from them.
  const std::string campaign_key =
      sha256_hex(build.key.dump() + plan.to_json().dump() + sc.sha256).substr(0, 16);
  const std::filesystem::path resume_dir =
      o.resume ? o.out / "flights" / campaign_key : std::filesystem::path();
  const auto t0 = std::chrono::steady_clock::now();
  const std::vector<EpisodeResult> results = run_campaign(runs, loop, world, resume_dir);
  VerifyOutcome out;
  out.flights_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!world.root()) return out;

  ReportContext ctx;
  ctx.bundle = o.bundle.string();
  ctx.bundle_sha256 = build.bundle_sha256;
  ctx.scenario_sha256 = sc.sha256;
  ctx.build = build.key;
  ctx.codegen_errors = build.codegen_errors;
  ctx.plan = plan;
  Criteria cr;
  cr.detector_agreement_min = o.detector_agreement_min;
  cr.thrust_error_max_n = codegen::kMaxThrustErrorN;
  cr.thrust_error_mean_n = codegen::kMeanThrustErrorN;
  VerifyReport rep = make_report(ctx, results, cr);
  // Run facts stay out of the JSON, which must not depend on how it was run.
  rep.markdown += fmt::format(
      "\n## Run\n\n{} flights on {} rank{} in {:.1f} s; flight library `{}` ({}).\n"
      "Reproduce: `{}jezero verify {} --episodes {} --attacked-episodes {} --seed {} "
      "--detector-every {}`.\n",
      results.size(), world.size(), world.size() == 1 ? "" : "s", out.flights_s,
      build.library.string(),
      build.from_cache ? "from the cache"
                       : fmt::format("built: codegen {:.1f} s, compile {:.1f} s", build.codegen_s,
                                     build.compile_s),
      world.size() > 1 ? fmt::format("mpirun -n {} ", world.size()) : "", o.bundle.string(),
      plan.episodes, plan.attacked_episodes, plan.first_seed, plan.detector_every);
  std::filesystem::create_directories(o.out);
  out.report_md = o.out / "report.md";
  out.report_json = o.out / "report.json";
  write_file_atomic(out.report_json, rep.json.dump(2) + "\n");
  write_file_atomic(out.report_md, rep.markdown);
  out.passed = rep.passed();
  out.failures = rep.failures();
  for (const auto& c : rep.criteria)
    spdlog::info("{} {}: {:.6g} (limit {:.6g})", c.passed ? "pass" : "FAIL", c.name, c.value,
                 c.limit);
  spdlog::info("wrote {} and {}", out.report_md.string(), out.report_json.string());
  return out;
}

VerifyOutcome run_verify(VerifyOptions o, const MpiWorld& world) {
  const sim::Scenario sc = sim::load_scenario(o.scenario);
  // Rank 0 builds (or finds) the library; the others then find it cached.
  bool ok = true;
  FlightBuild build;
  if (world.root()) {
    try {
      build = prepare_flight_build(o.bundle, sc, o.scenario.string(), o.calibration, o.compile,
                                   o.cache, o.rebuild);
    } catch (...) {
      ok = false;
      if (!world.all(ok)) throw;
    }
  }
  if (!world.all(ok)) throw std::runtime_error("rank 0 could not build the flight library");
  if (!world.root())
    build = prepare_flight_build(o.bundle, sc, o.scenario.string(), o.calibration, o.compile,
                                 o.cache, false);
  return verify_library(o, build, world);
}

}  // namespace jezero::verify
