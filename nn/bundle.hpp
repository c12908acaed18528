#pragma once
// The model bundle: the contract between the trainer and the code generator
// (docs/model-bundle.md). A folder with manifest.json, one ONNX file per
// flight network, the detectors' ONNX files (one shared, or one per agent:
// format 4) and one DeepSHAP background per agent (format 2; a format-1 bundle's single background
// is read as every agent's, with a warning: docs/model-bundle.md). read_bundle refuses anything
// corrupt, truncated, with a wrong hash, a wrong shape or an unsupported operator, with an
// InputError naming the file.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "nn/arch.hpp"
#include "nn/deepshap.hpp"
#include "nn/graph.hpp"

namespace jezero::nn {

inline constexpr int kBundleFormatVersion = 9;
// Largest frame gap an agent may have (sim::kMaxFrameGapSteps is the same).
inline constexpr int kMaxFrameGapSteps = 50;
// Largest alarm_of_last (target::kMaxAlarmFrames and sim::kMaxAlarmFrames are the same).
inline constexpr int kMaxAlarmFrames = 16;
// Oldest format read_bundle accepts (1: one background for all agents).
inline constexpr int kBundleOldestFormatVersion = 1;
inline constexpr const char* kBundleFormat = "jezero-model-bundle";
inline constexpr const char* kManifestFile = "manifest.json";

struct AltitudeBand {
  double min_m = -std::numeric_limits<double>::infinity();  // m, inclusive; -inf = open
  double max_m = std::numeric_limits<double>::infinity();   // m, exclusive; +inf = open
};

// Another draw of an agent's flight network, flown beside it (format 8).
struct EnsembleMember {
  std::string file;  // relative to the bundle folder
  Graph graph;
};

struct AgentModel {
  int index = 1;  // 1-based, agent 1 flies highest
  AltitudeBand band;
  std::string file;  // relative to the bundle folder
  Graph graph;
  // frame_prev is the frame this many control periods before frame_t (no
  // earlier than the descent's first): the agent's input contract, which the
  // flight executive keeps (format 3; 1 before, the paper's I_(t-1)).
  int frame_gap_steps = 1;
  // DeepSHAP background of this agent: its own features on states of its
  // band (each agent's features mean different things).
  std::string background_file;  // relative to the bundle folder; "backgroundK.json"
  Background background;
  // Draws of the same recipe flown beside `graph` (format 8; before, none):
  // the band's action is the mean of all their actions. Their estimation
  // errors are partly independent, so the mean lands more often than any
  // one of them (docs/training.md, "Agent 2 as an ensemble of its draws").
  // DeepSHAP and the detector watch `graph` alone: its features are the
  // ones `background` holds.
  std::vector<EnsembleMember> ensemble;
  int networks() const { return 1 + static_cast<int>(ensemble.size()); }
};

// a in [-1, 1]^3 -> Fx = a0 * thrust_xy_max_n, Fy = a1 * thrust_xy_max_n,
// Fz = (a2 + 1) / 2 * thrust_z_max_n (the simulator's mapping).
struct ActionScaling {
  double thrust_xy_max_n = 0.0;  // N
  double thrust_z_max_n = 0.0;   // N
};

struct TrainingRecord {
  std::string command;  // command line that trained it
  std::uint64_t seed = 0;
  double wall_time_s = 0.0;                  // s
  std::map<std::string, double> evaluation;  // e.g. "success_rate"
};

// One LSTM attack detector over the 3 x F SHAP matrix.
struct DetectorModel {
  std::string file = "detector.onnx";  // relative to the bundle folder
  Graph graph;
  // P(attack) above which this detector declares an attack (format 5: one
  // per detector; formats 1-4 hold one for all).
  double threshold = 0.5;
};

struct Bundle {
  int format_version = kBundleFormatVersion;  // as read; write_bundle always writes the current
  ArchSpec arch;
  std::vector<AgentModel> agents;
  // One detector for every agent (size 1), or detector k for agent k (size
  // agents.size(), format 4): each agent's SHAP values mean what its own
  // features mean, so a detector per agent can learn its signatures apart
  // (docs/attacks-and-detector.md measures both). Formats 1-3 hold one.
  std::vector<DetectorModel> detectors = std::vector<DetectorModel>(1);
  // Which of `detectors` watches agent `index` (1-based): 0 when one
  // watches every agent, else index - 1 (std::out_of_range past the agents).
  std::size_t detector_index(int index) const;
  const DetectorModel& detector_of(int index) const { return detectors[detector_index(index)]; }
  bool detector_per_agent() const { return detectors.size() > 1; }
  // The executive alarms when an exponential average of P(attack) is above
  // the agent's detector's threshold; this is the newest frame's weight in
  // (0, 1] (1: no averaging, the frame's own P; format 6, before always 1).
  double alarm_average_weight = 1.0;
  // The executive declares an attack when at least alarm_at_least of the
  // last alarm_of_last judged frames were above the threshold (on that
  // average); 1 of 1 is the frame's own decision (format 9, before always).
  // 1 <= at_least <= of_last <= kMaxAlarmFrames.
  int alarm_at_least = 1;
  int alarm_of_last = 1;
  // The detectors read the step's SHAP matrix (3 LSTM steps, the paper's)
  // or, when true, then its change since the step before (3 more steps:
  // the rows of phi_t - phi_(t-1), phi_(t-1) the same agent's, or phi_t at
  // a descent's first step and at a hand-over). Format 7, before always
  // false.
  bool detector_reads_change = false;
  int detector_steps() const { return (detector_reads_change ? 2 : 1) * arch.actions; }
  // The alarm threshold of the detector that watches agent `index`.
  double detector_threshold(int index) const { return detector_of(index).threshold; }
  ActionScaling action_scaling;
  TrainingRecord training;
  bool has_ensemble() const;
  std::string scenario_sha256;                     // of the scenario file used for training
  std::map<std::string, std::string> file_sha256;  // filled by write and read
};

// Writes every file atomically (manifest last) and fills b.file_sha256.
void write_bundle(const std::filesystem::path& dir, Bundle& b);
// Full validation; every failure is an InputError naming the file.
Bundle read_bundle(const std::filesystem::path& dir);

// Detector k (0-based) of `count`: "detector" when one watches every agent,
// else "detector1", "detector2", ...: the stem of its file, its graph name,
// and the code generator's prefix of its symbols.
std::string detector_name(std::size_t k, std::size_t count);

// A bundle with randomly initialised networks (deterministic in seed): the
// code generator can start before training exists and tests use tiny ones.
// Agent k's background is the features of agent k on random frames; its
// frame gap is frame_gap_steps[k-1] (1 where the list ends). With
// per_agent_detectors, each agent gets its own detector (detectorK.onnx);
// with detectors_read_change, they read the SHAP rows and their change (the
// same weights: only the sequence they read is longer).
Bundle make_random_bundle(const ArchSpec& arch, std::uint64_t seed, int agents = 3,
                          int background_samples = 64, const std::vector<int>& frame_gap_steps = {},
                          bool per_agent_detectors = false, bool detectors_read_change = false);

// The default altitude bands of agents 1..3 (scenario [episode]): above
// agent1_above_m, between, below agent3_below_m.
std::vector<AltitudeBand> default_bands(double agent1_above_m, double agent3_below_m, int agents);

}  // namespace jezero::nn
