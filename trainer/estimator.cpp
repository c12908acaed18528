#include "trainer/estimator.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <numeric>

#include "common/progress.hpp"
#include "nn/optim.hpp"

namespace jezero::trainer {
namespace {

void shuffle(std::vector<int>& v, nn::Rng& rng) {
  for (std::size_t i = v.size(); i > 1; --i) {
    std::swap(v[i - 1], v[static_cast<std::size_t>(rng.next() % i)]);
  }
}

}  // namespace

EstimatorReport pretrain_estimator(nn::Extractor<float>& extractor, nn::Dense<float>& head,
                                   const FrameSet& data, const sim::TrainParams& p, int epochs,
                                   nn::Rng& rng, const std::string& what) {
  EstimatorReport rep;
  std::vector<int> order(static_cast<std::size_t>(data.samples()));
  std::iota(order.begin(), order.end(), 0);
  shuffle(order, rng);
  const auto n_val = static_cast<std::size_t>(
      std::max(1.0, std::round(p.estimator_validation_fraction * data.samples())));
  const std::vector<int> val(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(n_val));
  std::vector<int> train(order.begin() + static_cast<std::ptrdiff_t>(n_val), order.end());
  rep.train_samples = static_cast<int>(train.size());
  rep.validation_samples = static_cast<int>(val.size());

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
      data.gather(chunk, ft, fp, &y);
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
      data.gather(chunk, ft, fp, &y);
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
  rep.seconds = progress.elapsed_s();
  progress.finish(
      fmt::format("train MSE {:.4f}, validation MSE {:.4f}", rep.train_loss, rep.validation_loss));
  return rep;
}

}  // namespace jezero::trainer
