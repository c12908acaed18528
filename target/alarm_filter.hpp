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

}  // namespace jezero::target
