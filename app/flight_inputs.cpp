// Frames from the bundle's agents' and the baseline's flights, per agent
// band, clean and FGSM-attacked.
#include "app/flight_inputs.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "common/rng.hpp"
#include "nn/export.hpp"
#include "sim/scenario.hpp"
#include "trainer/bundle_scenario.hpp"
#include "verify/attack.hpp"
#include "verify/sim_calibration.hpp"

namespace jezero::app {

namespace {

wcet::InputRecord record(const verify::FlightFrame& f) {
  wcet::InputRecord r;
  r.altitude_cm = static_cast<std::int32_t>(std::lround(f.altitude_m * 100.0));
  r.eps_255 = static_cast<std::uint8_t>(std::lround(f.eps_255));
  r.agent = static_cast<std::uint8_t>(f.agent);
  r.frame_t = f.t;
  r.frame_prev = f.prev;
  return r;
}

// Up to `want` of `from`, evenly spread (flight order).
std::vector<const verify::FlightFrame*> evenly(const std::vector<const verify::FlightFrame*>& from,
                                               std::size_t want) {
  std::vector<const verify::FlightFrame*> out;
  const std::size_t n = std::min(want, from.size());
  for (std::size_t j = 0; j < n; ++j) out.push_back(from[j * from.size() / n]);
  return out;
}

}  // namespace

void add_flight_input_options(CLI::App& cmd, FlightInputOptions& o) {
  cmd.add_option("--scenario", o.scenario, "scenario TOML file")->capture_default_str();
  cmd.add_option("--episodes", o.episodes,
                 "initial states, each flown by the agents clean, under FGSM, and by the baseline")
      ->check(CLI::Range(1, 10000))
      ->capture_default_str();
  cmd.add_option("--per-agent", o.per_agent,
                 "clean frame pairs per agent (as many FGSM-attacked are added)")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  cmd.add_option("--seed", o.seed, "first initial state (seed 2^61 + S + i) and the order")
      ->capture_default_str();
}

FlightInputs flight_inputs(const FlightInputOptions& o, const nn::Bundle& b,
                           const std::string& bundle_dir) {
  const sim::Scenario scenario = sim::load_scenario(o.scenario);
  trainer::check_frame_gaps(b, bundle_dir, scenario);
  verify::FlightPlan plan;
  plan.initial_states = o.episodes;
  plan.seed = o.seed;
  plan.eps_255 = scenario.detector.eps_255;
  FlightInputs out;
  out.flown = verify::fly_frames(scenario, b, plan);
  out.flown_source = verify::describe(plan, o.scenario);
  const std::vector<verify::FlightFrame>& frames = out.flown;

  const std::size_t agents = b.agents.size();
  std::vector<std::vector<const verify::FlightFrame*>> clean(agents), attacked(agents);
  for (const auto& f : frames) {
    const auto k = static_cast<std::size_t>(f.agent - 1);
    if (k >= agents) throw std::runtime_error(fmt::format("a flight reached agent {}", f.agent));
    (f.eps_255 > 0.0 ? attacked : clean)[k].push_back(&f);
  }
  // The Cortex-M records' attack: FGSM at the largest eps on the band's middle pair.
  double eps_max = 0.0;
  for (double e : plan.eps_255) eps_max = std::max(eps_max, e);
  std::vector<nn::Actor<float>> actors;
  for (const auto& a : b.agents) actors.push_back(nn::actor_from_graph(a.graph, b.arch, a.file));
  verify::FgsmFrames fgsm(b.arch.image_px);

  std::vector<wcet::InputRecord> attacked_records;
  std::string counts;
  const auto want = static_cast<std::size_t>(o.per_agent);
  for (std::size_t k = 0; k < agents; ++k) {
    if (clean[k].empty())
      throw std::runtime_error(fmt::format("no flight reached agent {}'s band", k + 1));
    const auto c = evenly(clean[k], want);
    const auto a = evenly(attacked[k], want);
    for (const auto* f : c) out.clean.push_back(record(*f));
    for (const auto* f : a) attacked_records.push_back(record(*f));
    counts +=
        fmt::format("{}agent {}: {} of {} clean, {} of {} attacked", counts.empty() ? "" : "; ",
                    k + 1, c.size(), clean[k].size(), a.size(), attacked[k].size());
    const verify::FlightFrame& mid = *clean[k][clean[k].size() / 2];
    out.mcu_records.push_back(record(mid));
    wcet::InputRecord hit = record(mid);
    if (eps_max > 0.0) {
      fgsm.attack(actors[k], eps_max, verify::flight_frame_seed(o.seed, 0), mid.step,
                  hit.frame_t.data(), hit.frame_prev.data());
      hit.eps_255 = static_cast<std::uint8_t>(std::lround(eps_max));
    }
    out.mcu_records.push_back(std::move(hit));
  }
  out.records = out.clean;
  out.records.insert(out.records.end(), attacked_records.begin(), attacked_records.end());
  // Seeded Fisher-Yates: samples in flight order would be ordered by flight phase.
  Rng rng(o.seed ^ 0x5747434554ULL);
  for (std::size_t i = out.records.size() - 1; i > 0; --i)
    std::swap(out.records[i], out.records[rng.next() % (i + 1)]);
  out.note = fmt::format(
      "Frame pairs from the {}. Taken evenly per agent band ({}); the attacked ones are FGSM "
      "(trainer::FrameAttack on the band's float actor, rounded to uint8) as flown; replayed in a "
      "seeded random order.",
      out.flown_source, counts);
  return out;
}

}  // namespace jezero::app
