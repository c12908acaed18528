#pragma once
// The camera being tampered with (paper Sec. 3.3, 4.3): something between the
// camera and the agent replaces the frame pair the agent receives, while the
// true frames stay available (LandingEnv::true_observation). An attack lives
// here, outside the flight code. Gradient attacks need the agent's network
// and live in trainer/attack_*.hpp; the benign perturbations below are the
// false-alarm tests (changes a camera makes that are not attacks).
#include <cstdint>

#include "common/rng.hpp"
#include "sim/landing_env.hpp"

namespace jezero::sim {

class CameraTamper {
 public:
  virtual ~CameraTamper() = default;
  // Called after every render (reset and step), with env.steps() the index of
  // the step that will act on the pair. `seen` holds a copy of `truth` (same
  // size and type); whatever the tamper leaves in it is what the agent sees.
  virtual void tamper(const LandingEnv& env, const Observation& truth, Observation& seen) = 0;
};

// Which steps a tamper acts on: [first_step, first_step + steps).
struct TamperWindow {
  int first_step = 0;
  int steps = 0;
  bool covers(int step) const { return step >= first_step && step < first_step + steps; }
};

enum class BenignKind {
  kGaussianNoise,  // i.i.d. N(0, sigma^2) per channel value, sigma = magnitude (in 1/255 units)
  kBlur,           // Gaussian blur, sigma = magnitude in pixels
  kBrightness,     // every value times (1 + magnitude), e.g. +-0.1
};

// A perturbation that is not an attack, inside a window; values rounded and
// clipped to [0, 255] as a camera would.
class BenignTamper : public CameraTamper {
 public:
  BenignTamper(BenignKind kind, double magnitude, TamperWindow window, std::uint64_t seed);
  void tamper(const LandingEnv& env, const Observation& truth, Observation& seen) override;

 private:
  void perturb(cv::Mat& frame);
  BenignKind kind_;
  double magnitude_;
  TamperWindow window_;
  Rng rng_;
};

}  // namespace jezero::sim
