#pragma once
// `jezero codegen` as a library: a bundle and calibration frames in; the
// flight sources, the generation report and the float-vs-fixed figures out
// (docs/codegen.md). Deterministic: the same inputs give the same bytes.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "codegen/emit.hpp"
#include "codegen/quantise.hpp"
#include "codegen/report.hpp"

namespace jezero::codegen {

struct Generated {
  Quantised quantised;
  Emitted emitted;  // files include report.md
  ErrorFigures errors;
};

// `calibration_note` says where the frames came from (written in the report).
Generated generate(const nn::Bundle& b, const std::vector<FramePair>& calibration,
                   const std::string& calibration_note, const QuantiseOptions& opt = {});

// The same from a bundle folder: reads and validates it, and names the
// SHA-256 of its manifest.json (which hashes every other file) in the banners.
Generated generate(const std::filesystem::path& bundle_dir,
                   const std::vector<FramePair>& calibration, const std::string& calibration_note,
                   const QuantiseOptions& opt = {});

// Writes every emitted file atomically into `out` (created if missing) and
// removes nothing else.
void write_generated(const Generated& g, const std::filesystem::path& out);

// The differences between what `g` emits and the folder `dir` (the committed
// generated/): a line per emitted file that is missing or differs (with the
// first differing line) and per regular file in `dir` that is not emitted.
// Empty when the folder holds exactly the emitted bytes.
std::vector<std::string> diff_generated(const Generated& g, const std::filesystem::path& dir);

// Deterministic stand-in frames (smooth colour fields with texture) for
// bundles and tests that must not depend on the simulator.
std::vector<FramePair> synthetic_frames(int px, int count, std::uint64_t seed);
// The attack stand-in until the attack issue lands: each frame once more with
// random sign noise of eps in {1, 5, 10, 15, 20}/255 (cycling), clipped to [0, 255].
std::vector<FramePair> with_sign_noise(const std::vector<FramePair>& clean, std::uint64_t seed);

// Calibration frames with the note the report prints.
struct Calibration {
  std::vector<FramePair> frames;
  std::string note;
};
// clean frames from `source` plus their stand-in attacked copies.
Calibration with_attack_standin(std::vector<FramePair> clean, const std::string& source,
                                std::uint64_t seed);
// What `jezero codegen --calibration synthetic --frames N --seed S` uses.
Calibration synthetic_calibration(int px, int frames, std::uint64_t seed);

}  // namespace jezero::codegen
