// The WCET timing program (host side): the flight executive of
// target/executive.hpp with one bundle's generated code, replaying recorded
// activation inputs. Built at run time by `jezero wcet` (template project
// target/host/harness) and run once per measurement condition:
//   --task gnc|monitor   each task alone, back to back, on its own core
//   --task pair          both rate groups at once (core 0 and core 1), at
//                        --period-us, phase-shifted by half a period
//   --cache warm|cold    cold: CacheFlusher before every activation
//   --repeat R           passes over the inputs (in the file's order)
// Writes one JSON file: what the OS granted, and every activation's time (ns).
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "realtime.hpp"
#include "target/executive.hpp"
#include "target/host/inputs_file.hpp"

namespace {

namespace gen = jezero::generated;
using jezero::target::GncCommand;
using jezero::wcet::Granted;
using Clock = std::chrono::steady_clock;

struct Options {
  std::string inputs, out, task = "gnc", cache = "warm";
  int repeat = 1, core_gnc = 0, core_monitor = 1, priority = 80, period_us = 2000;
  bool realtime = true;
};

Options parse(int argc, char** argv) {
  Options o;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string k = argv[i], v = argv[i + 1];
    if (k == "--inputs")
      o.inputs = v;
    else if (k == "--out")
      o.out = v;
    else if (k == "--task")
      o.task = v;
    else if (k == "--cache")
      o.cache = v;
    else if (k == "--repeat")
      o.repeat = std::stoi(v);
    else if (k == "--core-gnc")
      o.core_gnc = std::stoi(v);
    else if (k == "--core-monitor")
      o.core_monitor = std::stoi(v);
    else if (k == "--priority")
      o.priority = std::stoi(v);
    else if (k == "--period-us")
      o.period_us = std::stoi(v);
    else if (k == "--realtime")
      o.realtime = v != "0";
    else
      throw std::runtime_error("unknown option " + k);
  }
  if (o.inputs.empty() || o.out.empty())
    throw std::runtime_error("--inputs and --out are required");
  if (o.task != "gnc" && o.task != "monitor" && o.task != "pair")
    throw std::runtime_error("--task gnc|monitor|pair");
  if (o.cache != "warm" && o.cache != "cold") throw std::runtime_error("--cache warm|cold");
  return o;
}

// The executive, defined statically as on the target.
jezero::target::Links g_links;
jezero::target::GncTask g_gnc(g_links);
jezero::target::MonitorTask g_monitor(g_links);

nlohmann::json granted_json(const Granted& g) { return {{"ok", g.ok}, {"detail", g.detail}}; }

// Pins, raises and reports; called on each measuring thread.
nlohmann::json enter_realtime(const Options& o, int core) {
  nlohmann::json j;
  j["pin"] = granted_json(jezero::wcet::pin_to_core(core));
  j["fifo"] = o.realtime ? granted_json(jezero::wcet::set_fifo(o.priority))
                         : nlohmann::json{{"ok", false}, {"detail", "not requested"}};
  return j;
}

void load_pair(const jezero::wcet::InputRecord& r) {
  std::memcpy(g_gnc.camera_frame(), r.frame_t.data(), gen::kFrameBytes);
  std::memcpy(g_gnc.previous_frame(), r.frame_prev.data(), gen::kFrameBytes);
}

// The kernel's real-time throttling budget, for the report.
std::string rt_budget() {
  auto read = [](const char* path) {
    std::ifstream f(path);
    std::string v;
    f >> v;
    return v.empty() ? std::string("?") : v;
  };
  return read("/proc/sys/kernel/sched_rt_runtime_us") + " us per " +
         read("/proc/sys/kernel/sched_rt_period_us") + " us";
}

std::int64_t ns_since(Clock::time_point t0) {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now() - t0).count();
}

}  // namespace

int main(int argc, char** argv) try {
  const Options o = parse(argc, argv);
  const auto inputs = jezero::wcet::read_inputs(o.inputs, gen::kFrameBytes);
  if (inputs.empty()) throw std::runtime_error("no inputs");
  nlohmann::json out;
  out["task"] = o.task;
  out["cache"] = o.cache;
  out["repeat"] = o.repeat;
  out["inputs"] = inputs.size();
  out["rt_budget"] = rt_budget();
  out["mlock"] = o.realtime ? granted_json(jezero::wcet::lock_memory())
                            : nlohmann::json{{"ok", false}, {"detail", "not requested"}};
  jezero::wcet::CacheFlusher flusher;
  out["flush"] = flusher.method();
  const bool cold = o.cache == "cold";
  g_gnc.hold_frames(true);  // recorded pairs: both buffers as loaded
  const std::size_t n = inputs.size() * static_cast<std::size_t>(o.repeat);
  std::vector<std::int64_t> gnc_ns, mon_ns;
  std::vector<int> agents;
  gnc_ns.reserve(n);
  mon_ns.reserve(n);
  agents.reserve(n);

  if (o.task == "gnc" || o.task == "monitor") {
    // The other task's half of the hand-over is played by this thread,
    // outside the timed region.
    const bool gnc = o.task == "gnc";
    out["threads"] = {enter_realtime(o, gnc ? o.core_gnc : o.core_monitor)};
    GncCommand cmd;
    // The monitor's inputs: the GNC task's messages on every record, made
    // first so that only the monitor runs on its core while it is timed.
    std::vector<jezero::target::FeaturesMessage> messages;
    if (!gnc) {
      for (const auto& r : inputs) {
        load_pair(r);
        g_gnc.activate(r.altitude_cm, cmd);
        if (!g_links.features.take()) throw std::runtime_error("GNC task published nothing");
        messages.push_back(g_links.features.front());
      }
    }
    for (std::size_t i = 0; i < n; ++i) {
      // Idle as long as the last iteration was busy: a SCHED_FIFO thread
      // busy for more than sched_rt_runtime_us per sched_rt_period_us (95 %
      // by default) is throttled by the kernel for the rest of the period,
      // which would show as ~50 ms outliers that flight never sees.
      const auto busy_from = Clock::now();
      const auto& r = inputs[i % inputs.size()];
      if (gnc) {
        load_pair(r);
        if (cold) flusher.flush();
        const auto t0 = Clock::now();
        g_gnc.activate(r.altitude_cm, cmd);
        gnc_ns.push_back(ns_since(t0));
        agents.push_back(cmd.agent);
      } else {
        g_links.features.back() = messages[i % messages.size()];
        g_links.features.publish();
        if (cold) flusher.flush();
        const auto t0 = Clock::now();
        const bool judged = g_monitor.activate();
        mon_ns.push_back(ns_since(t0));
        if (!judged) throw std::runtime_error("monitor found no features to judge");
        agents.push_back(messages[i % messages.size()].agent);
      }
      std::this_thread::sleep_for(Clock::now() - busy_from);
    }
  } else {
    // Both rate groups at once: each thread activates its task at its own
    // phase of the period; the monitor runs half a period after the GNC.
    const auto period = std::chrono::microseconds(o.period_us);
    const auto start = Clock::now() + std::chrono::milliseconds(50);
    nlohmann::json th[2];
    std::atomic<bool> failed{false};
    std::thread gnc_thread([&] {
      th[0] = enter_realtime(o, o.core_gnc);
      GncCommand cmd;
      std::uint32_t stale = 0;
      for (std::size_t i = 0; i < n; ++i) {
        std::this_thread::sleep_until(start + i * period);
        load_pair(inputs[i % inputs.size()]);
        if (cold) flusher.flush();
        const auto t0 = Clock::now();
        g_gnc.activate(inputs[i % inputs.size()].altitude_cm, cmd);
        gnc_ns.push_back(ns_since(t0));
        agents.push_back(cmd.agent);
        if (i > 0 && (!cmd.decision_valid || cmd.decision_age != 1)) ++stale;
      }
      th[0]["stale_decisions"] = stale;
    });
    std::thread mon_thread([&] {
      th[1] = enter_realtime(o, o.core_monitor);
      for (std::size_t i = 0; i < n; ++i) {
        std::this_thread::sleep_until(start + i * period + period / 2);
        const auto t0 = Clock::now();
        if (g_monitor.activate()) mon_ns.push_back(ns_since(t0));
      }
      if (g_monitor.judged() == 0) failed = true;
    });
    gnc_thread.join();
    mon_thread.join();
    out["threads"] = {th[0], th[1]};
    out["monitor"] = {{"judged", g_monitor.judged()},
                      {"idle", g_monitor.idle()},
                      {"skipped", g_monitor.skipped()}};
    out["period_us"] = o.period_us;
    if (failed) throw std::runtime_error("the monitor judged nothing");
  }
  out["gnc_ns"] = gnc_ns;
  out["monitor_ns"] = mon_ns;
  out["agents"] = agents;
  const std::string tmp = o.out + ".tmp";
  {
    std::ofstream f(tmp);
    f << out.dump() << "\n";
    if (!f) throw std::runtime_error("cannot write " + tmp);
  }
  if (std::rename(tmp.c_str(), o.out.c_str()) != 0)
    throw std::runtime_error("cannot rename to " + o.out);
  return 0;
} catch (const std::exception& e) {
  std::fprintf(stderr, "jezero_wcet_timing: %s\n", e.what());
  return 1;
}
