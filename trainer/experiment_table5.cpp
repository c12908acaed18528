#include "trainer/experiment_table5.hpp"

#include <fmt/format.h>

#include <algorithm>

#include <fstream>
#include <map>

#include "common/input_error.hpp"
#include "nn/bundle.hpp"
#include "trainer/attack_flight.hpp"
#include "trainer/detector_training.hpp"
#include "trainer/shap_dataset.hpp"

namespace jezero::trainer {

namespace {

// P(attack) of each row by the detector that watches its frame's agent.
std::vector<float> predict_rows(const nn::Bundle& b, std::vector<nn::Detector<float>>& dets,
                                const ShapDataset& d, const std::vector<std::size_t>& rows) {
  std::vector<float> p(rows.size());
  std::map<std::size_t, std::vector<std::size_t>> by_detector;  // positions in rows
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const int agent = d.agent[rows[k]];
    if (agent < 1 || agent > static_cast<int>(b.agents.size()))
      throw InputError(
          "dataset.bin", "agent",
          fmt::format("a frame of agent {}, the bundle has agents 1..{}", agent, b.agents.size()));
    by_detector[b.detector_index(agent)].push_back(k);
  }
  for (const auto& [det, at] : by_detector) {
    std::vector<std::size_t> sel;
    for (const std::size_t k : at) sel.push_back(rows[k]);
    const std::vector<float> pa =
        predict(dets[det], detector_inputs(d, sel, DetectorInput::kShap, b.detector_reads_change));
    for (std::size_t j = 0; j < at.size(); ++j) p[at[j]] = pa[j];
  }
  return p;
}

}  // namespace

nlohmann::json experiment_table5(const std::filesystem::path& bundle_dir,
                                 const std::filesystem::path& data_dir) {
  const nn::Bundle b = nn::read_bundle(bundle_dir);
  std::vector<nn::Detector<float>> dets = bundle_detectors(b);
  const ShapDataset d = read_shap_file(data_dir / "dataset.bin");
  if (b.detector_reads_change && !d.has_previous())
    throw InputError((data_dir / "dataset.bin").string(), "format",
                     "the bundle's detectors read the change since the step before; this data set "
                     "(older than version 3) has no previous frames");
  // The paper's figures are on clean and attacked frames; the extra
  // negatives a data set may add (--benign-samples, --after-attack-samples)
  // are scored apart, by kind.
  std::vector<std::size_t> train, test;
  std::map<int, std::vector<std::size_t>> extra_test;
  for (std::size_t i = 0; i < d.size(); ++i) {
    if (d.benign[i] != kCleanFlight) {
      if (d.split[i] == kSplitTest) extra_test[d.benign[i]].push_back(i);
      continue;
    }
    (d.split[i] == kSplitTest ? test : train).push_back(i);
  }
  // Each frame is judged at the threshold of the detector that watches its agent.
  auto thresholds_of = [&](const std::vector<std::size_t>& rows) {
    std::vector<double> t;
    for (const std::size_t i : rows) t.push_back(b.detector_threshold(d.agent[i]));
    return t;
  };
  const std::vector<double> thr_train = thresholds_of(train), thr_test = thresholds_of(test);
  const std::vector<float> pt = predict_rows(b, dets, d, train);
  const std::vector<float> pe = predict_rows(b, dets, d, test);
  const std::vector<float> yt = detector_labels(d, train), ye = detector_labels(d, test);
  const BinaryMetrics mt = binary_metrics(pt, yt, thr_train);
  const BinaryMetrics me = binary_metrics(pe, ye, thr_test);
  // A bundle's threshold may be a false-alarm budget (docs/attacks-and-
  // detector.md); the sigmoid's midpoint is where the three kinds compare.
  const BinaryMetrics mt_half = binary_metrics(pt, yt, 0.5);
  const BinaryMetrics me_half = binary_metrics(pe, ye, 0.5);

  // Test accuracy per eps / clean and per agent.
  std::map<std::string, std::pair<int, int>> by_eps, by_agent;
  for (std::size_t k = 0; k < test.size(); ++k) {
    const std::size_t i = test[k];
    const bool ok = (pe[k] > thr_test[k]) == (d.attacked[i] != 0);
    auto& e = by_eps[d.attacked[i] != 0 ? fmt::format("{:g}", d.eps_255[i]) : "clean"];
    e.first += ok;
    ++e.second;
    auto& a = by_agent[fmt::format("agent{}", d.agent[i])];
    a.first += ok;
    ++a.second;
  }
  for (const auto& [kind, rows] : extra_test) {
    const std::vector<float> pb = predict_rows(b, dets, d, rows);
    const std::vector<double> tb = thresholds_of(rows);
    auto& e = by_eps[clean_kind_name(kind)];
    for (std::size_t k = 0; k < pb.size(); ++k) e.first += pb[k] > tb[k] ? 0 : 1;
    e.second = static_cast<int>(pb.size());
  }
  auto acc = [](const std::map<std::string, std::pair<int, int>>& m) {
    nlohmann::json j = nlohmann::json::object();
    for (const auto& [k, v] : m)
      j[k] = {{"accuracy", static_cast<double>(v.first) / v.second}, {"n", v.second}};
    return j;
  };
  std::vector<double> thresholds;
  for (const nn::DetectorModel& m : b.detectors) thresholds.push_back(m.threshold);
  nlohmann::json r = {{"table", 5},
                      {"bundle", bundle_dir.string()},
                      {"data", data_dir.string()},
                      {"thresholds", thresholds},
                      {"detectors", b.detector_per_agent() ? "per_agent" : "shared"},
                      {"paper", {{"train_accuracy", 0.9689}, {"test_accuracy", 0.9716}}},
                      {"ours",
                       {{"train_accuracy", mt.accuracy},
                        {"test_accuracy", me.accuracy},
                        {"train", mt.to_json()},
                        {"test", me.to_json()},
                        {"train_at_half", mt_half.to_json()},
                        {"test_at_half", me_half.to_json()},
                        {"test_per_eps", acc(by_eps)},
                        {"test_per_agent", acc(by_agent)}}}};
  const std::filesystem::path rep = data_dir / "detector_report.json";
  if (std::filesystem::exists(rep)) {
    std::ifstream in(rep);
    const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
    if (j.is_discarded()) throw InputError(rep.string(), "", "not JSON");
    r["shared_test"] = j.at("shared").at("test");
    r["per_agent_test"] = j.at("per_agent").at("pooled_test");
    r["raw_features_test"] = j.at("raw_features").at("test");
    r["choice"] = j.at("choice");
    r["fit"] = {{"epochs", j.at("shared").at("fit").at("epochs")},
                {"best_epoch", j.at("shared").at("fit").at("best_epoch")},
                {"stopped", j.at("shared").at("fit").at("stopped")},
                {"seconds", j.at("shared").at("fit").at("seconds")}};
  }
  return r;
}

std::string table5_markdown(const nlohmann::json& r) {
  const auto& o = r["ours"];
  auto pct = [](double v) { return fmt::format("{:.2f} %", 100 * v); };
  std::string s = "## Table 5: detector accuracy on the SHAP data set\n\n";
  const bool per_agent = r.value("detectors", "shared") == "per_agent";
  s += per_agent ? "The bundle's detectors: one per agent, each on its agent's frames.\n\n"
                 : "The bundle's detector: one for all agents.\n\n";
  s += "| | paper | ours |\n|---|---|---|\n";
  const auto thr = r["thresholds"].get<std::vector<double>>();
  const bool at_half = std::all_of(thr.begin(), thr.end(), [](double t) { return t == 0.5; });
  std::string thr_text;
  for (const double t : thr) thr_text += fmt::format("{}{:.4g}", thr_text.empty() ? "" : " / ", t);
  const std::string at =
      at_half ? ""
              : fmt::format(" at the bundle's threshold{} {}", thr.size() > 1 ? "s" : "", thr_text);
  s += fmt::format("| training accuracy{} | 96.89 % | {} (n = {}) |\n", at,
                   pct(o["train_accuracy"].get<double>()), o["train"]["n"].get<int>());
  s += fmt::format("| test accuracy{} | 97.16 % | {} (n = {}) |\n", at,
                   pct(o["test_accuracy"].get<double>()), o["test"]["n"].get<int>());
  if (!at_half && o.contains("test_at_half"))
    s += fmt::format("| training / test accuracy at 0.5 | 96.89 / 97.16 % | {} / {} |\n",
                     pct(o["train_at_half"]["accuracy"].get<double>()),
                     pct(o["test_at_half"]["accuracy"].get<double>()));
  s += fmt::format("| test AUROC | - | {:.4f} |\n", o["test"]["auroc"].get<double>());
  s += fmt::format("| test TPR at 1 % FPR | - | {} |\n",
                   pct(o["test"]["tpr_at_1pct_fpr"].get<double>()));
  s += fmt::format("| test TPR / FPR at the threshold{} {} | - | {} / {} |\n",
                   thr.size() > 1 ? "s" : "", thr_text, pct(o["test"]["tpr"].get<double>()),
                   pct(o["test"]["fpr"].get<double>()));
  if (r.contains("raw_features_test")) {
    // Both kinds as trained on this data set (the bundle holds one of them).
    if (r.contains("shared_test"))
      s += fmt::format("| test accuracy at 0.5, one detector for all agents{} | - | {} |\n",
                       per_agent ? "" : " (the bundle's)",
                       pct(r["shared_test"]["accuracy"].get<double>()));
    s += fmt::format("| test accuracy at 0.5, one detector per agent{} | - | {} |\n",
                     per_agent ? " (the bundle's)" : "",
                     pct(r["per_agent_test"]["accuracy"].get<double>()));
    s += fmt::format(
        "| test accuracy at 0.5, raw 16 features (baseline) | - | {} (AUROC {:.4f}) |\n",
        pct(r["raw_features_test"]["accuracy"].get<double>()),
        r["raw_features_test"]["auroc"].get<double>());
  }
  s += "\nTest accuracy per eps (attacked frames: the share detected) and on clean frames:\n\n";
  s += "| frames | n | accuracy |\n|---|---|---|\n";
  // JSON keeps its keys in text order ("10" before "5"): rows go by eps, clean last.
  std::vector<std::string> keys;
  for (const auto& [k, v] : o["test_per_eps"].items()) keys.push_back(k);
  const auto rank = [](const std::string& k) {
    return k == "clean" ? 1e9 : k == "benign" ? 2e9 : k == "after_attack" ? 3e9 : std::stod(k);
  };
  std::sort(keys.begin(), keys.end(),
            [&](const std::string& a, const std::string& b) { return rank(a) < rank(b); });
  for (const std::string& k : keys) {
    const auto& v = o["test_per_eps"][k];
    s += fmt::format("| {} | {} | {} |\n",
                     k == "clean"    ? "clean"
                     : k == "benign" ? "clean, benign perturbation (not in the accuracies above)"
                     : k == "after_attack" ? "clean, after an attack (not in the accuracies above)"
                                           : "eps " + k + "/255",
                     v["n"].get<int>(), pct(v["accuracy"].get<double>()));
  }
  s += "\n| agent | n | test accuracy |\n|---|---|---|\n";
  for (const auto& [k, v] : o["test_per_agent"].items())
    s += fmt::format("| {} | {} | {} |\n", k, v["n"].get<int>(), pct(v["accuracy"].get<double>()));
  return s;
}

}  // namespace jezero::trainer
