#pragma once
// The bundle's input layout (docs/model-bundle.md): a camera frame as the
// simulator gives it (HWC, RGB, uint8) into the network's CHW floats in [0, 1].
#include <cmath>
#include <cstdint>

namespace jezero::nn {

template <class T>
void frame_hwc_to_chw(const std::uint8_t* hwc_rgb, int px, T* chw) {
  const int plane = px * px;
  for (int i = 0; i < plane; ++i) {
    for (int c = 0; c < 3; ++c) chw[c * plane + i] = static_cast<T>(hwc_rgb[3 * i + c]) / T(255);
  }
}

// The way back, as a tampered camera hands a perturbed pair on: CHW floats
// in [0, 1] to the camera's HWC RGB uint8, rounded half away from zero and
// clipped to [0, 255].
inline void frame_chw_to_hwc(const float* chw, int px, std::uint8_t* hwc_rgb) {
  const int plane = px * px;
  for (int i = 0; i < plane; ++i) {
    for (int c = 0; c < 3; ++c) {
      const float v = std::round(chw[c * plane + i] * 255.0f);
      hwc_rgb[3 * i + c] = static_cast<std::uint8_t>(v < 0.0f ? 0.0f : (v > 255.0f ? 255.0f : v));
    }
  }
}

}  // namespace jezero::nn
