#pragma once
// The camera's frame (sim::Observation, CV_8UC3) as the flight computer's
// bytes: HWC RGB uint8, px * px * 3.
#include <cstdint>
#include <opencv2/core.hpp>
#include <stdexcept>
#include <vector>

namespace jezero::verify {

inline void copy_frame(const cv::Mat& m, std::vector<std::uint8_t>& out) {
  if (!m.isContinuous() || m.type() != CV_8UC3) throw std::runtime_error("camera frame layout");
  out.assign(m.data, m.data + m.total() * m.elemSize());
}

}  // namespace jezero::verify
