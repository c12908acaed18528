#pragma once
// `jezero pipeline BUNDLE --out DIR` as a library: the product's whole path
// for one bundle, each step into its own folder of DIR, and one index report
// (index.md, index.json) linking them with pass/fail:
//   codegen/  the generated flight sources and the generator's report
//   build/    those sources compiled with the host compiler and the flight flags
//   verify/   the closed loop, float against fixed point (docs/verify.md)
//   wcet/     the timing report, once `jezero wcet` exists (reported 'not run' until then)
#include <filesystem>
#include <functional>
#include <string>

#include "verify/verify.hpp"

namespace jezero::verify {

// The pipeline's campaign: small enough that the whole pipeline stays within
// 10 minutes on the 2-core development machine for the shipped bundle's size
// (docs/verify.md has the measurement); `jezero verify` runs the big ones.
// The detectors are compared on every step, as the monitor runs in flight:
// on every 5th, one attacked flight gave ~190 decisions, too few for the
// 99.5 % agreement criterion to mean anything (one flip decided it).
inline CampaignPlan default_pipeline_plan() {
  CampaignPlan p;
  p.episodes = 4;
  p.attacked_episodes = 1;
  p.detector_every = 1;
  return p;
}

struct PipelineOptions {
  std::filesystem::path bundle;
  std::filesystem::path scenario = "configs/jezero.toml";
  std::filesystem::path out;
  CampaignPlan plan = default_pipeline_plan();
  CalibrationSettings calibration;
  CompileOptions compile;
  // The WCET step: times the generated code in generated_dir, writes its
  // report into out_dir and returns a one-line summary; throws when the
  // timing misses the deadline or cannot be measured. The app layer wires
  // `jezero wcet` (target/host) in; empty: the step is reported 'not run'.
  std::function<std::string(const std::filesystem::path& generated_dir,
                            const std::filesystem::path& out_dir)>
      wcet;
};

struct PipelineOutcome {
  bool passed = false;  // every step that ran passed
  std::filesystem::path index_md, index_json;
};

PipelineOutcome run_pipeline(const PipelineOptions& o);

}  // namespace jezero::verify
