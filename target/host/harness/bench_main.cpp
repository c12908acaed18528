// Batch-1 latency of each generated network (host side of `jezero bench
// infer`): gnc_step per agent (extractor + actor head), shap_step per agent
// (DeepSHAP against the bundle's background) and detector_step, each timed
// call by call on the recorded inputs, pinned to one core. Prints JSON:
// the median and minimum ns per network and the calls timed.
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
  std::int16_t features[gen::kFeatures], actions[gen::kActions], s[gen::kActions * gen::kFeatures];
  volatile std::int32_t sink = 0;
  for (int r = 0; r < repeat; ++r) {
    for (const auto& in : inputs) {
      std::int32_t agent = 0;
      time_call(gnc[gen::select_agent(in.altitude_cm)], [&] {
        agent = gen::gnc_step(in.frame_t.data(), in.frame_prev.data(), in.altitude_cm, features,
                              actions);
      });
      time_call(shap[agent], [&] { sink = sink + gen::shap_step(agent, features, s); });
      time_call(det, [&] { sink = sink + gen::detector_step(s); });
    }
  }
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
