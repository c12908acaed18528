#include "trainer/estimator_probe.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "trainer/arch_from_scenario.hpp"
#include "trainer/dagger.hpp"
#include "trainer/demonstrations.hpp"
#include "trainer/random_pairs.hpp"

namespace jezero::trainer {

ProbeReport probe_estimator(sim::LandingEnv& env, const ProbeOptions& o) {
  if (o.band < 1 || o.band > 3) throw std::invalid_argument("probe_estimator: band is 1..3");
  if (o.train_flights < 1 || o.held_out_flights < 1 || o.epochs < 1 || o.bins < 1)
    throw std::invalid_argument("probe_estimator: flights, epochs and bins must be positive");
  const sim::Scenario& sc = env.scenario();
  const auto k = static_cast<std::size_t>(o.band - 1);
  ProbeReport r;
  r.options = o;
  const std::vector<BandData> train =
      collect_demonstrations(env, o.train_flights, sc.train.demo_action_noise, o.seed);
  const nn::ArchSpec arch = arch_from_scenario(sc);
  nn::Actor<float> actor(arch);
  nn::Rng rng(o.seed + 6);
  actor.init(rng);
  nn::Dense<float> head(arch.features(), kEstimatorTargets);
  head.init(rng);
  r.random_pairs = o.random_pairs >= 0 ? o.random_pairs : sc.train.estimator_random_pairs[k];
  const FrameSet pairs = random_state_pairs(sc, env.terrain(), o.band, r.random_pairs, o.seed + 7);
  r.training = pretrain_estimator(actor.extractor, head, train[k].frames, sc.train, o.epochs, rng,
                                  fmt::format("probe band {}", o.band), &pairs);

  const BandScale scale = band_scale(sc, o.band);
  const AltitudeBins bins(sc, o.band, o.bins);
  r.bins.resize(static_cast<std::size_t>(bins.count));
  for (std::size_t b = 0; b < r.bins.size(); ++b) {
    r.bins[b].z_lo_m = bins.lo_m(b);
    r.bins[b].z_hi_m = bins.hi_m(b);
  }
  struct Sums {
    std::vector<double> p, v, d2;
    std::vector<int> n;
  };
  // Per-bin squared errors of the estimate on h. Frame sets keep only the
  // targets, so in "view" units a state beyond estimator_view_limit counts at
  // the limit: both its error and its distance are understated there.
  auto score = [&](const FrameSet& h) {
    Sums s{std::vector<double>(r.bins.size()), std::vector<double>(r.bins.size()),
           std::vector<double>(r.bins.size()), std::vector<int>(r.bins.size())};
    nn::Mat<float> y;
    head.forward(features_of(actor.extractor, h), y);
    for (int i = 0; i < h.samples(); ++i) {
      const auto e = y.col(i);
      const float* t = &h.target[static_cast<std::size_t>(i) * static_cast<std::size_t>(h.targets)];
      const double z_m = t[2] * scale.position_m;
      const std::size_t b = bins.of(z_m);
      const double lateral_m = lateral_target_unit_m(sc, o.band, z_m);
      const double ex = (e[0] - t[0]) * lateral_m, ey = (e[1] - t[1]) * lateral_m;
      double ev = 0.0;
      for (int a = 3; a < 6; ++a) ev += std::pow((e[a] - t[a]) * scale.velocity_mps, 2);
      s.p[b] += ex * ex + ey * ey;
      s.v[b] += ev;
      s.d2[b] += std::pow(t[0] * lateral_m, 2) + std::pow(t[1] * lateral_m, 2);
      ++s.n[b];
    }
    return s;
  };
  const std::vector<BandData> held =
      collect_demonstrations(env, o.held_out_flights, sc.train.demo_action_noise, o.seed + 98);
  const Sums f = score(held[k].frames);
  const Sums q =
      score(random_state_pairs(sc, env.terrain(), o.band, o.held_out_pairs, o.seed + 99));
  r.held_out_samples = held[k].frames.samples();
  for (std::size_t b = 0; b < r.bins.size(); ++b) {
    ProbeBin& pb = r.bins[b];
    const double n = std::max(1, f.n[b]), m = std::max(1, q.n[b]);
    pb.samples = f.n[b];
    pb.distance_rms_m = std::sqrt(f.d2[b] / n);
    pb.position_rmse_m = std::sqrt(f.p[b] / n);
    pb.velocity_rmse_mps = std::sqrt(f.v[b] / n);
    pb.pair_samples = q.n[b];
    pb.pair_position_rmse_m = std::sqrt(q.p[b] / m);
    pb.pair_velocity_rmse_mps = std::sqrt(q.v[b] / m);
  }
  return r;
}

nlohmann::json probe_json(const ProbeReport& r) {
  nlohmann::json bins = nlohmann::json::array();
  for (const ProbeBin& b : r.bins) {
    bins.push_back({{"z_lo_m", b.z_lo_m},
                    {"z_hi_m", b.z_hi_m},
                    {"samples", b.samples},
                    {"distance_rms_m", b.distance_rms_m},
                    {"position_rmse_m", b.position_rmse_m},
                    {"velocity_rmse_mps", b.velocity_rmse_mps},
                    {"random_pairs",
                     {{"samples", b.pair_samples},
                      {"position_rmse_m", b.pair_position_rmse_m},
                      {"velocity_rmse_mps", b.pair_velocity_rmse_mps}}}});
  }
  const ProbeOptions& o = r.options;
  return {{"band", o.band},
          {"train_flights", o.train_flights},
          {"held_out_flights", o.held_out_flights},
          {"epochs", o.epochs},
          {"random_pairs_trained", r.random_pairs},
          {"random_pairs_held_out", o.held_out_pairs},
          {"random_pairs_held_out_seed", o.seed + 99},
          {"seed", o.seed},
          {"held_out_seed", o.seed + 98},
          {"train_samples", r.training.train_samples},
          {"estimator_validation_mse", r.training.validation_loss},
          {"held_out_samples", r.held_out_samples},
          {"bins", bins}};
}

std::string probe_markdown(const ProbeReport& r) {
  const ProbeOptions& o = r.options;
  std::string s = fmt::format(
      "# Estimator probe, band {}\n\nA fresh extractor trained on {} demonstration flights "
      "(seed {}) and {} random-state pairs ({} epochs, {} samples; its validation MSE on "
      "held-out flight segments {:.4f}), scored on {} other flights (seed {}, {} samples) and "
      "on {} other random-state pairs (seed {}), whose velocity does not follow from where the "
      "lander is. \"Prior\" is the error of always answering \"over the target\": the "
      "flights' RMS horizontal distance from it.\n\n"
      "| altitude | samples | prior, m | horizontal position RMSE, m | velocity RMSE, m/s | "
      "random pairs: position RMSE, m | random pairs: velocity RMSE, m/s |\n"
      "|---|---|---|---|---|---|---|\n",
      o.band, o.train_flights, o.seed, r.random_pairs, o.epochs,
      r.training.train_samples + r.training.pair_train_samples, r.training.validation_loss,
      o.held_out_flights, o.seed + 98, r.held_out_samples, o.held_out_pairs, o.seed + 99);
  for (const ProbeBin& b : r.bins) {
    s += fmt::format("| {:.0f}-{:.0f} m | {} | {:.1f} | {:.1f} | {:.2f} | {:.1f} | {:.2f} |\n",
                     b.z_lo_m, b.z_hi_m, b.samples, b.distance_rms_m, b.position_rmse_m,
                     b.velocity_rmse_mps, b.pair_position_rmse_m, b.pair_velocity_rmse_mps);
  }
  return s;
}

}  // namespace jezero::trainer
