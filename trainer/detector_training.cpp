#include "trainer/detector_training.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>

#include "common/atomic_file.hpp"
#include "common/input_error.hpp"
#include "common/progress.hpp"
#include "common/rng.hpp"
#include "common/stats.hpp"
#include "nn/bundle.hpp"
#include "nn/export.hpp"
#include "nn/optim.hpp"

namespace jezero::trainer {

nn::Mat<float> detector_inputs(const ShapDataset& d, const std::vector<std::size_t>& rows,
                               DetectorInput input, bool with_change) {
  const int w = input == DetectorInput::kShap ? d.width() : d.features;
  const std::vector<float>& src = input == DetectorInput::kShap ? d.shap : d.raw;
  const std::vector<float>& prev = input == DetectorInput::kShap ? d.shap_prev : d.raw_prev;
  if (with_change && !d.has_previous())
    throw std::invalid_argument("detector_inputs: the data set has no previous frames");
  nn::Mat<float> x(with_change ? 2 * w : w, static_cast<Eigen::Index>(rows.size()));
  for (std::size_t c = 0; c < rows.size(); ++c) {
    const std::size_t at = rows[c] * static_cast<std::size_t>(w);
    nn::detector_input(src.data() + at, with_change ? prev.data() + at : nullptr,
                       static_cast<std::size_t>(w), with_change,
                       x.col(static_cast<Eigen::Index>(c)).data());
  }
  return x;
}

std::vector<float> detector_labels(const ShapDataset& d, const std::vector<std::size_t>& rows) {
  std::vector<float> y;
  y.reserve(rows.size());
  for (std::size_t r : rows) y.push_back(d.attacked[r] != 0 ? 1.0f : 0.0f);
  return y;
}

DetectorTrainOptions DetectorTrainOptions::from(const sim::DetectorParams& p) {
  DetectorTrainOptions o;
  o.batch = p.batch;
  o.learning_rate = p.learning_rate;
  o.lr_decay_per_epoch = p.lr_decay_per_epoch;
  o.max_epochs = p.max_epochs;
  o.patience_epochs = p.patience_epochs;
  o.max_minutes = p.max_train_minutes;
  o.rho = p.adadelta_rho;
  o.eps = p.adadelta_eps;
  o.weight_decay = p.weight_decay;
  o.input_noise = p.input_noise;
  o.balance_classes = p.class_weights == "balanced";
  o.seed = p.seed;
  return o;
}

namespace {

// The loss weight of a negative and of a positive: 1 and 1, or, balanced,
// n / (2 n_class) each, so that each class weighs half of the mean.
struct ClassWeights {
  double negative = 1.0, positive = 1.0;
  double of(float y) const { return y > 0.5f ? positive : negative; }
};

ClassWeights class_weights(const std::vector<float>& y, bool balance) {
  ClassWeights w;
  if (!balance) return w;
  const auto pos =
      static_cast<double>(std::count_if(y.begin(), y.end(), [](float v) { return v > 0.5f; }));
  const double n = static_cast<double>(y.size()), neg = n - pos;
  if (pos > 0 && neg > 0) {
    w.positive = n / (2.0 * pos);
    w.negative = n / (2.0 * neg);
  }
  return w;
}

double bce(const nn::Mat<float>& p, const float* y, Eigen::Index n, const ClassWeights& w) {
  double s = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    const double q = std::clamp(static_cast<double>(p(0, i)), 1e-7, 1.0 - 1e-7);
    s -= w.of(y[i]) * (y[i] > 0.5f ? std::log(q) : std::log(1.0 - q));
  }
  return s;
}

double mean_loss(nn::Detector<float>& net, const nn::Mat<float>& x, const std::vector<float>& y,
                 const ClassWeights& w) {
  nn::Detector<float>::Pass pass;
  double s = 0;
  const Eigen::Index chunk = 4096;
  for (Eigen::Index c = 0; c < x.cols(); c += chunk) {
    const Eigen::Index n = std::min(chunk, x.cols() - c);
    s += bce(net.forward(x.middleCols(c, n), pass), y.data() + c, n, w);
  }
  return s / static_cast<double>(std::max<Eigen::Index>(1, x.cols()));
}

}  // namespace

DetectorFit fit_detector(const nn::ArchSpec& arch, int steps, const nn::Mat<float>& x_train,
                         const std::vector<float>& y_train, const nn::Mat<float>& x_val,
                         const std::vector<float>& y_val, const DetectorTrainOptions& o) {
  const auto t0 = std::chrono::steady_clock::now();
  const Eigen::Index F = x_train.rows() / steps;
  if (F * steps != x_train.rows() || x_train.cols() == 0)
    throw std::invalid_argument("fit_detector: input rows do not match the steps");
  // Per-feature standardisation, pooled over the steps.
  Eigen::VectorXd mean = Eigen::VectorXd::Zero(F), sq = Eigen::VectorXd::Zero(F);
  for (Eigen::Index c = 0; c < x_train.cols(); ++c)
    for (int s = 0; s < steps; ++s)
      for (Eigen::Index f = 0; f < F; ++f) {
        const double v = x_train(s * F + f, c);
        mean(f) += v;
        sq(f) += v * v;
      }
  const double n = static_cast<double>(x_train.cols()) * steps;
  mean /= n;
  Eigen::VectorXd sd = (sq / n - mean.cwiseProduct(mean)).cwiseMax(0.0).cwiseSqrt();
  for (Eigen::Index f = 0; f < F; ++f) sd(f) = sd(f) > 1e-12 ? sd(f) : 1.0;
  auto standardise = [&](const nn::Mat<float>& x) {
    nn::Mat<float> z(x.rows(), x.cols());
    for (Eigen::Index c = 0; c < x.cols(); ++c)
      for (int s = 0; s < steps; ++s)
        for (Eigen::Index f = 0; f < F; ++f)
          z(s * F + f, c) = static_cast<float>((x(s * F + f, c) - mean(f)) / sd(f));
    return z;
  };
  const nn::Mat<float> zt = standardise(x_train), zv = standardise(x_val);

  nn::ArchSpec a = arch;
  a.extractor_dense.back() = static_cast<int>(F);
  DetectorFit fit;
  nn::Detector<float> net(a);
  nn::Rng init_rng(o.seed);
  net.init(init_rng);
  std::vector<nn::ParamRef<float>> params;
  net.params(params);
  nn::Adadelta<float> opt(params, {o.learning_rate, o.rho, o.eps});
  nn::Detector<float> best = net;
  const ClassWeights w_train = class_weights(y_train, o.balance_classes),
                     w_val = class_weights(y_val, o.balance_classes);
  fit.best_val_loss = mean_loss(net, zv, y_val, w_val);
  Rng rng(o.seed ^ 0xD37EC7ULL), noise_rng(o.seed ^ 0x9015EULL);
  std::vector<Eigen::Index> order(static_cast<std::size_t>(zt.cols()));
  std::iota(order.begin(), order.end(), Eigen::Index{0});
  nn::Detector<float>::Pass pass;
  nn::Mat<float> xb, dp;
  std::vector<float> yb;
  double lr = o.learning_rate;
  int since_best = 0;
  fit.stopped = "max_epochs";
  Progress progress("detector training", o.max_epochs, "epochs");
  for (int epoch = 1; epoch <= o.max_epochs; ++epoch) {
    for (std::size_t i = order.size(); i > 1; --i)
      std::swap(order[i - 1], order[static_cast<std::size_t>(rng.uniform() * i)]);
    double train_loss = 0;
    for (std::size_t b0 = 0; b0 < order.size(); b0 += static_cast<std::size_t>(o.batch)) {
      const std::size_t B = std::min(order.size() - b0, static_cast<std::size_t>(o.batch));
      xb.resize(zt.rows(), static_cast<Eigen::Index>(B));
      yb.resize(B);
      for (std::size_t k = 0; k < B; ++k) {
        xb.col(static_cast<Eigen::Index>(k)) = zt.col(order[b0 + k]);
        yb[k] = y_train[static_cast<std::size_t>(order[b0 + k])];
      }
      // Noise on the inputs, drawn only when asked, so that a detector
      // trained without it keeps its random stream.
      if (o.input_noise > 0)
        for (Eigen::Index c = 0; c < xb.cols(); ++c)
          for (Eigen::Index r = 0; r < xb.rows(); ++r)
            xb(r, c) += static_cast<float>(o.input_noise * noise_rng.normal());
      const nn::Mat<float>& p = net.forward(xb, pass);
      train_loss += bce(p, yb.data(), static_cast<Eigen::Index>(B), w_train);
      // d mean BCE / dp; the sigmoid's backward multiplies by p (1 - p).
      dp.resize(1, static_cast<Eigen::Index>(B));
      for (std::size_t k = 0; k < B; ++k) {
        const double q = p(0, static_cast<Eigen::Index>(k));
        const double denom = std::max(q * (1.0 - q), 1e-12);
        dp(0, static_cast<Eigen::Index>(k)) =
            static_cast<float>(w_train.of(yb[k]) * (q - yb[k]) / denom / static_cast<double>(B));
      }
      nn::zero_grads(params);
      net.backward(pass, dp);
      if (o.weight_decay > 0)
        for (const nn::ParamRef<float>& q : params)
          *q.grad += static_cast<float>(o.weight_decay) * *q.value;
      opt.step();
    }
    fit.train_loss.push_back(train_loss / static_cast<double>(order.size()));
    fit.val_loss.push_back(mean_loss(net, zv, y_val, w_val));
    fit.epochs = epoch;
    if (fit.val_loss.back() < fit.best_val_loss) {
      fit.best_val_loss = fit.val_loss.back();
      fit.best_epoch = epoch;
      best = net;
      since_best = 0;
    } else if (++since_best >= o.patience_epochs) {
      fit.stopped = "patience";
      break;
    }
    lr *= o.lr_decay_per_epoch;
    opt.set_lr(lr);
    progress.update(epoch, fmt::format("train loss {:.4f}, validation {:.4f} (best {:.4f} at {})",
                                       fit.train_loss.back(), fit.val_loss.back(),
                                       fit.best_val_loss, fit.best_epoch));
    const double minutes =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / 60.0;
    if (minutes >= o.max_minutes) {
      fit.stopped = "time";
      break;
    }
  }
  progress.finish(fmt::format("stopped ({}) after {} epochs, best validation loss {:.4f} at {}",
                              fit.stopped, fit.epochs, fit.best_val_loss, fit.best_epoch));
  // Fold the standardisation into the LSTM's input weights and bias:
  // W ((x - m) / s) + Wb = (W / s) x + (Wb - (W / s) m).
  for (Eigen::Index f = 0; f < F; ++f) best.lstm.W.col(f) /= static_cast<float>(sd(f));
  best.lstm.Wb -= best.lstm.W * mean.cast<float>();
  fit.net = std::move(best);
  fit.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return fit;
}

std::vector<float> predict(nn::Detector<float>& net, const nn::Mat<float>& x) {
  std::vector<float> p(static_cast<std::size_t>(x.cols()));
  nn::Detector<float>::Pass pass;
  const Eigen::Index chunk = 4096;
  for (Eigen::Index c = 0; c < x.cols(); c += chunk) {
    const Eigen::Index n = std::min(chunk, x.cols() - c);
    const nn::Mat<float>& q = net.forward(x.middleCols(c, n), pass);
    for (Eigen::Index i = 0; i < n; ++i) p[static_cast<std::size_t>(c + i)] = q(0, i);
  }
  return p;
}

nlohmann::json BinaryMetrics::to_json() const {
  return {{"n", n},     {"accuracy", accuracy}, {"tpr", tpr},
          {"fpr", fpr}, {"auroc", auroc},       {"tpr_at_1pct_fpr", tpr_at_1pct_fpr}};
}

BinaryMetrics binary_metrics(const std::vector<float>& p, const std::vector<float>& y,
                             double threshold) {
  return binary_metrics(p, y, std::vector<double>(p.size(), threshold));
}

BinaryMetrics binary_metrics(const std::vector<float>& p, const std::vector<float>& y,
                             const std::vector<double>& thresholds) {
  if (y.size() != p.size() || thresholds.size() != p.size())
    throw std::invalid_argument("binary_metrics: p, y and thresholds differ in length");
  BinaryMetrics m;
  m.n = static_cast<int>(p.size());
  double pos = 0, neg = 0, tp = 0, fp = 0, correct = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const bool alarm = p[i] > thresholds[i], attack = y[i] > 0.5f;
    (attack ? pos : neg) += 1;
    if (alarm && attack) ++tp;
    if (alarm && !attack) ++fp;
    if (alarm == attack) ++correct;
  }
  m.accuracy = p.empty() ? 0.0 : correct / static_cast<double>(p.size());
  m.tpr = pos > 0 ? tp / pos : 0.0;
  m.fpr = neg > 0 ? fp / neg : 0.0;
  if (pos == 0 || neg == 0) return m;
  // ROC by sorting on the score, ties taken together.
  std::vector<std::size_t> idx(p.size());
  std::iota(idx.begin(), idx.end(), std::size_t{0});
  std::sort(idx.begin(), idx.end(), [&](std::size_t a, std::size_t b) { return p[a] > p[b]; });
  double tps = 0, fps = 0, auc = 0, prev_tpr = 0, prev_fpr = 0;
  for (std::size_t i = 0; i < idx.size();) {
    std::size_t j = i;
    while (j < idx.size() && p[idx[j]] == p[idx[i]]) {
      (y[idx[j]] > 0.5f ? tps : fps) += 1;
      ++j;
    }
    const double tpr = tps / pos, fpr = fps / neg;
    auc += (fpr - prev_fpr) * (tpr + prev_tpr) / 2;
    if (fpr <= 0.01) m.tpr_at_1pct_fpr = std::max(m.tpr_at_1pct_fpr, tpr);
    prev_tpr = tpr;
    prev_fpr = fpr;
    i = j;
  }
  m.auroc = auc;
  return m;
}

DetectorExport detector_export_from(const std::string& name) {
  if (name == "auto") return DetectorExport::kAuto;
  if (name == "shared") return DetectorExport::kShared;
  if (name == "per-agent") return DetectorExport::kPerAgent;
  throw std::invalid_argument("detector export '" + name + "': expected auto, shared or per-agent");
}

const char* detector_export_name(DetectorExport e) {
  switch (e) {
    case DetectorExport::kShared:
      return "shared";
    case DetectorExport::kPerAgent:
      return "per-agent";
    default:
      return "auto";
  }
}

double threshold_for_false_alarms(const std::vector<float>& negatives, double false_alarms) {
  if (!(false_alarms > 0.0) || negatives.empty()) return 0.5;
  return std::clamp(quantile({negatives.begin(), negatives.end()}, 1.0 - false_alarms), 0.001,
                    0.999);
}

void export_detectors(const std::filesystem::path& bundle_dir,
                      const std::vector<nn::Detector<float>>& nets,
                      const std::map<std::string, double>& figures,
                      const std::vector<double>& thresholds, const AlarmRule& alarm,
                      bool reads_change) {
  nn::Bundle b = nn::read_bundle(bundle_dir);
  b.detector_reads_change = reads_change;
  if (nets.size() != 1 && nets.size() != b.agents.size())
    throw std::invalid_argument("export_detectors: one detector, or one per agent");
  if (!thresholds.empty() && thresholds.size() != nets.size())
    throw std::invalid_argument("export_detectors: one threshold per detector");
  b.detectors.clear();
  for (std::size_t k = 0; k < nets.size(); ++k) {
    const std::string name = nn::detector_name(k, nets.size());
    b.detectors.push_back({name + ".onnx", nn::detector_graph(nets[k], name, b.detector_steps()),
                           thresholds.empty() ? 0.5 : thresholds[k]});
  }
  for (const auto& [k, v] : figures) b.training.evaluation[k] = v;
  b.alarm_average_weight = alarm.average_weight;
  b.alarm_at_least = alarm.at_least;
  b.alarm_of_last = alarm.of_last;
  const std::filesystem::path dir = std::filesystem::absolute(bundle_dir).lexically_normal();
  const std::filesystem::path fresh = dir.string() + ".new", old = dir.string() + ".old";
  std::filesystem::remove_all(fresh);
  std::filesystem::remove_all(old);
  nn::write_bundle(fresh, b);
  nn::read_bundle(fresh);  // refuse to swap in anything the reader refuses
  std::filesystem::rename(dir, old);
  std::filesystem::rename(fresh, dir);
  std::filesystem::remove_all(old);
}

namespace {

struct Split {
  std::vector<std::size_t> fit, val, test;
};

// Validation flights: a fixed share of the training split's flights.
Split split_rows(const ShapDataset& d, double validation_fraction, std::uint64_t seed, int agent) {
  Split s;
  for (std::size_t i = 0; i < d.size(); ++i) {
    if (agent > 0 && d.agent[i] != agent) continue;
    if (d.split[i] == kSplitTest) {
      s.test.push_back(i);
      continue;
    }
    Rng r(seed * 0x2545F4914F6CDD1DULL + static_cast<std::uint64_t>(d.flight[i]));
    (r.uniform() < validation_fraction ? s.val : s.fit).push_back(i);
  }
  return s;
}

struct Trained {
  DetectorFit fit;
  std::vector<float> p_train, p_val, p_test;
};

// The test frames the paper's figure is on (clean and attacked; not the
// benign or after-attack negatives), appended with their labels.
void append_paper_test(const ShapDataset& d, const Split& s, const Trained& t,
                       std::vector<float>& p, std::vector<float>& y) {
  for (std::size_t k = 0; k < s.test.size(); ++k) {
    if (d.benign[s.test[k]] != 0) continue;
    p.push_back(t.p_test[k]);
    y.push_back(d.attacked[s.test[k]] != 0 ? 1.0f : 0.0f);
  }
}

Trained train_one(const ShapDataset& d, const Split& s, DetectorInput input, bool with_change,
                  const nn::ArchSpec& arch, const DetectorTrainOptions& o) {
  const int steps = (input == DetectorInput::kShap ? d.actions : 1) * (with_change ? 2 : 1);
  Trained t;
  const nn::Mat<float> x_fit = detector_inputs(d, s.fit, input, with_change),
                       x_val = detector_inputs(d, s.val, input, with_change);
  t.fit = fit_detector(arch, steps, x_fit, detector_labels(d, s.fit), x_val,
                       detector_labels(d, s.val), o);
  t.p_train = predict(t.fit.net, x_fit);
  t.p_val = predict(t.fit.net, x_val);
  t.p_test = predict(t.fit.net, detector_inputs(d, s.test, input, with_change));
  return t;
}

struct Watched {
  std::vector<float> p_val, y_val, p_test, y_test;
  std::vector<int> kind_val;  // the clean kind of each validation frame (attacked: -1)
};

nlohmann::json fit_json(const DetectorFit& f) {
  return {{"epochs", f.epochs},           {"best_epoch", f.best_epoch},
          {"stopped", f.stopped},         {"best_validation_loss", f.best_val_loss},
          {"seconds", f.seconds},         {"train_loss", f.train_loss},
          {"validation_loss", f.val_loss}};
}

// Test accuracy per eps (attacked frames: TPR), on clean frames (1 - FPR) and
// on the benign negatives, if any (1 - their false-alarm rate).
nlohmann::json per_eps(const ShapDataset& d, const std::vector<std::size_t>& rows,
                       const std::vector<float>& p, double threshold) {
  std::map<std::string, std::pair<int, int>> c;  // correct, total
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const std::size_t i = rows[k];
    const bool attack = d.attacked[i] != 0, alarm = p[k] > threshold;
    auto& e =
        c[attack ? fmt::format("{:g}", d.eps_255[i]) : std::string(clean_kind_name(d.benign[i]))];
    e.first += alarm == attack ? 1 : 0;
    ++e.second;
  }
  nlohmann::json j = nlohmann::json::object();
  for (const auto& [k, v] : c)
    j[k] = {{"accuracy", static_cast<double>(v.first) / v.second}, {"n", v.second}};
  return j;
}

}  // namespace

nlohmann::json train_detectors(const sim::Scenario& sc, const std::filesystem::path& data_dir,
                               const std::filesystem::path& bundle_dir,
                               const std::string& command_line, DetectorExport choose) {
  const ShapDataset d = read_shap_file(data_dir / "dataset.bin");
  const bool change = sc.detector.input == "shap_and_change";
  if (change && !d.has_previous())
    throw InputError((data_dir / "dataset.bin").string(), "format",
                     "[detector] input = \"shap_and_change\" needs each frame's previous one "
                     "(a data set of version 3, JZSHAP03); this file is older: make it again with "
                     "--stage data in another --data folder");
  const nn::Bundle bundle = nn::read_bundle(bundle_dir);
  const DetectorTrainOptions o = DetectorTrainOptions::from(sc.detector);
  // The three kinds are compared at the sigmoid's midpoint; the exported
  // threshold is set afterwards from the chosen kind's validation frames.
  const double thr = 0.5;
  nlohmann::json report = {{"format", "jezero-detector-report"},
                           {"command", command_line},
                           {"data", data_dir.string()},
                           {"bundle", bundle_dir.string()},
                           {"threshold", thr},
                           {"input", sc.detector.input},
                           {"class_weights", sc.detector.class_weights}};
  // "test" is on clean and attacked frames, as the paper's (and Table 5's)
  // figures; the benign negatives of the test split, if any, only in
  // test_per_eps.
  auto metrics = [&](const Trained& t, const Split& s) {
    std::vector<float> p, y;
    append_paper_test(d, s, t, p, y);
    return nlohmann::json{
        {"train", binary_metrics(t.p_train, detector_labels(d, s.fit), thr).to_json()},
        {"validation", binary_metrics(t.p_val, detector_labels(d, s.val), thr).to_json()},
        {"test", binary_metrics(p, y, thr).to_json()},
        {"test_per_eps", per_eps(d, s.test, t.p_test, thr)},
        {"fit", fit_json(t.fit)}};
  };

  // A detector's frames its threshold is read on (validation) and judged on
  // (the paper's test: clean and attacked).
  auto watch_of = [&](const Split& s, const Trained& t) {
    Watched w{t.p_val, detector_labels(d, s.val), {}, {}, {}};
    for (const std::size_t i : s.val) w.kind_val.push_back(d.attacked[i] != 0 ? -1 : d.benign[i]);
    append_paper_test(d, s, t, w.p_test, w.y_test);
    return w;
  };

  // One detector for all agents.
  spdlog::info("detector: shared, SHAP input");
  const Split all = split_rows(d, sc.detector.validation_fraction, sc.detector.seed, 0);
  const Trained shared = train_one(d, all, DetectorInput::kShap, change, bundle.arch, o);
  report["shared"] = metrics(shared, all);

  // One per agent, each with a third of the time; judged on the pooled frames.
  std::vector<float> pooled_val, y_val, pooled_test, y_test;
  std::vector<Watched> agent_watch;
  nlohmann::json per_agent = nlohmann::json::object();
  std::vector<nn::Detector<float>> per_agent_nets;
  DetectorTrainOptions oa = o;
  oa.max_minutes = o.max_minutes / static_cast<double>(bundle.agents.size());
  for (const nn::AgentModel& m : bundle.agents) {
    const Split s = split_rows(d, sc.detector.validation_fraction, sc.detector.seed, m.index);
    if (s.fit.empty() || s.val.empty() || s.test.empty()) {
      per_agent[fmt::format("agent{}", m.index)] = "too few frames";
      continue;
    }
    spdlog::info("detector: agent {} only, SHAP input", m.index);
    const Trained t = train_one(d, s, DetectorInput::kShap, change, bundle.arch, oa);
    per_agent[fmt::format("agent{}", m.index)] = metrics(t, s);
    pooled_val.insert(pooled_val.end(), t.p_val.begin(), t.p_val.end());
    agent_watch.push_back(watch_of(s, t));
    const Watched& w = agent_watch.back();
    y_val.insert(y_val.end(), w.y_val.begin(), w.y_val.end());
    // The test figure is on clean and attacked frames, as the shared one's.
    pooled_test.insert(pooled_test.end(), w.p_test.begin(), w.p_test.end());
    y_test.insert(y_test.end(), w.y_test.begin(), w.y_test.end());
    per_agent_nets.push_back(t.fit.net);
  }
  per_agent["pooled_validation"] = binary_metrics(pooled_val, y_val, thr).to_json();
  per_agent["pooled_test"] = binary_metrics(pooled_test, y_test, thr).to_json();
  report["per_agent"] = per_agent;

  // The raw-feature baseline.
  spdlog::info("detector: shared, raw-feature input (baseline)");
  const Trained raw = train_one(d, all, DetectorInput::kRaw, change, bundle.arch, o);
  report["raw_features"] = metrics(raw, all);

  // The choice, on validation accuracy (the test split stays unseen): one
  // per agent when they validate better. Their cost is flight ROM only
  // (about 45 kB per detector on the shipped widths, against 1.2 MB per
  // agent); each step still runs one LSTM.
  const double acc_shared = report["shared"]["validation"]["accuracy"].get<double>();
  const bool complete = per_agent_nets.size() == bundle.agents.size();
  const double acc_agents =
      complete ? per_agent["pooled_validation"]["accuracy"].get<double>() : 0.0;
  const bool agents_win = complete && acc_agents > acc_shared;
  if (choose == DetectorExport::kPerAgent && !complete)
    throw InputError((data_dir / "dataset.bin").string(), "agent",
                     "per-agent detectors asked for, but an agent has too few frames to train one");
  const bool export_agents =
      choose == DetectorExport::kPerAgent || (choose == DetectorExport::kAuto && agents_win);
  report["choice"] = {
      {"asked", detector_export_name(choose)},
      {"exported", export_agents ? "per_agent" : "shared"},
      {"validation_accuracy_shared", acc_shared},
      {"validation_accuracy_per_agent", acc_agents},
      {"per_agent_validates_better", agents_win},
      {"why", choose != DetectorExport::kAuto
                  ? std::string("asked for (--detectors ") + detector_export_name(choose) + ")"
              : agents_win ? std::string("one detector per agent validates better")
                           : std::string("one detector per agent does not validate better than "
                                         "one for all agents")}};
  // The exported thresholds: a false-alarm budget on each exported
  // detector's own validation negatives (clean, benign and after-attack
  // frames alike), so the test split and table6's flights stay unseen. Each
  // detector gets its own, so that the budget holds for each agent's frames
  // and none borrows another's (docs/attacks-and-detector.md).
  const std::vector<Watched>& exported_watch =
      export_agents ? agent_watch : std::vector<Watched>{watch_of(all, shared)};
  std::vector<double> alarm_thr;
  std::vector<float> p_val, y_val_exported, p_test, y_test_exported;
  std::vector<double> thr_val, thr_test;
  nlohmann::json per_detector = nlohmann::json::array();
  for (const Watched& w : exported_watch) {
    std::vector<float> negatives;
    std::map<int, std::vector<float>> of_kind;
    for (std::size_t k = 0; k < w.p_val.size(); ++k)
      if (w.y_val[k] < 0.5f) {
        negatives.push_back(w.p_val[k]);
        of_kind[w.kind_val[k]].push_back(w.p_val[k]);
      }
    const double pooled = threshold_for_false_alarms(negatives, sc.detector.threshold_false_alarms);
    // Each kind apart: none of them passes more than the budget, so a
    // rare kind (strong noise, a state an attack left) is not outvoted by
    // the many clean frames.
    double t = pooled;
    nlohmann::json kinds = nlohmann::json::object();
    for (const auto& [kind, p] : of_kind) {
      const double tk = threshold_for_false_alarms(p, sc.detector.threshold_false_alarms);
      kinds[clean_kind_name(kind)] = {{"threshold", tk}, {"negatives", p.size()}};
      if (sc.detector.threshold_negatives == "each_kind") t = std::max(t, tk);
    }
    alarm_thr.push_back(t);
    per_detector.push_back({{"threshold", t},
                            {"pooled_threshold", pooled},
                            {"each_kind", kinds},
                            {"validation_negatives", negatives.size()},
                            {"validation", binary_metrics(w.p_val, w.y_val, t).to_json()}});
    p_val.insert(p_val.end(), w.p_val.begin(), w.p_val.end());
    y_val_exported.insert(y_val_exported.end(), w.y_val.begin(), w.y_val.end());
    thr_val.insert(thr_val.end(), w.p_val.size(), t);
    p_test.insert(p_test.end(), w.p_test.begin(), w.p_test.end());
    y_test_exported.insert(y_test_exported.end(), w.y_test.begin(), w.y_test.end());
    thr_test.insert(thr_test.end(), w.p_test.size(), t);
  }
  nlohmann::json thr_j = {
      {"exported", alarm_thr},
      {"false_alarm_budget", sc.detector.threshold_false_alarms},
      {"negatives", sc.detector.threshold_negatives},
      {"rule", sc.detector.threshold_false_alarms > 0
                   ? "per detector, P(attack) above which at most the budget of its validation "
                     "negatives lie"
                   : "the sigmoid's midpoint"},
      {"per_detector", per_detector},
      {"alarm_average_weight", sc.detector.alarm_average_weight},
      {"alarm_k_of_n", {sc.detector.alarm_at_least, sc.detector.alarm_of_last}},
      {"validation", binary_metrics(p_val, y_val_exported, thr_val).to_json()},
      {"test", binary_metrics(p_test, y_test_exported, thr_test).to_json()}};
  report["exported_threshold"] = thr_j;
  const nlohmann::json& exported = export_agents ? per_agent : report["shared"];
  const char* test_key = export_agents ? "pooled_test" : "test";
  double train_acc = report["shared"]["train"]["accuracy"].get<double>();
  if (export_agents) {
    // The frame-weighted mean of the agents' training accuracies.
    double sum = 0.0, n = 0.0;
    for (const nn::AgentModel& m : bundle.agents) {
      const nlohmann::json& t = per_agent[fmt::format("agent{}", m.index)]["train"];
      sum += t["accuracy"].get<double>() * t["n"].get<double>();
      n += t["n"].get<double>();
    }
    train_acc = sum / n;
  }
  export_detectors(
      bundle_dir, export_agents ? per_agent_nets : std::vector{shared.fit.net},
      {{"detector_train_accuracy", train_acc},
       {"detector_test_accuracy", exported[test_key]["accuracy"]},
       {"detector_test_accuracy_at_threshold", thr_j["test"]["accuracy"]},
       {"detector_test_fpr_at_threshold", thr_j["test"]["fpr"]},
       {"detector_test_auroc", exported[test_key]["auroc"]}},
      alarm_thr,
      {sc.detector.alarm_average_weight, sc.detector.alarm_at_least, sc.detector.alarm_of_last},
      change);
  write_file_atomic(data_dir / "detector_report.json", report.dump(2) + "\n");
  spdlog::info(
      "detector: shared test accuracy {:.2f}% (train {:.2f}%), AUROC {:.4f}; per agent {:.2f}%; "
      "raw features {:.2f}%; exported {}, thresholds {:.4f}",
      100 * report["shared"]["test"]["accuracy"].get<double>(),
      100 * report["shared"]["train"]["accuracy"].get<double>(),
      report["shared"]["test"]["auroc"].get<double>(),
      complete ? 100 * per_agent["pooled_test"]["accuracy"].get<double>() : 0.0,
      100 * report["raw_features"]["test"]["accuracy"].get<double>(),
      report["choice"]["exported"].get<std::string>(), fmt::join(alarm_thr, " / "));
  return report;
}

}  // namespace jezero::trainer
