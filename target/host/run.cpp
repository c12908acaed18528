// The `jezero wcet` driver: build, run, analyse (docs/wcet.md).
#include "target/host/run.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <memory>
#include <optional>
#include <regex>
#include <sstream>
#include <thread>

#include "common/atomic_file.hpp"
#include "common/progress.hpp"
#include "target/host/analysis.hpp"
#include "target/host/process.hpp"
#include "target/host/report.hpp"
#include "target/host/stack_usage.hpp"

namespace jezero::wcet {

namespace fs = std::filesystem;

std::vector<McuRecord> parse_mcu_output(const std::string& text) {
  static const std::regex line(
      R"(record (\d+) agent=(-?\d+) eps255=(\d+) gnc_milli_insns=(-?\d+) monitor_milli_insns=(-?\d+) gnc_stack_bytes=(\d+) monitor_stack_bytes=(\d+))");
  std::vector<McuRecord> out;
  std::istringstream in(text);
  std::string l;
  std::smatch m;
  while (std::getline(in, l)) {
    if (!std::regex_search(l, m, line)) continue;
    McuRecord r;
    r.record = std::stoi(m[1]);
    r.agent = std::stoi(m[2]);
    r.eps255 = std::stoi(m[3]);
    r.gnc_insns = static_cast<double>(std::stoll(m[4])) / 1000.0;
    r.monitor_insns = static_cast<double>(std::stoll(m[5])) / 1000.0;
    r.gnc_stack_bytes = std::stol(m[6]);
    r.monitor_stack_bytes = std::stol(m[7]);
    out.push_back(r);
  }
  return out;
}

SectionSizes parse_size_output(const std::string& text) {
  // "   text    data     bss     dec     hex filename" then the numbers.
  static const std::regex nums(R"(^\s*(\d+)\s+(\d+)\s+(\d+)\s+\d+\s+[0-9a-fA-F]+\s)");
  std::istringstream in(text);
  std::string l;
  std::smatch m;
  std::optional<SectionSizes> first;
  while (std::getline(in, l)) {
    if (!std::regex_search(l, m, nums)) continue;
    const SectionSizes s{std::stol(m[1]), std::stol(m[2]), std::stol(m[3])};
    if (l.find("(TOTALS)") != std::string::npos) return s;  // size -t over an archive
    if (!first) first = s;
  }
  if (first) return *first;
  throw std::runtime_error("unexpected output of size:\n" + text);
}

std::string mcu_inputs_header(const std::vector<InputRecord>& recs, int frame_bytes) {
  if (recs.empty()) throw std::invalid_argument("no Cortex-M records");
  std::string s =
      "// Written by jezero wcet: the activation inputs of the Cortex-M images.\n"
      "#pragma once\n#include <cstdint>\n\n";
  const std::string n = std::to_string(recs.size());
  s += "inline constexpr int kMcuRecords = " + n + ";\n";
  s += "inline constexpr std::int32_t kMcuAltitudeCm[" + n + "] = {";
  for (const auto& r : recs) s += std::to_string(r.altitude_cm) + ", ";
  s += "};\ninline constexpr std::uint32_t kMcuEps255[" + n + "] = {";
  for (const auto& r : recs) s += std::to_string(r.eps_255) + ", ";
  s += "};\ninline constexpr std::uint8_t kMcuFrames[" + n + "][2][" + std::to_string(frame_bytes) +
       "] = {\n";
  for (const auto& r : recs) {
    if (static_cast<int>(r.frame_t.size()) != frame_bytes ||
        static_cast<int>(r.frame_prev.size()) != frame_bytes)
      throw std::invalid_argument("Cortex-M record with the wrong frame size");
    s += "{{";
    for (auto b : r.frame_t) s += std::to_string(b) + ",";
    s += "},\n{";
    for (auto b : r.frame_prev) s += std::to_string(b) + ",";
    s += "}},\n";
  }
  s += "};\n";
  return s;
}

namespace {

nlohmann::json read_json(const fs::path& p) {
  std::ifstream f(p);
  if (!f) throw std::runtime_error("cannot read " + p.string());
  return nlohmann::json::parse(f);
}

void build_project(const WcetOptions& o, const fs::path& dir, const std::vector<std::string>& defs,
                   const std::string& what) {
  std::vector<std::string> cfg = {"cmake",
                                  "-S",
                                  (o.root / "target/host/harness").string(),
                                  "-B",
                                  dir.string(),
                                  "-G",
                                  "Ninja",
                                  "-DJEZERO_ROOT=" + o.root.string(),
                                  "-DJEZERO_GENERATED_DIR=" + o.generated_dir.string()};
  cfg.insert(cfg.end(), defs.begin(), defs.end());
  run_checked(cfg, "configuring the " + what + " harness");
  run_checked(
      {"nice", "-n", "10", "cmake", "--build", dir.string(), "-j", std::to_string(o.build_jobs)},
      "building the " + what + " harness");
}

std::vector<std::string> read_run_file(const fs::path& p) {
  std::ifstream f(p);
  if (!f) throw std::runtime_error("missing " + p.string());
  std::vector<std::string> cmd;
  for (std::string l; std::getline(f, l);)
    if (!l.empty()) cmd.push_back(l);
  return cmd;
}

std::vector<double> to_us(const nlohmann::json& ns) {
  std::vector<double> out;
  for (const auto& v : ns) out.push_back(v.get<double>() / 1000.0);
  return out;
}

struct Condition {
  std::string task, cache;
  bool corunner = false;
  std::string name() const { return cache + (corunner ? ", co-runner" : ", alone"); }
};

}  // namespace

nlohmann::json measure_mcu(const WcetOptions& o, const McuTarget& t) {
  const int frame_bytes = static_cast<int>(o.mcu_inputs.at(0).frame_t.size());
  const fs::path work = fs::absolute(o.out_dir / "work");
  const fs::path inc = work / "mcu-inputs";
  fs::create_directories(inc);
  write_file_atomic(inc / "mcu_inputs.hpp", mcu_inputs_header(o.mcu_inputs, frame_bytes));
  const fs::path dir = work / t.name;
  spdlog::info("building and running the {} image", t.name);
  build_project(o, dir,
                {"-DCMAKE_TOOLCHAIN_FILE=" +
                     (o.root / "cmake/toolchains" / (t.toolchain + ".cmake")).string(),
                 "-DJEZERO_MCU_INPUTS_DIR=" + inc.string()},
                t.name);
  const fs::path elf = dir / "wcet_mcu.elf";
  std::vector<std::string> cmd = {"timeout", "900"};
  for (auto& a : read_run_file(dir / "wcet_mcu.run")) cmd.push_back(a);
  const std::string outp = run_checked(cmd, t.name + " run");
  const auto recs = parse_mcu_output(outp);
  static const std::regex exec_bytes(R"(executive_static_bytes=(\d+))");
  std::smatch em;
  const long executive_bytes = std::regex_search(outp, em, exec_bytes) ? std::stol(em[1]) : -1;
  if (recs.size() != o.mcu_inputs.size()) throw std::runtime_error(t.name + " printed:\n" + outp);
  const SectionSizes sz =
      parse_size_output(run_checked({"arm-none-eabi-size", elf.string()}, "size"));
  const SectionSizes flight = parse_size_output(run_checked(
      {"arm-none-eabi-size", "-t", (dir / "libjezero_wcet_flight.a").string()}, "size"));
  const CallGraph g = read_callgraphs(dir);
  nlohmann::json rj = nlohmann::json::array();
  for (const auto& r : recs)
    rj.push_back({{"agent", r.agent},
                  {"eps255", r.eps255},
                  {"gnc_instructions", r.gnc_insns},
                  {"monitor_instructions", r.monitor_insns},
                  {"gnc_stack_painted_bytes", r.gnc_stack_bytes},
                  {"monitor_stack_painted_bytes", r.monitor_stack_bytes}});
  return {{"target", t.name},
          {"command", join_command(read_run_file(dir / "wcet_mcu.run"))},
          {"text", sz.text},
          {"data", sz.data},
          {"bss", sz.bss},
          {"rom_bytes", sz.rom()},
          {"ram_bytes", sz.ram()},
          {"flight_code",
           {{"text", flight.text},
            {"data", flight.data},
            {"bss", flight.bss},
            {"rom_bytes", flight.rom()},
            {"ram_bytes", flight.ram()},
            {"executive_static_bytes", executive_bytes}}},
          {"records", rj},
          {"stack",
           {{"gnc", to_json(stack_bound(g, "GncTask::activate"))},
            {"monitor", to_json(stack_bound(g, "MonitorTask::activate"))}}}};
}

fs::path build_host_harness(const WcetOptions& o, bool native) {
  const fs::path dir = fs::absolute(o.out_dir / "work" / (native ? "host-native" : "host"));
  spdlog::info("building the host harness in {}", dir.string());
  std::vector<std::string> defs = {"-DCMAKE_BUILD_TYPE=Release"};
  if (native) {
    defs.emplace_back("-DJEZERO_WCET_OPT=O3");
    defs.emplace_back("-DCMAKE_CXX_FLAGS=-march=native");
  }
  build_project(o, dir, defs, native ? "native host" : "host");
  return dir;
}

// The both-rate-groups period when none is given: twice the longest
// activation the single-task runs observed, rounded up to the millisecond, at
// least 1 ms and at most the deadline (WcetOptions::pair_period_us).
double longest(const std::vector<double>& us) {
  return us.empty() ? 0.0 : *std::max_element(us.begin(), us.end());
}

int pair_period_us(const std::vector<TaskTiming>& timings, const WcetOptions& o) {
  double longest_us = 0;
  for (const auto& t : timings) longest_us = std::max(longest_us, longest(t.us));
  const double ms = std::max(1.0, std::ceil(2 * longest_us / 1000.0));
  return static_cast<int>(std::min(ms * 1000.0, o.deadline_us));
}

nlohmann::json run_wcet(const WcetOptions& o) {
  if (o.inputs.empty()) throw std::invalid_argument("no inputs to replay");
  const int frame_bytes = static_cast<int>(o.inputs.front().frame_t.size());
  const fs::path work = fs::absolute(o.out_dir / "work");
  fs::create_directories(work);
  const fs::path inputs = work / "inputs.bin";
  write_file_atomic(inputs, inputs_bytes(o.inputs, static_cast<std::uint32_t>(frame_bytes)));

  nlohmann::json report;
  report["bundle"] = o.bundle;
  report["generated_dir"] = o.generated_dir.string();
  report["inputs"] = {{"count", o.inputs.size()}, {"note", o.inputs_note}, {"repeat", o.repeat}};
  report["p_exceed_per_activation"] = o.p_exceed;
  report["deadline_us"] = o.deadline_us;
  nlohmann::json warnings = nlohmann::json::array();
  auto warn = [&](const std::string& w) {
    spdlog::warn("{}", w);
    warnings.push_back(w);
  };

  // Host harness.
  const std::string timing = (build_host_harness(o) / "wcet_timing").string();

  std::vector<Condition> conds;
  for (const char* task : {"gnc", "monitor"})
    for (const char* cache : {"warm", "cold"})
      for (bool co : {false, true})
        if (!co || o.corunner) conds.push_back({task, cache, co});
  const bool have_stress = on_path("stress-ng");
  if (o.corunner && !have_stress)
    warn(
        "stress-ng not found (scripts/bootstrap installs it): the co-runner conditions are "
        "skipped");

  nlohmann::json tasks = nlohmann::json::array();
  nlohmann::json grants = nlohmann::json::array();
  std::vector<TaskTiming> timings;
  Progress progress("wcet conditions", static_cast<std::int64_t>(conds.size()) + (o.pair ? 1 : 0),
                    "runs");
  int done = 0;
  auto common_args = [&](const std::string& out) {
    return std::vector<std::string>{timing,
                                    "--inputs",
                                    inputs.string(),
                                    "--out",
                                    out,
                                    "--repeat",
                                    std::to_string(o.repeat),
                                    "--core-gnc",
                                    std::to_string(o.core_gnc),
                                    "--core-monitor",
                                    std::to_string(o.core_monitor),
                                    "--priority",
                                    std::to_string(o.priority),
                                    "--realtime",
                                    o.realtime ? "1" : "0"};
  };
  auto note_grants = [&](const nlohmann::json& run, const std::string& what) {
    grants.push_back({{"run", what},
                      {"mlock", run["mlock"]},
                      {"threads", run["threads"]},
                      {"flush", run["flush"]},
                      {"rt_budget", run.value("rt_budget", "")}});
    if (!run["mlock"]["ok"].get<bool>())
      warn(what + ": memory NOT locked (" + run["mlock"]["detail"].get<std::string>() + ")");
    for (const auto& t : run["threads"]) {
      if (!t["pin"]["ok"].get<bool>())
        warn(what + ": NOT pinned (" + t["pin"]["detail"].get<std::string>() + ")");
      if (!t["fifo"]["ok"].get<bool>())
        warn(what + ": NOT SCHED_FIFO, ordinary time sharing (" +
             t["fifo"]["detail"].get<std::string>() + ")");
    }
  };
  std::string corunner_cmd;
  for (const auto& c : conds) {
    if (c.corunner && !have_stress) continue;
    const std::string stem = c.task + "_" + c.cache + (c.corunner ? "_corunner" : "_alone");
    const fs::path out = work / (stem + ".json");
    auto args = common_args(out.string());
    args.insert(args.end(), {"--task", c.task, "--cache", c.cache});
    {
      std::unique_ptr<CoRunner> co;
      if (c.corunner) {
        const int other = c.task == "gnc" ? o.core_monitor : o.core_gnc;
        co = std::make_unique<CoRunner>(std::vector<std::string>{
            "stress-ng", "--taskset", std::to_string(other), "--vm", "1", "--vm-bytes", "256M",
            "--cache", "1", "--timeout", "3600s", "--quiet"});
        corunner_cmd = co->command();
        std::this_thread::sleep_for(std::chrono::milliseconds(500));  // let it ramp up
      }
      run_checked(args, "timing run " + stem);
    }
    const nlohmann::json run = read_json(out);
    note_grants(run, stem);
    const std::string key = c.task == "gnc" ? "gnc_ns" : "monitor_ns";
    timings.push_back(
        analyse(c.task, c.name(), to_us(run[key]), o.block, o.p_exceed, o.deadline_us));
    progress.update(++done);
  }
  nlohmann::json pair;
  if (o.pair) {
    const int period_us = o.pair_period_us > 0 ? o.pair_period_us : pair_period_us(timings, o);
    const fs::path out = work / "pair_warm.json";
    auto args = common_args(out.string());
    args.insert(args.end(),
                {"--task", "pair", "--cache", "warm", "--period-us", std::to_string(period_us)});
    run_checked(args, "timing run of both rate groups");
    const nlohmann::json run = read_json(out);
    note_grants(run, "pair");
    pair = {{"period_us", period_us},
            {"period_auto", o.pair_period_us <= 0},
            {"monitor", run["monitor"]},
            {"stale_decisions", run["threads"][0].value("stale_decisions", 0)}};
    const std::vector<double> gnc_us = to_us(run["gnc_ns"]), monitor_us = to_us(run["monitor_ns"]);
    const double longest_us = std::max(longest(gnc_us), longest(monitor_us));
    if (2 * longest_us > period_us)
      warn(fmt::format(
          "both rate groups: an activation took {:.0f} us, more than half the {} us period: a "
          "SCHED_FIFO thread busy that long may exhaust the real-time budget and be stopped, "
          "which the times then include",
          longest_us, period_us));
    for (const auto& [task, us] :
         {std::pair<const char*, const std::vector<double>&>{"gnc", gnc_us},
          {"monitor", monitor_us}}) {
      if (us.size() >= 8)
        timings.push_back(
            analyse(task, "warm, both rate groups", us, o.block, o.p_exceed, o.deadline_us));
      else
        warn(std::string("both rate groups: too few ") + task + " activations to analyse");
    }
    progress.update(++done);
  }
  progress.finish();
  for (const auto& t : timings) tasks.push_back(to_json(t, true));
  report["host"] = {
      {"tasks", tasks}, {"grants", grants}, {"corunner", corunner_cmd}, {"pair", pair}};

  // Stack: the host build's call graph.
  nlohmann::json stack;
  {
    const CallGraph g = read_callgraphs(work / "host");
    stack["host"] = {{"gnc", to_json(stack_bound(g, "GncTask::activate"))},
                     {"monitor", to_json(stack_bound(g, "MonitorTask::activate"))}};
  }

  // Cortex-M builds: size, instruction counts, painted stack.
  nlohmann::json mcu = nlohmann::json::array();
  if (!o.mcu.empty()) {
    for (const auto& t : o.mcu) {
      if (!on_path("arm-none-eabi-g++") || !on_path("qemu-system-arm")) {
        warn("arm-none-eabi-g++ or qemu-system-arm not found (scripts/bootstrap): no " + t.name +
             " figures");
        continue;
      }
      mcu.push_back(measure_mcu(o, t));
    }
  }
  report["mcu"] = mcu;
  report["stack"] = stack;
  report["warnings"] = warnings;
  write_report(report, o.out_dir);
  return report;
}

}  // namespace jezero::wcet
