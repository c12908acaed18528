#include "trainer/estimator.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>

#include "common/progress.hpp"
#include "nn/optim.hpp"

namespace jezero::trainer {
namespace {

void shuffle(std::vector<int>& v, nn::Rng& rng) {
  for (std::size_t i = v.size(); i > 1; --i) {
    std::swap(v[i - 1], v[static_cast<std::size_t>(rng.next() % i)]);
  }
}

// splitmix64's finaliser: a fixed, well-mixed hash of a frame index.
std::uint64_t mix(std::uint64_t z) {
  z += 0x9E3779B97F4A7C15ULL;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

// Samples 0 .. data.samples() - 1 are data's, the rest pairs'.
class TwoSets {
 public:
  TwoSets(const FrameSet& data, const FrameSet* pairs) : data_(data), pairs_(pairs) {}
  void gather(const std::vector<int>& idx, nn::Mat<float>& ft, nn::Mat<float>& fp,
              nn::Mat<float>& y) {
    if (pairs_ == nullptr) {
      data_.gather(idx, ft, fp, &y);
      return;
    }
    a_.clear();
    b_.clear();
    for (int i : idx) (i < data_.samples() ? a_ : b_).push_back(i);
    if (b_.empty()) {
      data_.gather(a_, ft, fp, &y);
      return;
    }
    for (int& i : b_) i -= data_.samples();
    if (a_.empty()) {
      pairs_->gather(b_, ft, fp, &y);
      return;
    }
    data_.gather(a_, ta_, pa_, &ya_);
    pairs_->gather(b_, tb_, pb_, &yb_);
    const auto na = static_cast<Eigen::Index>(a_.size()), nb = static_cast<Eigen::Index>(b_.size());
    ft.resize(ta_.rows(), na + nb);
    fp.resize(pa_.rows(), na + nb);
    y.resize(ya_.rows(), na + nb);
    ft << ta_, tb_;
    fp << pa_, pb_;
    y << ya_, yb_;
  }

 private:
  const FrameSet& data_;
  const FrameSet* pairs_;
  std::vector<int> a_, b_;
  nn::Mat<float> ta_, pa_, ya_, tb_, pb_, yb_;
};

}  // namespace

void split_by_flight(const FrameSet& data, double validation_fraction, std::vector<int>& train,
                     std::vector<int>& val) {
  train.clear();
  val.clear();
  const auto threshold = static_cast<std::uint64_t>(std::clamp(validation_fraction, 0.0, 1.0) *
                                                    18446744073709551615.0);
  bool held = false;
  for (int i = 0; i < data.samples(); ++i) {
    const auto u = static_cast<std::size_t>(i);
    // Within a segment I_(t-k) was stored before I_(t-1); a new segment's
    // frames all come after the last one's.
    const bool starts = i == 0 || data.previous[u] > data.current[u - 1];
    if (starts) held = mix(static_cast<std::uint64_t>(data.current[u])) < threshold;
    (held ? val : train).push_back(i);
  }
  // A data set of one flight still reports a validation error.
  if (val.empty() && !train.empty()) {
    val.push_back(train.back());
    train.pop_back();
  }
}

EstimatorReport pretrain_estimator(nn::Extractor<float>& extractor, nn::Dense<float>& head,
                                   const FrameSet& data, const sim::TrainParams& p, int epochs,
                                   nn::Rng& rng, const std::string& what, const FrameSet* pairs) {
  EstimatorReport rep;
  std::vector<int> train, val, pair_train, pair_val;
  split_by_flight(data, p.estimator_validation_fraction, train, val);
  rep.train_samples = static_cast<int>(train.size());
  rep.validation_samples = static_cast<int>(val.size());
  if (pairs != nullptr && pairs->samples() > 0) {
    split_by_flight(*pairs, p.estimator_validation_fraction, pair_train, pair_val);
    for (int& i : pair_train) i += data.samples();
    for (int& i : pair_val) i += data.samples();
    rep.pair_train_samples = static_cast<int>(pair_train.size());
    rep.pair_validation_samples = static_cast<int>(pair_val.size());
    train.insert(train.end(), pair_train.begin(), pair_train.end());
  } else {
    pairs = nullptr;
  }
  TwoSets sets(data, pairs);

  std::vector<nn::ParamRef<float>> params;
  extractor.params("extractor.", params);
  params.push_back({"head.weight", &head.W, &head.dW});
  params.push_back({"head.bias", &head.b, &head.db});
  nn::Adam<float> adam(params, {p.estimator_lr, 0.9, 0.999, 1e-8});

  typename nn::Extractor<float>::Pass pass;
  nn::Mat<float> ft, fp, y, pred, dpred, dfeat;
  const int B = p.estimator_batch;
  const std::int64_t batches_per_epoch = (static_cast<std::int64_t>(train.size()) + B - 1) / B;
  Progress progress(what, batches_per_epoch * epochs, "batches");

  auto evaluate = [&](const std::vector<int>& idx, std::array<double, kEstimatorTargets>* rmse) {
    std::array<double, kEstimatorTargets> se{};
    double total = 0;
    for (std::size_t at = 0; at < idx.size(); at += static_cast<std::size_t>(B)) {
      const std::vector<int> chunk(
          idx.begin() + static_cast<std::ptrdiff_t>(at),
          idx.begin() +
              static_cast<std::ptrdiff_t>(std::min(idx.size(), at + static_cast<std::size_t>(B))));
      sets.gather(chunk, ft, fp, y);
      head.forward(extractor.forward(ft, fp, pass), pred);
      const nn::Mat<float> e = pred - y;
      for (int t = 0; t < kEstimatorTargets; ++t)
        se[static_cast<std::size_t>(t)] += e.row(t).squaredNorm();
      total += e.squaredNorm();
    }
    const double n = static_cast<double>(idx.size());
    if (rmse != nullptr) {
      for (int t = 0; t < kEstimatorTargets; ++t)
        (*rmse)[static_cast<std::size_t>(t)] = std::sqrt(se[static_cast<std::size_t>(t)] / n);
    }
    return total / (n * kEstimatorTargets);
  };

  std::int64_t done = 0;
  for (int epoch = 0; epoch < epochs; ++epoch) {
    shuffle(train, rng);
    double loss_sum = 0;
    for (std::size_t at = 0; at < train.size(); at += static_cast<std::size_t>(B)) {
      const std::vector<int> chunk(
          train.begin() + static_cast<std::ptrdiff_t>(at),
          train.begin() + static_cast<std::ptrdiff_t>(
                              std::min(train.size(), at + static_cast<std::size_t>(B))));
      sets.gather(chunk, ft, fp, y);
      const nn::Mat<float>& features = extractor.forward(ft, fp, pass);
      head.forward(features, pred);
      dpred = pred - y;
      const double nb = static_cast<double>(chunk.size());
      loss_sum += dpred.squaredNorm() / kEstimatorTargets;
      dpred *= static_cast<float>(2.0 / (nb * kEstimatorTargets));
      nn::zero_grads(params);
      head.backward(features, dpred, &dfeat);
      extractor.backward(pass, dfeat, nullptr, nullptr);
      adam.step();
      progress.update(++done, fmt::format("epoch {}/{}", epoch + 1, epochs));
    }
    rep.train_loss = loss_sum / static_cast<double>(train.size());
    rep.epochs = epoch + 1;
  }
  rep.validation_loss = evaluate(val, &rep.validation_rmse);
  if (!pair_val.empty()) rep.pair_validation_loss = evaluate(pair_val, &rep.pair_validation_rmse);
  rep.seconds = progress.elapsed_s();
  progress.finish(
      pairs == nullptr
          ? fmt::format("train MSE {:.4f}, validation MSE {:.4f}", rep.train_loss,
                        rep.validation_loss)
          : fmt::format("train MSE {:.4f}, validation MSE {:.4f} on flights, {:.4f} on random "
                        "pairs",
                        rep.train_loss, rep.validation_loss, rep.pair_validation_loss));
  return rep;
}

}  // namespace jezero::trainer
