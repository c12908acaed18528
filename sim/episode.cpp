#include "sim/episode.hpp"

#include "common/rng.hpp"

namespace jezero::sim {
namespace {

double uniform(Rng& rng, const Range& r) { return rng.uniform(r.lo, r.hi); }

}  // namespace

LanderState sample_initial_state(const Scenario& s, std::uint64_t seed) {
  Rng x(seed);
  LanderState st;
  const InitialState& r = s.initial;
  st.p_m = {uniform(x, r.x_m), uniform(x, r.y_m), uniform(x, r.z_m)};
  st.v_mps = {uniform(x, r.vx_mps), uniform(x, r.vy_mps), uniform(x, r.vz_mps)};
  st.mass_kg = s.lander.wet_mass_kg;
  st.time_s = 0.0;
  return st;
}

std::string_view to_string(Outcome o) {
  switch (o) {
    case Outcome::kRunning:
      return "running";
    case Outcome::kLanded:
      return "landed";
    case Outcome::kCrashed:
      return "crashed";
    case Outcome::kLost:
      return "lost";
    case Outcome::kOutOfFuel:
      return "out_of_fuel";
    case Outcome::kTimeLimit:
      return "time_limit";
  }
  return "unknown";
}

bool is_terminal(Outcome o) { return o != Outcome::kRunning && o != Outcome::kTimeLimit; }

int agent_for_altitude(const EpisodeParams& e, double altitude_m) {
  if (altitude_m > e.agent1_above_m) return 1;
  if (altitude_m < e.agent3_below_m) return 3;
  return 2;
}

}  // namespace jezero::sim
