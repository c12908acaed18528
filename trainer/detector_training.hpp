#pragma once
// The LSTM attack detector (paper Sec. 3.4.2, 4.2): trained on the SHAP data
// set with Adadelta, batch 256, learning rate 1e-3 decayed exponentially per
// epoch, early stopping on a validation loss (flights held out of the
// training split). Inputs are standardised per feature for training; the
// standardisation is folded into the LSTM's input weights and bias, so the
// exported network reads raw SHAP values. Also: one detector per agent, and a
// baseline on the raw 16 features (one LSTM step) to show what SHAP adds.
#include <cstdint>
#include <filesystem>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "nn/arch.hpp"
#include "nn/networks.hpp"
#include "sim/scenario.hpp"
#include "trainer/shap_dataset.hpp"

namespace jezero::trainer {

enum class DetectorInput {
  kShap,  // the A x F SHAP matrix, A LSTM steps (the paper's detector)
  kRaw,   // the F raw features, one LSTM step (the baseline)
};

// Columns of the network input for the given frames: (A F) x n or F x n;
// with_change, each column then continues with the change of those values
// since the frame before (ShapDataset::shap_prev, raw_prev), so the LSTM
// reads 2 A (or 2) steps. with_change needs d.has_previous().
nn::Mat<float> detector_inputs(const ShapDataset& d, const std::vector<std::size_t>& rows,
                               DetectorInput input, bool with_change = false);
std::vector<float> detector_labels(const ShapDataset& d, const std::vector<std::size_t>& rows);

struct DetectorTrainOptions {
  int batch = 256;
  double learning_rate = 1e-3;
  double lr_decay_per_epoch = 0.999;
  int max_epochs = 10000;
  int patience_epochs = 50;
  double max_minutes = 1e9;
  double rho = 0.9;
  double eps = 1e-6;
  double weight_decay = 0.0;     // L2, added to each gradient
  double input_noise = 0.0;      // std of the noise on standardised training inputs
  bool balance_classes = false;  // each class weighs half of the losses
  std::uint64_t seed = 1;
  static DetectorTrainOptions from(const sim::DetectorParams& p);
};

struct DetectorFit {
  nn::Detector<float> net;  // the best epoch's weights, standardisation folded in
  int epochs = 0;
  int best_epoch = 0;
  double best_val_loss = 0.0;
  double seconds = 0.0;
  std::string stopped;  // "patience", "max_epochs" or "time"
  std::vector<double> train_loss, val_loss;
};

DetectorFit fit_detector(const nn::ArchSpec& arch, int steps, const nn::Mat<float>& x_train,
                         const std::vector<float>& y_train, const nn::Mat<float>& x_val,
                         const std::vector<float>& y_val, const DetectorTrainOptions& options);

std::vector<float> predict(nn::Detector<float>& net, const nn::Mat<float>& x);

struct BinaryMetrics {
  int n = 0;
  double accuracy = 0;      // Eq. 26 at the threshold
  double tpr = 0, fpr = 0;  // at the threshold
  double auroc = 0;
  double tpr_at_1pct_fpr = 0;  // the best TPR with FPR <= 1 %
  nlohmann::json to_json() const;
};
BinaryMetrics binary_metrics(const std::vector<float>& p, const std::vector<float>& y,
                             double threshold);
// The same with frame i judged at thresholds[i] (each frame at the threshold
// of the detector that saw it); the ROC figures do not depend on it.
BinaryMetrics binary_metrics(const std::vector<float>& p, const std::vector<float>& y,
                             const std::vector<double>& thresholds);

// Which detectors the detector stage exports: the better on validation
// (kAuto), or the one asked for.
enum class DetectorExport { kAuto, kShared, kPerAgent };
DetectorExport detector_export_from(const std::string& name);  // "auto", "shared", "per-agent"
const char* detector_export_name(DetectorExport e);

// The detector stage: reads dataset.bin from data_dir, trains the shared
// detector, the per-agent detectors and the raw-feature baseline, writes
// data_dir/detector_report.json, and rewrites the bundle with the chosen
// detectors (the folder swapped atomically). Returns the report.
nlohmann::json train_detectors(const sim::Scenario& sc, const std::filesystem::path& data_dir,
                               const std::filesystem::path& bundle_dir,
                               const std::string& command_line,
                               DetectorExport choose = DetectorExport::kAuto);

// Replaces the bundle's detectors with `nets`: one for every agent, or
// nets[k - 1] for agent k. Writes the new bundle next to it and swaps the
// folders, so a reader sees the old or the new bundle, whole. thresholds[k]
// is nets[k]'s alarm threshold; none given, each is the sigmoid's midpoint.
// alarm: the executive's rule on P (nn::Bundle's alarm_average_weight,
// alarm_at_least, alarm_of_last); reads_change: the nets read the SHAP rows
// and then their change (nn::Bundle's).
struct AlarmRule {
  double average_weight = 1.0;
  int at_least = 1, of_last = 1;
};
void export_detectors(const std::filesystem::path& bundle_dir,
                      const std::vector<nn::Detector<float>>& nets,
                      const std::map<std::string, double>& figures,
                      const std::vector<double>& thresholds = {}, const AlarmRule& alarm = {},
                      bool reads_change = false);

// The alarm threshold that lets at most `false_alarms` of the negatives'
// P(attack) values through (p > threshold): their nearest-rank quantile
// 1 - false_alarms, as table6's recovery threshold, clamped to
// [0.001, 0.999] so that it stays a probability the Q15 monitor can compare
// with; 0.5 when false_alarms is 0 or there are no negatives.
double threshold_for_false_alarms(const std::vector<float>& negatives, double false_alarms);

}  // namespace jezero::trainer
