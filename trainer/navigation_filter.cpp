#include "trainer/navigation_filter.hpp"

#include <fmt/format.h>
#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <iterator>
#include <stdexcept>

#include "common/progress.hpp"
#include "trainer/state_encoding.hpp"

namespace jezero::trainer {

namespace {

// Ridge on the normal equations: well posed even when a tiny configuration
// gives an agent fewer frames than features; negligible against O(1) features.
constexpr double kRidge = 1e-3;
// Candidate observer gains; the search is offline on recorded flights.
constexpr double kVisionGains[] = {0.05, 0.1, 0.2, 0.3, 0.5, 1.0};
constexpr double kAltimeterGains[] = {0.0, 0.25, 0.5, 1.0};
constexpr int kSearchStride = 3;  // dead-reckon from every third step

struct Step {
  int agent = 1;
  std::vector<float> features;
  sim::LanderState truth;
  Eigen::Vector3d thrust_n = Eigen::Vector3d::Zero();
};

struct Flight {
  std::vector<Step> steps;
  double v0_mps = 0.0;
};

Flight record_flight(sim::LandingEnv& env, VisionPolicy& policy, std::uint64_t seed,
                     const FrameMonitor& p_attack, std::vector<double>& p_out) {
  Flight f;
  env.reset(seed);
  f.v0_mps = env.v0_mps();
  while (!env.done()) {
    Step s;
    const int step = env.steps();
    s.agent = env.agent();
    s.truth = env.state();
    const Eigen::Vector3d a = policy.act(env);
    s.features = policy.last_features();
    if (p_attack) p_out.push_back(p_attack(step, s.agent, s.features));
    s.thrust_n = env.dynamics().thrust_from_action(a);
    f.steps.push_back(std::move(s));
    env.step(a);
  }
  return f;
}

NavigationHead fit_head(const std::vector<const Step*>& rows, int features, BandScale k) {
  const int cols = features + 1;
  Eigen::MatrixXd xtx = Eigen::MatrixXd::Identity(cols, cols) * kRidge;
  Eigen::MatrixXd xty = Eigen::MatrixXd::Zero(cols, 6);
  Eigen::VectorXd x(cols);
  Eigen::Matrix<double, 6, 1> y;
  for (const Step* s : rows) {
    for (int i = 0; i < features; ++i) x(i) = s->features[static_cast<std::size_t>(i)];
    x(features) = 1.0;
    y << s->truth.p_m / k.position_m, s->truth.v_mps / k.velocity_mps;
    xtx.noalias() += x * x.transpose();
    xty.noalias() += x * y.transpose();
  }
  NavigationHead h;
  h.w = xtx.ldlt().solve(xty).transpose();
  return h;
}

// Runs the observer over a recorded flight, trusting every frame; from every
// kSearchStride-th step it also dead-reckons `horizon` steps on a copy.
// Returns the mean squared guidance-command difference at the horizon.
struct ReplayScore {
  double command_sq = 0;   // |a(x_hat) - a(x)|^2 at the end of a dead-reckoned hold
  double position_sq = 0;  // |p_hat - p|^2 at the same instants, m^2
  double velocity_sq = 0;  // (m/s)^2
  int samples = 0;
};

void replay(const Flight& f, const sim::Scenario& sc, const sim::Dynamics& model,
            const NavigationModel& m, const sim::BaselineController& guidance, int horizon,
            ReplayScore& score) {
  NavigationFilter nav(sc, model, m);
  nav.start(f.steps.front().truth.mass_kg);
  const int n = static_cast<int>(f.steps.size());
  for (int k = 0; k < n; ++k) {
    const Step& s = f.steps[static_cast<std::size_t>(k)];
    nav.correct(s.agent, s.features.data(), s.truth.p_m.z());
    if (k % kSearchStride == 0 && k + horizon < n) {
      NavigationFilter held = nav;
      for (int j = 0; j < horizon; ++j) {
        held.predict(f.steps[static_cast<std::size_t>(k + j)].thrust_n);
        held.correct_altitude(f.steps[static_cast<std::size_t>(k + j + 1)].truth.p_m.z());
      }
      const sim::LanderState& truth = f.steps[static_cast<std::size_t>(k + horizon)].truth;
      score.command_sq +=
          (guidance.action(held.estimate(), f.v0_mps) - guidance.action(truth, f.v0_mps))
              .squaredNorm();
      score.position_sq += (held.estimate().p_m - truth.p_m).squaredNorm();
      score.velocity_sq += (held.estimate().v_mps - truth.v_mps).squaredNorm();
      ++score.samples;
    }
    nav.predict(s.thrust_n);
  }
}

}  // namespace

namespace {

// Rows [row, row + 3) of w [f; 1].
Eigen::Vector3d head_rows(const Eigen::MatrixXd& w, Eigen::Index row, const float* f) {
  const Eigen::Index n = w.cols() - 1;
  const Eigen::VectorXd x = Eigen::Map<const Eigen::VectorXf>(f, n).cast<double>();
  return w.block(row, 0, 3, n) * x + w.block(row, n, 3, 1);
}

}  // namespace

Eigen::Vector3d NavigationHead::position(const float* f, double scale_m) const {
  return head_rows(w, 0, f) * scale_m;
}

Eigen::Vector3d NavigationHead::velocity(const float* f, double scale_mps) const {
  return head_rows(w, 3, f) * scale_mps;
}

NavigationFilter::NavigationFilter(const sim::Scenario& sc, const sim::Dynamics& model,
                                   const NavigationModel& m)
    : sc_(sc), model_(model), m_(m) {}

void NavigationFilter::start(double mass_kg) {
  x_ = sim::LanderState{};
  x_.mass_kg = mass_kg;
  ready_ = predicted_ = false;
}

void NavigationFilter::correct(int agent, const float* features, double altitude_m) {
  const NavigationHead& h = m_.heads.at(static_cast<std::size_t>(agent - 1));
  const BandScale k = band_scale(sc_, agent);
  const Eigen::Vector3d p = h.position(features, k.position_m);
  const Eigen::Vector3d v = h.velocity(features, k.velocity_mps);
  if (!ready_) {
    x_.p_m = p;
    x_.v_mps = v;
    x_.p_m.z() = altitude_m;
    ready_ = true;
    predicted_ = false;
    return;
  }
  const double g = m_.gains.vision;
  x_.p_m.head<2>() += g * (p.head<2>() - x_.p_m.head<2>());
  x_.v_mps += g * (v - x_.v_mps);
  correct_altitude(altitude_m);
}

void NavigationFilter::correct_altitude(double altitude_m) {
  if (!ready_) return;
  if (predicted_) {
    x_.v_mps.z() += m_.gains.altimeter * (altitude_m - predicted_z_) / sc_.lander.control_period_s;
  }
  x_.p_m.z() = altitude_m;
  predicted_ = false;
}

void NavigationFilter::predict(const Eigen::Vector3d& thrust_n) {
  if (!ready_) return;
  const sim::LanderParams& lp = sc_.lander;
  const double dt = lp.control_period_s / lp.physics_substeps;
  for (int i = 0; i < lp.physics_substeps; ++i) model_.step(x_, thrust_n, dt);
  predicted_z_ = x_.p_m.z();
  predicted_ = true;
}

NavigationModel fit_navigation(sim::LandingEnv& env, VisionPolicy& policy,
                               const sim::BaselineController& guidance, int flights,
                               std::uint64_t first_seed, int horizon_steps,
                               const FrameMonitor& p_attack, double vision_gain) {
  const sim::Scenario& sc = env.scenario();
  if (flights < 2) throw std::invalid_argument("fit_navigation: needs at least 2 flights");
  if (!(vision_gain >= 0.0 && vision_gain <= 1.0))
    throw std::invalid_argument(
        fmt::format("fit_navigation: vision gain {} is outside [0, 1]", vision_gain));
  std::vector<double> vision_gains(std::begin(kVisionGains), std::end(kVisionGains));
  if (vision_gain > 0.0 &&
      std::find(vision_gains.begin(), vision_gains.end(), vision_gain) == vision_gains.end())
    vision_gains.push_back(vision_gain);
  Progress progress("navigation calibration", flights, "flights");
  std::vector<Flight> recorded;
  std::vector<double> clean_p;
  for (int i = 0; i < flights; ++i) {
    recorded.push_back(
        record_flight(env, policy, first_seed + static_cast<std::uint64_t>(i), p_attack, clean_p));
    progress.update(i + 1);
  }
  progress.finish();

  const int agents = static_cast<int>(sc.episode.frame_gap_steps.size());
  const int features = static_cast<int>(recorded.front().steps.front().features.size());
  NavigationModel m;
  m.clean_p_attack = std::move(clean_p);
  m.report = {{"flights", flights},
              {"first_seed", first_seed},
              {"horizon_steps", horizon_steps},
              {"agents", nlohmann::json::array()}};
  for (int a = 1; a <= agents; ++a) {
    std::vector<const Step*> fit_rows, test_rows;
    for (std::size_t i = 0; i < recorded.size(); ++i)
      for (const Step& s : recorded[i].steps)
        if (s.agent == a) (i % 2 == 0 ? fit_rows : test_rows).push_back(&s);
    const BandScale k = band_scale(sc, a);
    m.heads.push_back(fit_head(fit_rows, features, k));
    double pe = 0, ve = 0;
    for (const Step* s : test_rows) {
      pe += (m.heads.back().position(s->features.data(), k.position_m) - s->truth.p_m)
                .head<2>()
                .squaredNorm();
      ve += (m.heads.back().velocity(s->features.data(), k.velocity_mps) - s->truth.v_mps)
                .squaredNorm();
    }
    const double nt = std::max<double>(1.0, static_cast<double>(test_rows.size()));
    m.report["agents"].push_back({{"agent", a},
                                  {"fit_frames", fit_rows.size()},
                                  {"test_frames", test_rows.size()},
                                  {"horizontal_position_rmse_m", std::sqrt(pe / nt)},
                                  {"velocity_rmse_mps", std::sqrt(ve / nt)}});
  }

  // The whole grid is scored even when the vision gain is pinned, so the
  // report shows what the clean flights alone would have chosen.
  nlohmann::json search = nlohmann::json::array();
  for (double gv : vision_gains) {
    for (double ga : kAltimeterGains) {
      m.gains = {gv, ga};
      ReplayScore s;
      for (std::size_t i = 1; i < recorded.size(); i += 2)
        replay(recorded[i], sc, env.dynamics(), m, guidance, horizon_steps, s);
      const double n = std::max(1, s.samples);
      search.push_back({{"vision_gain", gv},
                        {"altimeter_gain", ga},
                        {"rms_command_error", std::sqrt(s.command_sq / n)},
                        {"position_rmse_m", std::sqrt(s.position_sq / n)},
                        {"velocity_rmse_mps", std::sqrt(s.velocity_sq / n)},
                        {"samples", s.samples}});
    }
  }
  // The first grid row with the smallest command error among those allowed.
  auto best_row = [&](bool pinned_only) {
    const nlohmann::json* best = nullptr;
    for (const nlohmann::json& g : search)
      if ((!pinned_only || g["vision_gain"].get<double>() == vision_gain) &&
          (best == nullptr ||
           g["rms_command_error"].get<double>() < (*best)["rms_command_error"].get<double>()))
        best = &g;
    return *best;
  };
  const nlohmann::json& chosen = best_row(vision_gain > 0.0);
  const nlohmann::json& clean = best_row(false);
  m.gains = {chosen["vision_gain"].get<double>(), chosen["altimeter_gain"].get<double>()};
  m.report["gain_search"] = search;
  m.report["vision_gain"] = m.gains.vision;
  m.report["altimeter_gain"] = m.gains.altimeter;
  m.report["clean_search_choice"] = {{"vision_gain", clean["vision_gain"]},
                                     {"altimeter_gain", clean["altimeter_gain"]},
                                     {"rms_command_error", clean["rms_command_error"]}};
  return m;
}

}  // namespace jezero::trainer
