#pragma once
// The WCET report from the figures run_wcet gathers: report.json (all of
// it, every sample included), report.md (the tables) and report.png
// (per task: histograms of every condition and the exceedance curves, the
// measured ones beside the fitted Gumbel/GEV tails). Written atomically.
#include <filesystem>
#include <nlohmann/json_fwd.hpp>
#include <string>

namespace jezero::wcet {

void write_report(const nlohmann::json& report, const std::filesystem::path& out_dir);
std::string report_markdown(const nlohmann::json& report);

}  // namespace jezero::wcet
