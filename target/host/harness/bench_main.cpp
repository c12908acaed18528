// Batch-1 latency of each generated network (host side of `jezero bench
// infer`): gnc_step per agent (extractor + actor head), shap_step per agent
// (DeepSHAP against the bundle's background) and detector_step, each timed
// call by call on the recorded inputs, pinned to one core. Prints JSON:
// the median and minimum ns per network and the calls timed.
//
// Each network is timed in a loop of its own, as the float peers are (their
// weights stay in the caches between calls). Interleaved, each network
// found the caches full of the others' weights: back to back on the same
// inputs at -O3 -march=native, the GNC step took 1.3-1.45 times and the
// detector up to 1.9 times its time alone. The flight pattern, cold caches
// included, is what `jezero wcet` times.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "jezero_flight.hpp"
#include "realtime.hpp"
#include "target/host/inputs_file.hpp"

namespace {

namespace gen = jezero::generated;
using Clock = std::chrono::steady_clock;

struct Times {
  std::vector<double> ns;
  nlohmann::json json() {
    std::sort(ns.begin(), ns.end());
    return {{"median_ns", ns[ns.size() / 2]}, {"min_ns", ns.front()}, {"calls", ns.size()}};
  }
};

template <class F>
void time_call(Times& t, F&& f) {
  const auto t0 = Clock::now();
  f();
  t.ns.push_back(std::chrono::duration<double, std::nano>(Clock::now() - t0).count());
}

}  // namespace

int main(int argc, char** argv) try {
  if (argc < 4) throw std::runtime_error("usage: wcet_bench INPUTS REPEAT CORE");
  const auto inputs = jezero::wcet::read_inputs(argv[1], gen::kFrameBytes);
  const int repeat = std::stoi(argv[2]);
  const auto pin = jezero::wcet::pin_to_core(std::stoi(argv[3]));
  std::map<int, Times> gnc, shap;
  Times det;
  const std::size_t n = inputs.size();
  const auto F = static_cast<std::size_t>(gen::kFeatures);
  const auto S = static_cast<std::size_t>(gen::kActions * gen::kFeatures);
  // Untimed pass: each record's agent, features and SHAP, the inputs of the
  // later loops.
  std::vector<std::int32_t> agent(n);
  std::vector<std::int16_t> features(n * F), shap_values(n * S);
  std::int16_t actions[gen::kActions];
  for (std::size_t i = 0; i < n; ++i) {
    const auto& in = inputs[i];
    agent[i] = gen::gnc_step(in.frame_t.data(), in.frame_prev.data(), in.altitude_cm,
                             &features[i * F], actions);
    if (gen::shap_step(agent[i], &features[i * F], &shap_values[i * S]) != 0)
      throw std::runtime_error("shap_step refused agent " + std::to_string(agent[i]));
  }
  volatile std::int32_t sink = 0;
  std::int16_t f[gen::kFeatures], s[gen::kActions * gen::kFeatures];
  for (int k = 1; k <= gen::kAgents; ++k)
    for (int r = 0; r < repeat; ++r)
      for (std::size_t i = 0; i < n; ++i) {
        if (agent[i] != k) continue;
        const auto& in = inputs[i];
        time_call(gnc[k], [&] {
          sink = sink +
                 gen::gnc_step(in.frame_t.data(), in.frame_prev.data(), in.altitude_cm, f, actions);
        });
      }
  for (int k = 1; k <= gen::kAgents; ++k)
    for (int r = 0; r < repeat; ++r)
      for (std::size_t i = 0; i < n; ++i)
        if (agent[i] == k)
          time_call(shap[k], [&] { sink = sink + gen::shap_step(k, &features[i * F], s); });
  for (int r = 0; r < repeat; ++r)
    for (std::size_t i = 0; i < n; ++i)
      time_call(det, [&] {
        // The input before as its step before: a detector that reads the
        // change does all its work (the rows' copy and subtraction).
        const std::int16_t* before = i > 0 ? &shap_values[(i - 1) * S] : nullptr;
        sink = sink + gen::detector_step(agent[i], &shap_values[i * S], before);
      });
  nlohmann::json out;
  out["pinned"] = pin.ok;
  for (auto& [k, t] : gnc) out["gnc"][std::to_string(k)] = t.json();
  for (auto& [k, t] : shap) out["shap"][std::to_string(k)] = t.json();
  out["detector"] = det.json();
  out["background"] = gen::kBackground;
  std::printf("%s\n", out.dump().c_str());
  return 0;
} catch (const std::exception& e) {
  std::fprintf(stderr, "wcet_bench: %s\n", e.what());
  return 1;
}
