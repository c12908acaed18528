#pragma once
// The verification report: landings of both pilots, the per-step action
// difference against the generator's stated bound, the detector's decisions
// and their agreement, and the pass criteria, as JSON (deterministic: the
// same plan gives the same bytes with any number of ranks) and Markdown.
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "verify/campaign.hpp"
#include "verify/closed_loop.hpp"

namespace jezero::verify {

struct Criteria {
  double detector_agreement_min = 0.995;  // fraction of steps, clean and attacked each
  double thrust_error_max_n = 0;          // N, any axis, any step: the generator's bound
  double thrust_error_mean_n = 0;         // N, mean over axes and steps
  // fixed_success_not_lower fails when the paired sign test says the
  // fixed-point pilot lands less often than the float one at this level.
  double success_test_alpha = 0.05;
};

struct CriterionResult {
  std::string name, what;
  double value = 0, limit = 0;
  bool passed = false;
};

struct VerifyReport {
  nlohmann::json json;
  std::string markdown;
  std::vector<CriterionResult> criteria;
  bool passed() const;
  std::vector<std::string> failures() const;  // names of the failed criteria
};

struct ReportContext {
  std::string bundle;  // as the user named it
  std::string bundle_sha256;
  std::string scenario_sha256;
  nlohmann::json build;           // the flight library's key and origin
  nlohmann::json codegen_errors;  // the generator's own figures (calibration frames)
  CampaignPlan plan;
};

VerifyReport make_report(const ReportContext& ctx, const std::vector<EpisodeResult>& results,
                         const Criteria& criteria);

}  // namespace jezero::verify
