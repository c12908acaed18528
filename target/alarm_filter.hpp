#pragma once
// The executive's alarm filter (docs/integer-spec.md, "Alarm filter"): an
// exponential average of the monitor's P(attack), so that one frame's
// noise does not make the executive distrust the camera while a sustained
// attack still does. Flight code: no heap, exceptions, RTTI, recursion or
// libm; header-only so that the verifier runs the same integers.
#include <cstdint>

#include "target/fixed.hpp"

namespace jezero::target {

struct AlarmFilter {
  std::int16_t average_q15 = 0;  // P(attack) averaged, Q15
  bool started = false;          // false until the first frame after reset()

  // One frame's P (Q15, 0..32767) with the newest frame's weight w (Q15,
  // 1..32768; 32768: no averaging): a = a + round((p - a) w, 15), the first
  // frame a = p. The step never passes p, so a stays in [0, 32767].
  constexpr std::int16_t update(std::int16_t p_q15, std::int32_t weight_q15) {
    const std::int32_t prev = started ? std::int32_t{average_q15} : std::int32_t{p_q15};
    const std::int32_t step = rshift_round32((std::int32_t{p_q15} - prev) * weight_q15, 15);
    average_q15 = static_cast<std::int16_t>(prev + step);
    started = true;
    return average_q15;
  }
  constexpr void reset() {
    average_q15 = 0;
    started = false;
  }
};

// The executive's persistence check (docs/integer-spec.md, "Alarm
// persistence"): an attack is declared when at least k of the last n judged
// frames were above the threshold, so that one frame a benign perturbation
// lifts does not raise the alarm, while an attack, which lifts frame after
// frame, raises it within k frames. k = n = 1 is the frame's own decision.
inline constexpr int kMaxAlarmFrames = 16;  // the largest n: the frames the count runs over

struct AlarmPersistence {
  std::uint32_t history = 0;  // bit i: the frame judged i frames ago was above the threshold

  // The newest frame's verdict; 1 <= k <= n <= kMaxAlarmFrames.
  constexpr bool update(bool above, std::int32_t k, std::int32_t n) {
    const std::uint32_t window = (std::uint32_t{1} << static_cast<std::uint32_t>(n)) - 1U;
    history = ((history << 1U) | static_cast<std::uint32_t>(above)) & window;
    std::int32_t count = 0;
    for (int i = 0; i < kMaxAlarmFrames; ++i)
      count += static_cast<std::int32_t>((history >> static_cast<std::uint32_t>(i)) & 1U);
    return count >= k;
  }
  constexpr void reset() { history = 0; }
};

}  // namespace jezero::target
