#include "verify/pipeline.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <chrono>
#include <functional>
#include <nlohmann/json.hpp>

#include "common/atomic_file.hpp"
#include "common/sha256.hpp"
#include "nn/bundle.hpp"

namespace jezero::verify {
namespace {

enum class Status { kPass, kFail, kNotRun };

const char* to_string(Status s) {
  return s == Status::kPass ? "pass" : s == Status::kFail ? "fail" : "not run";
}

struct Step {
  std::string name;
  Status status = Status::kNotRun;
  double seconds = 0;
  std::string link;  // relative to the pipeline's folder
  std::string note;
};

// Runs one step; an exception fails it with its message, and the steps that
// need its output are then not run.
void run_step(Step& s, const std::function<void(Step&)>& body) {
  spdlog::info("pipeline: {}", s.name);
  const auto t0 = std::chrono::steady_clock::now();
  try {
    s.status = Status::kPass;
    body(s);
  } catch (const std::exception& e) {
    s.status = Status::kFail;
    s.note = e.what();
    spdlog::error("pipeline: {} failed: {}", s.name, e.what());
  }
  s.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

PipelineOutcome run_pipeline(const PipelineOptions& o) {
  const auto t0 = std::chrono::steady_clock::now();
  const sim::Scenario sc = sim::load_scenario(o.scenario);
  std::filesystem::create_directories(o.out);
  FlightBuild build;
  build.bundle_sha256 = sha256_file_hex(o.bundle / nn::kManifestFile);
  build.generated_dir = o.out / "codegen";
  build.dir = o.out / "build";
  build.library = build.dir / "flight.so";

  Step codegen_step{"codegen", Status::kNotRun, 0, "codegen/report.md", ""};
  run_step(codegen_step, [&](Step& s) {
    const codegen::Generated g =
        generate_into(o.bundle, sc, o.scenario.string(), o.calibration, build.generated_dir);
    build.codegen_errors = errors_json(g.errors);
    double worst = 0;
    for (const auto& a : g.errors.agents) worst = std::max(worst, a.thrust_max_n);
    s.note = fmt::format(
        "{} files; max thrust error on the calibration frames {:.3g} N (bound "
        "{} N), GNC arena {} B, monitor arena {} B",
        g.emitted.files.size(), worst, codegen::kMaxThrustErrorN, 2 * g.emitted.gnc.words,
        2 * g.emitted.monitor.words);
    for (const std::string& over : codegen::over_bounds(g.errors))
      s.note += "; over its bound: " + over;
  });

  Step build_step{"build", Status::kNotRun, 0, "build/obj", ""};
  if (codegen_step.status == Status::kPass)
    run_step(build_step, [&](Step& s) {
      std::filesystem::create_directories(build.dir);
      compile_flight_library(build.generated_dir, build.library, o.compile);
      const auto flags = flight_compile_flags(o.compile);
      std::string f;
      for (const auto& x : flags) f += (f.empty() ? "" : " ") + x;
      s.note = fmt::format("host compiler {}, {}",
                           o.compile.compiler.empty() ? JEZERO_HOST_CXX : o.compile.compiler, f);
      build.key = {{"bundle_sha256", build.bundle_sha256},
                   {"origin", "jezero pipeline"},
                   {"compiler", o.compile.compiler.empty() ? JEZERO_HOST_CXX : o.compile.compiler},
                   {"flags", flags}};
    });

  Step verify_step{"verify", Status::kNotRun, 0, "verify/report.md", ""};
  if (build_step.status == Status::kPass)
    run_step(verify_step, [&](Step& s) {
      VerifyOptions vo;
      vo.bundle = o.bundle;
      vo.scenario = o.scenario;
      vo.out = o.out / "verify";
      vo.resume = false;
      vo.plan = o.plan;
      const MpiWorld single;  // the pipeline runs in one process
      const VerifyOutcome v = verify_library(vo, build, single);
      s.status = v.passed ? Status::kPass : Status::kFail;
      std::string f;
      for (const auto& x : v.failures) f += (f.empty() ? "" : ", ") + x;
      s.note = v.passed ? "every criterion met" : "failed: " + f;
    });

  Step wcet_step{"wcet", Status::kNotRun, 0, "wcet/report.md", "not run: wcet not available"};
  if (!o.wcet)
    wcet_step.link.clear();
  else if (codegen_step.status == Status::kPass)
    run_step(wcet_step, [&](Step& s) { s.note = o.wcet(build.generated_dir, o.out / "wcet"); });

  std::vector<Step> steps{codegen_step, build_step, verify_step, wcet_step};
  bool passed = true;
  for (const auto& s : steps) passed = passed && s.status != Status::kFail;
  const double total_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  nlohmann::json j{{"format", "jezero-pipeline-index"},
                   {"bundle", o.bundle.string()},
                   {"bundle_sha256", build.bundle_sha256},
                   {"scenario_sha256", sc.sha256},
                   {"passed", passed},
                   {"seconds", total_s},
                   {"steps", nlohmann::json::array()}};
  std::string m = fmt::format(
      "# Pipeline: {}\n\n**{}** in {:.0f} s. Bundle sha256 `{}`, "
      "scenario sha256 `{}`.\n\n| step | result | time (s) | report | "
      "notes |\n|---|---|---|---|---|\n",
      o.bundle.string(), passed ? "PASS" : "FAIL", total_s, build.bundle_sha256, sc.sha256);
  for (const auto& s : steps) {
    j["steps"].push_back({{"name", s.name},
                          {"status", to_string(s.status)},
                          {"seconds", s.seconds},
                          {"report", s.link},
                          {"note", s.note}});
    m += fmt::format("| {} | {} | {:.1f} | {} | {} |\n", s.name,
                     s.status == Status::kFail ? "**fail**" : to_string(s.status), s.seconds,
                     s.link.empty() || s.status == Status::kNotRun
                         ? std::string("-")
                         : fmt::format("[{}]({})", s.link, s.link),
                     s.note);
  }
  m += fmt::format("\nReproduce: `jezero pipeline {} --out {}`.\n", o.bundle.string(),
                   o.out.string());
  PipelineOutcome out;
  out.passed = passed;
  out.index_md = o.out / "index.md";
  out.index_json = o.out / "index.json";
  write_file_atomic(out.index_json, j.dump(2) + "\n");
  write_file_atomic(out.index_md, m);
  spdlog::info("pipeline {} in {:.0f} s: {}", passed ? "PASS" : "FAIL", total_s,
               out.index_md.string());
  return out;
}

}  // namespace jezero::verify
