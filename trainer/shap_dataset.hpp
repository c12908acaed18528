#pragma once
// The detector's data set (paper Sec. 4.2 with the in-loop schedule of Sec.
// 4.3): flights of the bundle's agents, each attacked by FGSM from a random
// onset step for `attack_steps` frames (or until touchdown); per frame the
// A x F SHAP matrix of the active agent against that agent's DeepSHAP
// background, the raw features, the attack flag and eps. Generated in
// checkpointed chunks of flights, so a killed run resumes; the format is in
// docs/attacks-and-detector.md.
#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "nn/bundle.hpp"
#include "sim/scenario.hpp"
#include "sim/terrain.hpp"

namespace jezero::trainer {

// Version 2 adds the benign flag, version 3 the previous frame's SHAP matrix
// and features; versions 1 and 2 (no flag: every frame 0; no previous frame)
// are still read.
inline constexpr char kShapMagic[9] = "JZSHAP03";
inline constexpr char kShapMagicV2[9] = "JZSHAP02";
inline constexpr char kShapMagicV1[9] = "JZSHAP01";
inline constexpr int kSplitTrain = 0, kSplitTest = 1;
inline constexpr int kCleanFlight = 0, kBenignPerturbation = 1, kAfterAttack = 2;
// "clean", "benign" or "after_attack": the key the reports use.
const char* clean_kind_name(int kind);

// Struct of arrays, one entry per frame.
struct ShapDataset {
  int features = 16;        // F
  int actions = 3;          // A
  std::vector<float> shap;  // N x (A F): row-major, action by action
  std::vector<float> raw;   // N x F: the agent's features on the frame it saw
  std::vector<std::int32_t> flight, step, agent, attacked, split;
  // The kind of a clean frame (attacked == 0), a negative for the detector:
  // kCleanFlight, kBenignPerturbation (seen through noise or a brightness
  // change: not an attack) or kAfterAttack (the camera clean again, the
  // lander where an attack left it). Always 0 on attacked frames.
  std::vector<std::int32_t> benign;
  std::vector<float> eps_255;  // 0 for clean frames
  // The same agent's matrix and features one step earlier in the same
  // flight, as the detector saw them (attacked if that step was); the frame
  // itself where the step before was another agent's or there was none, as
  // the flight executive does at a descent's first frame and at a hand-over.
  // Empty in files of versions 1 and 2.
  std::vector<float> shap_prev;  // N x (A F)
  std::vector<float> raw_prev;   // N x F
  bool has_previous() const {
    return shap_prev.size() == shap.size() && raw_prev.size() == raw.size();
  }

  std::size_t size() const { return flight.size(); }
  int width() const { return actions * features; }
  void append(const ShapDataset& other, std::size_t i);
};

void write_shap_file(const std::filesystem::path& path, const ShapDataset& d);  // atomic
ShapDataset read_shap_file(const std::filesystem::path& path);  // InputError on a bad file

// The DeepSHAP background of agent k (1-based) in a bundle: each agent's own.
const nn::Background& agent_background(const nn::Bundle& b, int agent);

struct ShapDatasetOptions {
  std::filesystem::path bundle_dir;
  std::filesystem::path out_dir;  // dataset.bin, dataset.json, chunks/
  std::string command_line;       // recorded in dataset.json
  // Clean frames seen through benign perturbations, as extra negatives
  // (0: the paper's data set). Gaussian noise of sigma uniform in (0, max
  // eps] and brightness changes uniform in +-15 %; blur is left out, so that
  // table6's blur row measures a perturbation the detector never saw.
  int benign_samples = 0;
  // Clean frames from after each attack window (the attacked flight flown
  // out with a clean camera, the frames drawn at random from all of it
  // after the window), as extra negatives (0: none). In-loop false alarms
  // come there too (docs/attacks-and-detector.md).
  int after_attack_samples = 0;
};

// Generates (or resumes) the data set the scenario's [detector] describes;
// returns dataset.json's content. Chunks already on disk are reused when
// their plan (bundle, scenario, keys) matches, refused otherwise.
nlohmann::json make_shap_dataset(const sim::Scenario& sc,
                                 std::shared_ptr<const sim::Terrain> terrain,
                                 const ShapDatasetOptions& options);

}  // namespace jezero::trainer
