#include "verify/attack.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "common/rng.hpp"
#include "nn/frame_input.hpp"

namespace jezero::verify {
namespace {

void sign_noise(double eps_255, Rng& rng, std::vector<std::uint8_t>& frame) {
  const int eps = static_cast<int>(std::lround(eps_255));
  for (auto& v : frame) {
    const int s = (rng.next() & 1) ? eps : -eps;
    v = static_cast<std::uint8_t>(std::clamp(static_cast<int>(v) + s, 0, 255));
  }
}

}  // namespace

std::string to_string(AttackKind k) {
  switch (k) {
    case AttackKind::kNone:
      return "none";
    case AttackKind::kSignNoise:
      return "sign-noise";
    case AttackKind::kFgsm:
      return "fgsm";
  }
  return "?";
}

AttackKind attack_kind_from_string(const std::string& s) {
  if (s == "none") return AttackKind::kNone;
  if (s == "sign-noise") return AttackKind::kSignNoise;
  if (s == "fgsm") return AttackKind::kFgsm;
  throw std::invalid_argument("attack '" + s + "': expected 'fgsm', 'sign-noise' or 'none'");
}

void attack_frames(const Attack& a, std::uint64_t episode_seed, int step,
                   std::vector<std::uint8_t>& frame_t, std::vector<std::uint8_t>& frame_prev) {
  switch (a.kind) {
    case AttackKind::kNone:
    case AttackKind::kFgsm:
      return;
    case AttackKind::kSignNoise: {
      // One stream per (episode, step): flights split across ranks draw the same noise.
      Rng rng(episode_seed * 0x9E3779B97F4A7C15ULL + static_cast<std::uint64_t>(step) + 1);
      sign_noise(a.eps_255, rng, frame_t);
      sign_noise(a.eps_255, rng, frame_prev);
      return;
    }
  }
}

FgsmFrames::FgsmFrames(int px)
    : px_(px),
      fgsm_(px),
      chw_t_(static_cast<std::size_t>(3 * px * px)),
      chw_prev_(chw_t_.size()),
      adv_t_(chw_t_.size()),
      adv_prev_(chw_t_.size()) {}

void FgsmFrames::attack(nn::Actor<float>& actor, std::span<nn::Actor<float>> draws, double eps_255,
                        std::uint64_t seed, int step, std::uint8_t* frame_t,
                        std::uint8_t* frame_prev) {
  nn::frame_hwc_to_chw(frame_t, px_, chw_t_.data());
  nn::frame_hwc_to_chw(frame_prev, px_, chw_prev_.data());
  trainer::AttackOptions ao;
  ao.method = trainer::AttackMethod::kFgsm;
  ao.eps = eps_255 / 255.0;
  Rng rng(seed * 0x9E3779B97F4A7C15ULL + static_cast<std::uint64_t>(step) + 1);
  fgsm_.perturb(actor, draws, chw_t_.data(), chw_prev_.data(), ao, rng, adv_t_.data(),
                adv_prev_.data());
  nn::frame_chw_to_hwc(adv_t_.data(), px_, frame_t);
  nn::frame_chw_to_hwc(adv_prev_.data(), px_, frame_prev);
}

}  // namespace jezero::verify
