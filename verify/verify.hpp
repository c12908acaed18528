#pragma once
// `jezero verify BUNDLE` as a library (docs/verify.md): build (or take from
// the cache) the bundle's generated flight code, fly the campaign with the
// float networks and the fixed-point code, write report.md and report.json.
#include <filesystem>
#include <string>
#include <vector>

#include "verify/campaign.hpp"
#include "verify/flight_build.hpp"
#include "verify/mpi_world.hpp"
#include "verify/report.hpp"

namespace jezero::verify {

struct VerifyOptions {
  std::filesystem::path bundle;
  std::filesystem::path scenario = "configs/jezero.toml";
  std::filesystem::path out = "out/verify";
  std::filesystem::path cache = "out/cache/verify";  // flight libraries by bundle sha256
  bool rebuild = false;                              // ignore the cache
  bool resume = true;                                // reuse finished flights of the same plan
  double detector_agreement_min = 0.995;             // pass criterion, fraction of steps
  CampaignPlan plan;
  CalibrationSettings calibration;
  CompileOptions compile;
};

struct VerifyOutcome {
  bool passed = false;
  std::vector<std::string> failures;  // names of failed criteria
  std::filesystem::path report_md, report_json;
  double flights_s = 0;  // s, wall time of the campaign
};

// The campaign's strengths default to the scenario's [detector] eps_255.
VerifyOutcome run_verify(VerifyOptions o, const MpiWorld& world);

// The same with a flight library already built (jezero pipeline).
VerifyOutcome verify_library(const VerifyOptions& o, const FlightBuild& build,
                             const MpiWorld& world);

}  // namespace jezero::verify
