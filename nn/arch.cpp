#include "nn/arch.hpp"

#include <sstream>
#include <stdexcept>

namespace jezero::nn {

namespace {
// The upper bound keeps a corrupt manifest from asking for gigabytes.
void positive(int v, const std::string& field, int max = 4096) {
  if (v <= 0 || v > max)
    throw std::invalid_argument(field + " must be in 1.." + std::to_string(max) + ", got " +
                                std::to_string(v));
}
}  // namespace

void ArchSpec::validate() const {
  positive(image_px, "image_px", 256);
  for (int i = 0; i < 3; ++i) positive(conv_channels[static_cast<std::size_t>(i)], "conv_channels");
  for (int i = 0; i < 3; ++i)
    positive(extractor_dense[static_cast<std::size_t>(i)], "extractor_dense");
  if (actor_hidden.empty())
    throw std::invalid_argument("actor_hidden must have at least one layer");
  if (critic_hidden.empty())
    throw std::invalid_argument("critic_hidden must have at least one layer");
  for (int v : actor_hidden) positive(v, "actor_hidden");
  for (int v : critic_hidden) positive(v, "critic_hidden");
  positive(actions, "actions");
  positive(detector_lstm, "detector_lstm");
  positive(detector_dense, "detector_dense");
}

std::string ArchSpec::describe() const {
  std::ostringstream o;
  auto list = [&](const auto& v) {
    o << '[';
    for (std::size_t i = 0; i < v.size(); ++i) o << (i ? "," : "") << v[i];
    o << ']';
  };
  o << "image " << image_px << "px, conv ";
  list(conv_channels);
  o << ", extractor dense ";
  list(extractor_dense);
  o << ", actor ";
  list(actor_hidden);
  o << ", critic ";
  list(critic_hidden);
  o << ", detector LSTM " << detector_lstm << " dense " << detector_dense;
  return o.str();
}

ArchSpec tiny_fixture_arch() {
  ArchSpec a;
  a.conv_channels = {2, 2, 2};
  a.extractor_dense = {8, 8, 16};
  a.actor_hidden = {8, 8, 8};
  a.critic_hidden = {8, 8};
  a.detector_lstm = 8;
  a.detector_dense = 4;
  return a;
}

}  // namespace jezero::nn
