#pragma once
// `jezero pipeline BUNDLE --out DIR` as a library: the product's whole path
// for one bundle, each step into its own folder of DIR, and one index report
// (index.md, index.json) linking them with pass/fail:
//   codegen/  the generated flight sources and the generator's report
//   build/    those sources compiled with the host compiler and the flight flags
//   verify/   the closed loop, float against fixed point (docs/verify.md)
//   wcet/     the timing report, once `jezero wcet` exists (reported 'not run' until then)
#include <filesystem>
#include <string>

#include "verify/verify.hpp"

namespace jezero::verify {

struct PipelineOptions {
  std::filesystem::path bundle;
  std::filesystem::path scenario = "configs/jezero.toml";
  std::filesystem::path out;
  CampaignPlan plan;
  CalibrationSettings calibration;
  CompileOptions compile;
};

struct PipelineOutcome {
  bool passed = false;  // every step that ran passed
  std::filesystem::path index_md, index_json;
};

PipelineOutcome run_pipeline(const PipelineOptions& o);

}  // namespace jezero::verify
