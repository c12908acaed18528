#include "sim/frame_attack.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

namespace jezero::sim {

BenignTamper::BenignTamper(BenignKind kind, double magnitude, TamperWindow window,
                           std::uint64_t seed)
    : kind_(kind), magnitude_(magnitude), window_(window), rng_(seed) {}

void BenignTamper::tamper(const LandingEnv& env, const Observation& /*truth*/, Observation& seen) {
  if (!window_.covers(env.steps())) return;
  perturb(seen.current);
  perturb(seen.previous);
}

void BenignTamper::perturb(cv::Mat& frame) {
  switch (kind_) {
    case BenignKind::kGaussianNoise: {
      auto* p = frame.ptr<std::uint8_t>();
      const std::size_t n = frame.total() * static_cast<std::size_t>(frame.channels());
      for (std::size_t i = 0; i < n; ++i) {
        const double v = std::round(p[i] + magnitude_ * rng_.normal());
        p[i] = static_cast<std::uint8_t>(std::clamp(v, 0.0, 255.0));
      }
      break;
    }
    case BenignKind::kBlur:
      cv::GaussianBlur(frame, frame, cv::Size(0, 0), magnitude_, magnitude_, cv::BORDER_REFLECT);
      break;
    case BenignKind::kBrightness:
      frame.convertTo(frame, CV_8UC3, 1.0 + magnitude_);  // saturate_cast rounds and clips
      break;
  }
}

}  // namespace jezero::sim
