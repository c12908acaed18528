#pragma once
// How an episode ends, and which agent flies at a given altitude.
#include <cstdint>
#include <string_view>

#include "sim/dynamics.hpp"
#include "sim/scenario.hpp"

namespace jezero::sim {

enum class Outcome {
  kRunning,    // the episode goes on
  kLanded,     // touchdown meeting the success criteria (paper Sec. 4.3)
  kCrashed,    // touchdown missing them (too fast or off target)
  kLost,       // the camera sees past the terrain edge (black fraction >= threshold)
  kOutOfFuel,  // propellant exhausted in flight; the fall was flown out ballistically
  kTimeLimit,  // truncation at episode.max_time_s
};

std::string_view to_string(Outcome o);

// Whether the episode's value ends with it (a crash, a landing...): every
// end but the time-limit truncation, which a critic bootstraps through.
bool is_terminal(Outcome o);

// 1 above agent1_above_m, 3 below agent3_below_m, 2 in between (paper Fig. 6).
int agent_for_altitude(const EpisodeParams& e, double altitude_m);

// Draws the initial state of episode `seed` uniformly from the scenario's
// ranges, full propellant. Deterministic on every platform.
LanderState sample_initial_state(const Scenario& s, std::uint64_t seed);

}  // namespace jezero::sim
