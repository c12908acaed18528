#include "sim/scenario.hpp"

#include <toml++/toml.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>

#include "common/input_error.hpp"
#include "common/sha256.hpp"

namespace jezero::sim {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Reads one table of the scenario, checking each key's type and range, and
// refuses any key that no reader asked for (a typo must not silently fall
// back to something else).
class Section {
 public:
  Section(const std::string& file, const toml::table& root, const std::string& name)
      : file_(file), name_(name) {
    const toml::node* n = root.get(name);
    if (n == nullptr) fail("", "missing section [" + name + "]");
    table_ = n->as_table();
    if (table_ == nullptr) fail("", "expected a table [" + name + "]");
  }

  double number(const std::string& key, double lo, double hi) {
    const toml::node& n = node(key);
    double v = 0.0;
    if (auto i = n.value_exact<std::int64_t>()) {
      v = static_cast<double>(*i);
    } else if (auto d = n.value_exact<double>()) {
      v = *d;
    } else {
      fail(key, "expected a number in " + range(lo, hi) + ", got " + type_name(n));
    }
    check_range(key, v, lo, hi);
    return v;
  }

  std::int64_t integer(const std::string& key, std::int64_t lo, std::int64_t hi) {
    const toml::node& n = node(key);
    auto i = n.value_exact<std::int64_t>();
    if (!i) {
      fail(key, "expected an integer in " +
                    range(static_cast<double>(lo), static_cast<double>(hi)) + ", got " +
                    type_name(n));
    }
    if (*i < lo || *i > hi) {
      fail(key, "expected an integer in " +
                    range(static_cast<double>(lo), static_cast<double>(hi)) + ", got " +
                    std::to_string(*i));
    }
    return *i;
  }

  std::string string(const std::string& key) {
    const toml::node& n = node(key);
    auto s = n.value_exact<std::string>();
    if (!s) fail(key, "expected a string, got " + type_name(n));
    return *s;
  }

  // An array of numbers with a length in [min_len, max_len], each in [lo, hi].
  std::vector<double> numbers(const std::string& key, std::size_t min_len, std::size_t max_len,
                              double lo, double hi) {
    const toml::node& n = node(key);
    const toml::array* a = n.as_array();
    const std::string want = "an array of " + std::to_string(min_len) +
                             (max_len != min_len ? ".." + std::to_string(max_len) : "") +
                             " numbers in " + range(lo, hi);
    if (a == nullptr) fail(key, "expected " + want + ", got " + type_name(n));
    if (a->size() < min_len || a->size() > max_len) {
      fail(key, "expected " + want + ", got " + std::to_string(a->size()) + " elements");
    }
    std::vector<double> out;
    for (std::size_t i = 0; i < a->size(); ++i) {
      const toml::node& e = *a->get(i);
      double v = 0.0;
      if (auto iv = e.value_exact<std::int64_t>()) {
        v = static_cast<double>(*iv);
      } else if (auto dv = e.value_exact<double>()) {
        v = *dv;
      } else {
        fail(key + "[" + std::to_string(i) + "]", "expected a number, got " + type_name(e));
      }
      check_range(key + "[" + std::to_string(i) + "]", v, lo, hi);
      out.push_back(v);
    }
    return out;
  }

  // An array of `len` strings, each one of `allowed`: their indices in it.
  std::vector<std::size_t> choices(const std::string& key, std::size_t len,
                                   const std::vector<std::string>& allowed) {
    const toml::node& n = node(key);
    const toml::array* a = n.as_array();
    std::string one_of;
    for (const std::string& v : allowed) one_of += (one_of.empty() ? "\"" : ", \"") + v + "\"";
    const std::string want =
        "an array of " + std::to_string(len) + " strings, each one of " + one_of;
    if (a == nullptr) fail(key, "expected " + want + ", got " + type_name(n));
    if (a->size() != len)
      fail(key, "expected " + want + ", got " + std::to_string(a->size()) + " elements");
    std::vector<std::size_t> out;
    for (std::size_t i = 0; i < a->size(); ++i) {
      const std::string at = key + "[" + std::to_string(i) + "]";
      auto v = a->get(i)->value_exact<std::string>();
      if (!v) fail(at, "expected a string, got " + type_name(*a->get(i)));
      const auto it = std::find(allowed.begin(), allowed.end(), *v);
      if (it == allowed.end()) fail(at, "expected one of " + one_of + ", got \"" + *v + "\"");
      out.push_back(static_cast<std::size_t>(it - allowed.begin()));
    }
    return out;
  }

  std::vector<int> integers(const std::string& key, std::size_t min_len, std::size_t max_len,
                            int lo, int hi) {
    std::vector<int> out;
    for (double v : numbers(key, min_len, max_len, lo, hi)) {
      if (v != std::floor(v)) fail(key, "expected integers, got " + format(v));
      out.push_back(static_cast<int>(v));
    }
    return out;
  }

  Range range_of(const std::string& key, double lo, double hi) {
    auto v = numbers(key, 2, 2, lo, hi);
    if (v[0] > v[1]) fail(key, "expected [low, high] with low <= high");
    return {v[0], v[1]};
  }

  // Called once every key was read: anything left over is unknown.
  void finish() {
    for (const auto& [k, v] : *table_) {
      const std::string key(k.str());
      if (!read_.count(key)) fail(key, "unknown key in section [" + name_ + "]");
    }
  }

  [[noreturn]] void fail(const std::string& key, const std::string& what) const {
    throw InputError(file_, key.empty() ? name_ : name_ + "." + key, what);
  }

 private:
  const toml::node& node(const std::string& key) {
    read_.insert(key);
    const toml::node* n = table_->get(key);
    if (n == nullptr) fail(key, "missing key");
    return *n;
  }

  void check_range(const std::string& key, double v, double lo, double hi) const {
    if (!std::isfinite(v) || v < lo || v > hi) {
      fail(key, "expected a value in " + range(lo, hi) + ", got " + format(v));
    }
  }

  static std::string format(double v) {
    std::ostringstream s;
    s << v;
    return s.str();
  }
  static std::string range(double lo, double hi) {
    return "[" + (lo == -kInf ? std::string("-inf") : format(lo)) + ", " +
           (hi == kInf ? std::string("inf") : format(hi)) + "]";
  }
  static std::string type_name(const toml::node& n) {
    switch (n.type()) {
      case toml::node_type::string:
        return "a string";
      case toml::node_type::integer:
        return "an integer";
      case toml::node_type::floating_point:
        return "a float";
      case toml::node_type::boolean:
        return "a boolean";
      case toml::node_type::array:
        return "an array";
      case toml::node_type::table:
        return "a table";
      default:
        return "a date/time";
    }
  }

  std::string file_;
  std::string name_;
  const toml::table* table_ = nullptr;
  std::set<std::string> read_;
};

void read_lander(Section s, LanderParams& p) {
  p.wet_mass_kg = s.number("wet_mass_kg", 1.0, 1e6);
  p.dry_mass_kg = s.number("dry_mass_kg", 1.0, 1e6);
  if (p.dry_mass_kg >= p.wet_mass_kg) s.fail("dry_mass_kg", "expected less than wet_mass_kg");
  p.isp_s = s.number("isp_s", 1.0, 1e4);
  p.g0_mps2 = s.number("g0_mps2", 1.0, 100.0);
  p.gravity_mps2 = s.number("gravity_mps2", 0.0, 100.0);
  p.thrust_z_max_n = s.number("thrust_z_max_n", 0.0, 1e7);
  p.thrust_xy_max_n = s.number("thrust_xy_max_n", 0.0, 1e7);
  p.drag_area_m2 = s.number("drag_area_m2", 0.0, 1e4);
  p.cd_mach = s.numbers("cd_mach", 1, 64, 0.0, 50.0);
  p.cd_value = s.numbers("cd_value", 1, 64, 0.0, 10.0);
  if (p.cd_value.size() != p.cd_mach.size()) {
    s.fail("cd_value", "expected as many values as cd_mach (" + std::to_string(p.cd_mach.size()) +
                           "), got " + std::to_string(p.cd_value.size()));
  }
  for (std::size_t i = 1; i < p.cd_mach.size(); ++i) {
    if (p.cd_mach[i] <= p.cd_mach[i - 1]) s.fail("cd_mach", "expected strictly increasing Mach");
  }
  p.control_period_s = s.number("control_period_s", 1e-3, 10.0);
  p.physics_substeps = static_cast<int>(s.integer("physics_substeps", 1, 1000));
  s.finish();
}

void read_atmosphere(Section s, AtmosphereParams& p, const std::filesystem::path& dir) {
  p.table = dir / s.string("table");
  s.finish();
}

void read_terrain(Section s, TerrainParams& p, const std::filesystem::path& dir) {
  p.source = s.string("source");
  if (p.source != "synthetic") p.source = (dir / p.source).string();
  p.seed =
      static_cast<std::uint64_t>(s.integer("seed", 0, std::numeric_limits<std::int64_t>::max()));
  p.extent_x_m = s.number("extent_x_m", 100.0, 1e6);
  p.extent_y_m = s.number("extent_y_m", 100.0, 1e6);
  p.grid_spacing_m = s.number("grid_spacing_m", 0.1, 1000.0);
  p.flat_radius_m = s.number("flat_radius_m", 0.0, 1e5);
  p.crater_density_per_km2 = s.number("crater_density_per_km2", 0.0, 1e4);
  p.crater_min_diameter_m = s.number("crater_min_diameter_m", 0.1, 1e5);
  p.crater_max_diameter_m = s.number("crater_max_diameter_m", 0.1, 1e5);
  if (p.crater_max_diameter_m < p.crater_min_diameter_m) {
    s.fail("crater_max_diameter_m", "expected >= crater_min_diameter_m");
  }
  p.crater_power_law = s.number("crater_power_law", 0.1, 10.0);
  p.boulder_density_per_km2 = s.number("boulder_density_per_km2", 0.0, 1e6);
  p.marker_contrast = s.number("marker_contrast", 0.0, 0.9);
  p.marker_radius_m = s.number("marker_radius_m", 0.0, 1e6);
  p.rim_height_m = s.number("rim_height_m", 0.0, 1e4);
  p.delta_height_m = s.number("delta_height_m", 0.0, 1e4);
  s.finish();
}

void read_camera(Section s, CameraParams& p) {
  p.focal_length_mm = s.number("focal_length_mm", 1.0, 1000.0);
  p.sensor_size_mm = s.number("sensor_size_mm", 1.0, 1000.0);
  p.image_px = static_cast<int>(s.integer("image_px", 4, 512));
  p.render_px = static_cast<int>(s.integer("render_px", 4, 4096));
  if (p.render_px < p.image_px) s.fail("render_px", "expected >= image_px");
  p.lost_black_fraction = s.number("lost_black_fraction", 0.0, 1.0);
  s.finish();
}

void read_initial(Section s, InitialState& p) {
  p.x_m = s.range_of("x_m", -1e6, 1e6);
  p.y_m = s.range_of("y_m", -1e6, 1e6);
  p.z_m = s.range_of("z_m", 0.0, 1e6);
  p.vx_mps = s.range_of("vx_mps", -1e4, 1e4);
  p.vy_mps = s.range_of("vy_mps", -1e4, 1e4);
  p.vz_mps = s.range_of("vz_mps", -1e4, 1e4);
  s.finish();
}

void read_reward(Section s, RewardParams& p) {
  p.field_switch_alt_m = s.number("field_switch_alt_m", 0.0, 1e5);
  p.aim_alt_m = s.number("aim_alt_m", 0.0, 1e5);
  p.v_offset_high_mps = s.number("v_offset_high_mps", -100.0, 100.0);
  p.v_offset_low_mps = s.number("v_offset_low_mps", -100.0, 100.0);
  p.tau_high_s = s.number("tau_high_s", 1e-3, 1e5);
  p.tau_low_s = s.number("tau_low_s", 1e-3, 1e5);
  p.alpha_switch_alt_m = s.number("alpha_switch_alt_m", 0.0, 1e5);
  p.alpha_high = s.number("alpha_high", -1e3, 0.0);
  p.alpha_low = s.number("alpha_low", -1e3, 0.0);
  p.beta = s.number("beta", -1e3, 0.0);
  p.lost = s.number("lost", -1e6, 0.0);
  p.bonus_per_axis = s.number("bonus_per_axis", 0.0, 1e3);
  p.bonus_tolerance = s.number("bonus_tolerance", 0.0, 10.0);
  p.success = s.number("success", 0.0, 1e6);
  p.success_radius_m = s.number("success_radius_m", 0.0, 1e4);
  p.success_speed_mps = s.number("success_speed_mps", 0.0, 1e3);
  s.finish();
}

void read_episode(Section s, EpisodeParams& p) {
  p.max_time_s = s.number("max_time_s", 1.0, 1e5);
  p.agent1_above_m = s.number("agent1_above_m", 0.0, 1e6);
  p.agent3_below_m = s.number("agent3_below_m", 0.0, 1e6);
  if (p.agent3_below_m >= p.agent1_above_m) {
    s.fail("agent3_below_m", "expected below agent1_above_m");
  }
  auto gap = s.integers("frame_gap_steps", 3, 3, 1, kMaxFrameGapSteps);
  std::copy(gap.begin(), gap.end(), p.frame_gap_steps.begin());
  s.finish();
}

void read_baseline(Section s, BaselineParams& p) {
  p.velocity_time_constant_s = s.number("velocity_time_constant_s", 1e-3, 1e3);
  p.lateral_gain = s.number("lateral_gain", 1.0, 100.0);
  s.finish();
}

void read_networks(Section s, NetworkWidths& p) {
  auto conv = s.integers("conv_channels", 3, 3, 1, 1024);
  std::copy(conv.begin(), conv.end(), p.conv_channels.begin());
  auto dense = s.integers("extractor_dense", 3, 3, 1, 65536);
  std::copy(dense.begin(), dense.end(), p.extractor_dense.begin());
  p.actor_hidden = s.integers("actor_hidden", 1, 16, 1, 65536);
  p.critic_hidden = s.integers("critic_hidden", 1, 16, 1, 65536);
  p.detector_lstm = static_cast<int>(s.integer("detector_lstm", 1, 4096));
  p.detector_dense = static_cast<int>(s.integer("detector_dense", 1, 4096));
  s.finish();
}

void read_sac(Section s, SacParams& p) {
  p.batch = static_cast<int>(s.integer("batch", 1, 1 << 20));
  p.learning_rate = s.number("learning_rate", 1e-12, 1.0);
  p.action_noise = s.number("action_noise", 0.0, 10.0);
  p.gamma = s.number("gamma", 0.0, 1.0);
  p.tau = s.number("tau", 0.0, 1.0);
  p.replay_capacity = static_cast<int>(s.integer("replay_capacity", 1, 100000000));
  s.finish();
}

void read_train(Section s, TrainParams& p) {
  p.preset = s.string("preset");
  if (p.preset != "fast" && p.preset != "paper") s.fail("preset", "expected \"fast\" or \"paper\"");
  p.seed =
      static_cast<std::uint64_t>(s.integer("seed", 0, std::numeric_limits<std::int64_t>::max()));
  p.demo_episodes = static_cast<int>(s.integer("demo_episodes", 1, 1000000));
  p.demo_action_noise = s.number("demo_action_noise", 0.0, 2.0);
  p.estimator_epochs = static_cast<int>(s.integer("estimator_epochs", 1, 100000));
  p.estimator_random_pairs = s.integers("estimator_random_pairs", 3, 3, 0, 10000000);
  p.random_pair_speed_mps = s.numbers("random_pair_speed_mps", 3, 3, 0.0, 1e4);
  p.random_pair_descent_mps = s.numbers("random_pair_descent_mps", 3, 3, 0.0, 1e4);
  p.random_pair_view_widths = s.numbers("random_pair_view_widths", 3, 3, 0.0, 1e3);
  p.estimator_batch = static_cast<int>(s.integer("estimator_batch", 1, 1 << 16));
  p.estimator_lr = s.number("estimator_lr", 1e-12, 1.0);
  p.estimator_validation_fraction = s.number("estimator_validation_fraction", 0.01, 0.5);
  p.bc_updates = s.integers("bc_updates", 3, 3, 0, 100000000);
  p.dagger_rounds = s.integers("dagger_rounds", 3, 3, 0, 1000);
  p.dagger_episodes = s.integers("dagger_episodes", 3, 3, 1, 1000000);
  p.dagger_validation_episodes = s.integers("dagger_validation_episodes", 3, 3, 0, 1000000);
  p.handover_judged_by = s.string("handover_judged_by");
  if (p.handover_judged_by != "view" && p.handover_judged_by != "landing")
    s.fail("handover_judged_by",
           "expected \"view\" or \"landing\", got \"" + p.handover_judged_by + "\"");
  p.dagger_expert_share = s.number("dagger_expert_share", 0.0, 1.0);
  p.dagger_epochs = static_cast<int>(s.integer("dagger_epochs", 1, 100000));
  p.sac_env_steps = s.integers("sac_env_steps", 3, 3, 0, 100000000);
  p.sac_warmup_steps = static_cast<int>(s.integer("sac_warmup_steps", 0, 100000000));
  p.sac_updates_per_step = static_cast<int>(s.integer("sac_updates_per_step", 0, 1000));
  p.position_scale_m = s.numbers("position_scale_m", 3, 3, 1e-3, 1e6);
  p.velocity_scale_mps = s.numbers("velocity_scale_mps", 3, 3, 1e-3, 1e4);
  p.estimator_lateral_position.clear();
  for (std::size_t c : s.choices("estimator_lateral_position", 3, {"scaled", "view"}))
    p.estimator_lateral_position.push_back(c == 0 ? LateralTarget::kScaled : LateralTarget::kView);
  p.estimator_view_limit = s.number("estimator_view_limit", 0.1, 1e3);
  p.label_time_constant_s = s.numbers("label_time_constant_s", 3, 3, 1e-3, 1e3);
  p.label_touchdown_speed_mps = s.number("label_touchdown_speed_mps", 1e-3, 100.0);
  p.eval_episodes = static_cast<int>(s.integer("eval_episodes", 1, 1000000));
  p.checkpoint_minutes = s.number("checkpoint_minutes", 0.01, 1e4);
  s.finish();
}

void read_detector(Section s, DetectorParams& p) {
  p.batch = static_cast<int>(s.integer("batch", 1, 1 << 20));
  p.learning_rate = s.number("learning_rate", 1e-12, 10.0);
  p.lr_decay_per_epoch = s.number("lr_decay_per_epoch", 0.0, 1.0);
  p.max_epochs = static_cast<int>(s.integer("max_epochs", 1, 10000000));
  p.patience_epochs = static_cast<int>(s.integer("patience_epochs", 1, 10000000));
  p.clean_samples = static_cast<int>(s.integer("clean_samples", 1, 100000000));
  p.attacked_per_eps = static_cast<int>(s.integer("attacked_per_eps", 1, 100000000));
  p.eps_255 = s.numbers("eps_255", 1, 64, 0.0, 255.0);
  p.train_fraction = s.number("train_fraction", 0.01, 0.99);
  p.background_samples = static_cast<int>(s.integer("background_samples", 1, 1000000));
  p.seed =
      static_cast<std::uint64_t>(s.integer("seed", 0, std::numeric_limits<std::int64_t>::max()));
  p.attack_steps = static_cast<int>(s.integer("attack_steps", 1, 100000));
  p.flights_per_chunk = static_cast<int>(s.integer("flights_per_chunk", 1, 100000));
  p.pgd_steps = static_cast<int>(s.integer("pgd_steps", 1, 10000));
  p.pgd_step_fraction = s.number("pgd_step_fraction", 1e-6, 1.0);
  p.validation_fraction = s.number("validation_fraction", 0.01, 0.5);
  p.adadelta_rho = s.number("adadelta_rho", 0.0, 0.999999);
  p.adadelta_eps = s.number("adadelta_eps", 1e-12, 1.0);
  p.max_train_minutes = s.number("max_train_minutes", 1e-3, 1e5);
  p.weight_decay = s.number("weight_decay", 0.0, 1.0);
  p.input_noise = s.number("input_noise", 0.0, 10.0);
  p.class_weights = s.string("class_weights");
  if (p.class_weights != "none" && p.class_weights != "balanced")
    s.fail("class_weights", "expected \"none\" or \"balanced\", got \"" + p.class_weights + "\"");
  p.threshold_false_alarms = s.number("threshold_false_alarms", 0.0, 0.5);
  p.threshold_negatives = s.string("threshold_negatives");
  if (p.threshold_negatives != "pooled" && p.threshold_negatives != "each_kind")
    s.fail("threshold_negatives",
           "expected \"pooled\" or \"each_kind\", got \"" + p.threshold_negatives + "\"");
  p.alarm_average_weight = s.number("alarm_average_weight", 1.0 / 32768.0, 1.0);
  {
    const auto kn = s.integers("alarm_k_of_n", 2, 2, 1, kMaxAlarmFrames);
    if (kn[0] > kn[1])
      s.fail("alarm_k_of_n", "expected [k, n] with k <= n, got [" + std::to_string(kn[0]) + ", " +
                                 std::to_string(kn[1]) + "]");
    p.alarm_at_least = kn[0];
    p.alarm_of_last = kn[1];
  }
  p.input = s.string("input");
  if (p.input != "shap" && p.input != "shap_and_change")
    s.fail("input", "expected \"shap\" or \"shap_and_change\", got \"" + p.input + "\"");
  p.recovery_hold_steps = static_cast<int>(s.integer("recovery_hold_steps", 0, 100000));
  p.recovery_vision_gain = s.number("recovery_vision_gain", 0.0, 1.0);
  p.experiment_episodes = static_cast<int>(s.integer("experiment_episodes", 1, 100000));
  p.benign_episodes = static_cast<int>(s.integer("benign_episodes", 0, 100000));
  s.finish();
}

void read_fuel_optimal(Section s, FuelOptimalParams& p) {
  p.intervals = static_cast<int>(s.integer("intervals", 2, 1000));
  p.touchdown_speed_mps = s.number("touchdown_speed_mps", 0.0, 1e3);
  p.position_tolerance_m = s.number("position_tolerance_m", 1e-9, 1e3);
  p.speed_tolerance_mps = s.number("speed_tolerance_mps", 1e-9, 1e3);
  p.glide_slope_deg = s.number("glide_slope_deg", 0.0, 89.0);
  p.smoothing_free_time_n = s.number("smoothing_free_time_n", 1e-9, 1e6);
  p.smoothing_fixed_time_n = s.number("smoothing_fixed_time_n", 1e-9, 1e6);
  p.min_final_time_s = s.number("min_final_time_s", 1e-3, 1e5);
  p.max_final_time_s = s.number("max_final_time_s", 1e-3, 1e5);
  if (p.max_final_time_s <= p.min_final_time_s) {
    s.fail("max_final_time_s", "expected more than min_final_time_s");
  }
  p.max_evaluations = static_cast<int>(s.integer("max_evaluations", 1, 100000000));
  p.algorithm = s.string("algorithm");
  if (p.algorithm != "LD_SLSQP" && p.algorithm != "LD_MMA" && p.algorithm != "LD_CCSAQ" &&
      p.algorithm != "AUGLAG_LD_LBFGS") {
    s.fail("algorithm", "expected one of LD_SLSQP, LD_MMA, LD_CCSAQ, AUGLAG_LD_LBFGS, got '" +
                            p.algorithm + "'");
  }
  s.finish();
}

}  // namespace

Scenario load_scenario(const std::filesystem::path& file) {
  const std::string name = file.string();
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError(name, "", "cannot open scenario file");
  std::ostringstream bytes;
  bytes << in.rdbuf();

  toml::table root;
  try {
    root = toml::parse(bytes.str(), name);
  } catch (const toml::parse_error& e) {
    const auto& b = e.source().begin;
    throw InputError(name, "",
                     "malformed TOML at line " + std::to_string(b.line) + ", column " +
                         std::to_string(b.column) + ": " + std::string(e.description()));
  }

  Scenario s;
  s.file = file;
  s.sha256 = sha256_hex(bytes.str());
  const std::filesystem::path dir = file.parent_path();

  const std::set<std::string> sections = {
      "lander",   "atmosphere", "terrain",  "camera", "initial", "reward",   "episode",
      "baseline", "networks",   "sac_fast", "train",  "sac",     "detector", "fuel_optimal"};
  for (const auto& [k, v] : root) {
    const std::string key(k.str());
    if (key == "format") continue;
    if (!sections.count(key)) throw InputError(name, key, "unknown section or key");
  }
  const toml::node* fmt = root.get("format");
  if (fmt == nullptr || fmt->value_exact<std::int64_t>().value_or(0) != 1) {
    throw InputError(name, "format", "expected format = 1");
  }

  read_lander(Section(name, root, "lander"), s.lander);
  read_atmosphere(Section(name, root, "atmosphere"), s.atmosphere, dir);
  read_terrain(Section(name, root, "terrain"), s.terrain, dir);
  read_camera(Section(name, root, "camera"), s.camera);
  read_initial(Section(name, root, "initial"), s.initial);
  read_reward(Section(name, root, "reward"), s.reward);
  read_episode(Section(name, root, "episode"), s.episode);
  read_baseline(Section(name, root, "baseline"), s.baseline);
  read_networks(Section(name, root, "networks"), s.networks);
  read_sac(Section(name, root, "sac"), s.sac);
  read_sac(Section(name, root, "sac_fast"), s.sac_fast);
  read_train(Section(name, root, "train"), s.train);
  read_detector(Section(name, root, "detector"), s.detector);
  read_fuel_optimal(Section(name, root, "fuel_optimal"), s.fuel_optimal);
  return s;
}

}  // namespace jezero::sim
