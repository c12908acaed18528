#include "trainer/own_flight_figures.hpp"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

#include "sim/camera.hpp"

namespace jezero::trainer {

OwnFlightFigures::OwnFlightFigures(const sim::Scenario& s, int band, int bins)
    : s_(s),
      band_(band),
      scale_(band_scale(s, band)),
      altitudes_(s, band, bins),
      bins_(static_cast<std::size_t>(altitudes_.count)) {}

void OwnFlightFigures::add(const sim::LanderState& state, double v0_mps, const float* estimate,
                           const Eigen::Vector3d& action, const Eigen::Vector3d& label) {
  float t[kEstimatorTargets];
  encode_estimator_targets(s_, band_, state, v0_mps, t);
  const BandScale& sc = scale_;
  Bin& bin = bins_[altitudes_.of(state.p_m.z())];
  ++bin.n;
  const double lateral_m = lateral_target_unit_m(s_, band_, state.p_m.z());
  for (int i = 0; i < 2; ++i) {
    bin.p += std::pow(estimate[i] * lateral_m - state.p_m[i], 2);
    bin.v += std::pow((estimate[3 + i] - t[3 + i]) * sc.velocity_mps, 2);
    bin.track += std::pow((t[3 + i] - t[6 + i]) * sc.velocity_mps, 2);
  }
  const double dz = (estimate[2] - t[2]) * sc.position_m;
  const double dvz = (estimate[5] - t[5]) * sc.velocity_mps;
  bin.z += dz * dz;
  bin.z_sum += dz;
  bin.vz += dvz * dvz;
  bin.vz_sum += dvz;
  bin.track_z_sum += (t[5] - t[8]) * sc.velocity_mps;
  bin.action += (action - label).head<2>().squaredNorm();
  bin.label += label.head<2>().squaredNorm();
  bin.action_z += std::pow(action.z() - label.z(), 2);
  bin.label_z += std::pow(label.z(), 2);
}

nlohmann::json OwnFlightFigures::json(const std::vector<HandOver>& handed) const {
  nlohmann::json bins = nlohmann::json::array();
  for (std::size_t i = 0; i < bins_.size(); ++i) {
    const Bin& b = bins_[i];
    const double n = std::max(1, b.n);
    bins.push_back({{"z_lo_m", altitudes_.lo_m(i)},
                    {"z_hi_m", altitudes_.hi_m(i)},
                    {"samples", b.n},
                    {"lateral_position_rmse_m", std::sqrt(b.p / n)},
                    {"lateral_velocity_rmse_mps", std::sqrt(b.v / n)},
                    {"lateral_field_error_rms_mps", std::sqrt(b.track / n)},
                    {"lateral_action_error_rms", std::sqrt(b.action / n)},
                    {"lateral_label_rms", std::sqrt(b.label / n)},
                    {"altitude_rmse_m", std::sqrt(b.z / n)},
                    {"altitude_bias_m", b.z_sum / n},
                    {"vertical_velocity_rmse_mps", std::sqrt(b.vz / n)},
                    {"vertical_velocity_bias_mps", b.vz_sum / n},
                    {"vertical_field_error_mean_mps", b.track_z_sum / n},
                    {"vertical_action_error_rms", std::sqrt(b.action_z / n)},
                    {"vertical_label_rms", std::sqrt(b.label_z / n)}});
  }
  nlohmann::json j = {{"bins", bins}, {"handed_over", handed.size()}};
  if (!handed.empty()) {
    std::vector<double> d, v;
    int seen = 0;
    for (const HandOver& h : handed) {
      d.push_back(h.state.p_m.head<2>().norm());
      v.push_back(h.state.v_mps.head<2>().norm());
      seen += sim::sees_target(s_.camera, h.state.p_m) ? 1 : 0;
    }
    const auto median = [](std::vector<double> x) {
      std::nth_element(x.begin(), x.begin() + static_cast<std::ptrdiff_t>(x.size() / 2), x.end());
      return x[x.size() / 2];
    };
    j["handover_median_distance_m"] = median(d);
    j["handover_median_lateral_speed_mps"] = median(v);
    j["handover_target_in_view"] = seen;
  }
  return j;
}

}  // namespace jezero::trainer
