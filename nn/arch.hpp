#pragma once
// nn's own description of the paper's networks (Sec. 3.2.1, Fig. 4, 5, 8).
// The trainer fills it from the scenario's [networks] table; docs/networks.md
// says why the defaults are what they are.
#include <array>
#include <string>
#include <vector>

namespace jezero::nn {

struct ArchSpec {
  int image_px = 24;                            // px, square RGB frames
  std::array<int, 3> conv_channels{8, 16, 16};  // 3x3 stride 1 pad 1 convs, shared by both frames
  std::array<int, 3> extractor_dense{128, 64, 16};  // last = number of features
  std::vector<int> actor_hidden{64, 64, 64};        // deeper than the critic (paper Sec. 3.2.1)
  std::vector<int> critic_hidden{64, 64};
  int actions = 3;          // Fx, Fy, Fz
  int detector_lstm = 64;   // LSTM units over the 3 SHAP rows
  int detector_dense = 32;  // then ReLU dense, then 1 sigmoid

  int features() const { return extractor_dense[2]; }
  int frame_size() const { return 3 * image_px * image_px; }  // floats per frame
  // Throws std::invalid_argument naming the first bad field.
  void validate() const;
  std::string describe() const;
};

// The tiny widths of the test fixtures (models/fixtures/tiny-random, `jezero
// inspect --create-random SEED --tiny`): a bundle of them is generated and
// compiled in seconds.
ArchSpec tiny_fixture_arch();

}  // namespace jezero::nn
