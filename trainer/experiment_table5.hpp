#pragma once
// `jezero experiment table5`: the detector's training and test accuracy on
// the SHAP data set (paper Table 5: 96.89 % and 97.16 %) beside ours, with
// AUROC, TPR at 1 % FPR, accuracy per eps and per agent, and what
// `jezero train-detector` measured for one detector per agent and for the
// raw-feature baseline (data_dir/detector_report.json).
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

namespace jezero::trainer {

nlohmann::json experiment_table5(const std::filesystem::path& bundle_dir,
                                 const std::filesystem::path& data_dir);
std::string table5_markdown(const nlohmann::json& r);

}  // namespace jezero::trainer
