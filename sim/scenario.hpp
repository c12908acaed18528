#pragma once
// The scenario: every physical, rendering and training value of a run, read
// from one TOML file (configs/jezero.toml). Nothing in the code restates these
// values (the structs have no defaults: every key is required); every output
// records `sha256` so a result names its scenario.
#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace jezero::sim {

// Upper bound of [episode] frame_gap_steps: the flight executive keeps this
// many frames plus the newest (target/executive.hpp).
inline constexpr int kMaxFrameGapSteps = 50;
// Upper bound of the n of [detector] alarm_k_of_n: the executive counts the
// verdicts of the last 16 frames (target::kMaxAlarmFrames).
inline constexpr int kMaxAlarmFrames = 16;

// A closed interval [lo, hi] from which initial values are drawn uniformly.
struct Range {
  double lo{};
  double hi{};
};

struct LanderParams {
  double wet_mass_kg{};          // kg, full propellant
  double dry_mass_kg{};          // kg, no propellant left
  double isp_s{};                // s, specific impulse
  double g0_mps2{};              // m/s^2, standard gravity (Eq. 8)
  double gravity_mps2{};         // m/s^2, Mars gravity along -z
  double thrust_z_max_n{};       // N, vertical thrust in [0, max]
  double thrust_xy_max_n{};      // N, lateral thrust in [-max, max] per axis
  double drag_area_m2{};         // m^2, reference area S (Eq. 7)
  std::vector<double> cd_mach;   // Mach numbers of the Cd table, increasing
  std::vector<double> cd_value;  // Cd at each Mach number (linear between, held outside)
  double control_period_s{};     // s, one env step
  int physics_substeps{};        // integration steps per control period
};

struct AtmosphereParams {
  // CSV with columns altitude_m, density_kgpm3, sound_speed_mps, wind_x_mps,
  // wind_y_mps, wind_z_mps; resolved relative to the scenario file.
  std::filesystem::path table;
};

struct TerrainParams {
  // "synthetic", or a path (relative to the scenario file) to a mesh (.glb,
  // .gltf, .ply) or raster DTM (.tif, .img) read instead.
  std::string source{};
  std::uint64_t seed{};              // synthetic generator seed
  double extent_x_m{};               // m, full width along x, centred on the target
  double extent_y_m{};               // m, full height along y, centred on the target
  double grid_spacing_m{};           // m, DTM post spacing of the synthetic generator
  double flat_radius_m{};            // m, radius of the smoothed landing ellipse around the target
  double crater_density_per_km2{};   // craters >= crater_min_diameter_m per km^2
  double crater_min_diameter_m{};    // m
  double crater_max_diameter_m{};    // m
  double crater_power_law{};         // cumulative N(>D) ~ D^-k
  double boulder_density_per_km2{};  // boulders per km^2
  double marker_contrast{};          // landing-site rings' albedo amplitude (0: none)
  double marker_radius_m{};          // m, radius by which the rings have faded out
  double rim_height_m{};             // m, height of the Jezero crater rim west of the site
  double delta_height_m{};           // m, height of the delta fan
};

struct CameraParams {
  double focal_length_mm{};      // mm
  double sensor_size_mm{};       // mm, square sensor
  int image_px{};                // px, square output image
  int render_px{};               // px, square render before area-averaging
  double lost_black_fraction{};  // fraction of pure black pixels that means "lost"
};

struct InitialState {
  Range x_m, y_m, z_m;           // m
  Range vx_mps, vy_mps, vz_mps;  // m/s
};

// Paper Eqs. 14-24 and Table 1.
struct RewardParams {
  double field_switch_alt_m{};  // m, p_hat / v_hat / tau change below this altitude
  double aim_alt_m{};           // m, p_hat = p - [0,0,aim] above the switch
  double v_offset_high_mps{};   // m/s, v_hat = v - [0,0,this] above the switch
  double v_offset_low_mps{};    // m/s, below the switch
  double tau_high_s{};          // s
  double tau_low_s{};           // s
  double alpha_switch_alt_m{};  // m
  double alpha_high{};          // weight of |v - v_target| above alpha_switch_alt_m
  double alpha_low{};           // at or below
  double beta{};                // weight of the fuel used in the step, kg
  double lost{};                // penalty when the camera is lost
  double bonus_per_axis{};      // per axis within bonus_tolerance of v_target
  double bonus_tolerance{};     // relative
  double success{};             // reward on a successful touchdown
  double success_radius_m{};    // m, |p| below this at touchdown
  double success_speed_mps{};   // m/s, |v| below this at touchdown
};

struct EpisodeParams {
  double max_time_s{};      // s, time limit (truncation)
  double agent1_above_m{};  // m, agent 1 acts above this altitude
  double agent3_below_m{};  // m, agent 3 acts below this altitude
  // Per agent: I_(t-1) of Eq. 13 is the frame this many control periods
  // back (no earlier than the episode start). 1 is the paper's; band 1 needs
  // more, as 20 m/s moves its 24 px view by 0.1 px per period
  // (docs/training.md).
  std::array<int, 3> frame_gap_steps{1, 1, 1};
};

struct BaselineParams {
  double velocity_time_constant_s{};  // s, first-order velocity loop towards v_target
  // Scales the horizontal offset the field is evaluated at above the field
  // switch altitude: 1 is Eq. 16's straight line; k > 1 closes the lateral
  // offset first (d ~ height^k), so the target enters the nadir view early.
  double lateral_gain{};
};

// Widths of the paper's networks (Sec. 3.2.1, Fig. 4, 5, 8); the paper leaves
// them open, docs/networks.md says why these defaults.
struct NetworkWidths {
  std::array<int, 3> conv_channels;
  std::array<int, 3> extractor_dense;  // the last is the feature count
  std::vector<int> actor_hidden;
  std::vector<int> critic_hidden;
  int detector_lstm{};
  int detector_dense{};
};

struct SacParams {
  int batch{};
  double learning_rate{};
  double action_noise{};
  double gamma{};
  double tau{};
  int replay_capacity{};
};

// How `jezero train` spends its budget (docs/training.md).
// The estimator's lateral position target ([train] estimator_lateral_position:
// "scaled" or "view").
enum class LateralTarget { kScaled, kView };

struct TrainParams {
  std::string preset;          // "fast" ([sac_fast]) or "paper" ([sac], Table 3)
  std::uint64_t seed{};        // seeds every random choice of a training run
  int demo_episodes{};         // baseline episodes per agent: estimator data, demonstrations
  double demo_action_noise{};  // std of the noise on the baseline's normalised action
  int estimator_epochs{};      // passes over the estimator data set
  // per agent: estimator samples at random states, velocity independent of
  // position (trainer/random_pairs.hpp); 0: flights only
  std::vector<int> estimator_random_pairs;
  std::vector<double> random_pair_speed_mps;    // per agent: their lateral speed bound
  std::vector<double> random_pair_descent_mps;  // per agent: their descent speed bound
  // per agent: 0 draws the lateral offset over +- the position scale; w > 0
  // within +- w half-widths of the nadir view at the drawn altitude, so that
  // a band flown close to the target trains on views that hold it
  std::vector<double> random_pair_view_widths;
  int estimator_batch{};
  double estimator_lr{};                   // Adam
  double estimator_validation_fraction{};  // held out to report the estimator's error
  std::vector<int> bc_updates;  // per agent: behaviour-cloning steps of the actor head (0: off)
  // DAgger (Ross et al. 2011): rounds of flying the vision agent, labelling
  // its own states with the baseline, retraining on everything seen so far.
  std::vector<int> dagger_rounds;    // per agent; 0: off
  std::vector<int> dagger_episodes;  // per agent: flights per round
  // per agent: the start states every iterate flies without the expert; the
  // best ships (0: the last iterate ships)
  std::vector<int> dagger_validation_episodes;
  // how agent k < 3's iterates and SAC-or-cloned choice are judged when the
  // agents after it are adopted (--retrain-to): "landing", by the landings
  // they make from its hand-overs; "view", by hand-overs with the target in
  // view (as when the later agents are not trained yet)
  std::string handover_judged_by{};
  double dagger_expert_share{};    // beta: in round r each step is the expert's with beta^r
  int dagger_epochs{};             // estimator passes over the aggregated data per round
  std::vector<int> sac_env_steps;  // per agent: environment steps of SAC
  int sac_warmup_steps{};          // steps before the first update
  int sac_updates_per_step{};
  std::vector<double> position_scale_m;    // per agent: position scale of the state vectors
  std::vector<double> velocity_scale_mps;  // per agent: velocity scale
  // per agent: the estimator's lateral position target. "scaled": p_xy /
  // position_scale_m; "view": p_xy in half-widths of the nadir view at the
  // lander's altitude, the unit a frame measures it in, so the regression
  // weighs a pixel the same at every altitude of the band
  std::vector<LateralTarget> estimator_lateral_position;
  // "view" targets are clipped to +- this many half-views: farther out the
  // frame does not hold the target, and unbounded targets there would swamp
  // the regression on the frames that do
  double estimator_view_limit{};
  // per agent: the velocity-loop time constant of the baseline when it labels
  // (demonstrations, DAgger); a slower loop than the flying baseline's gives
  // labels a vision estimate can predict (docs/training.md)
  std::vector<double> label_time_constant_s;
  // the labelling baseline's field below reward.field_switch_alt_m descends
  // at no less than this (the reward's field: -v_offset_low_mps). The vision
  // agents touch down faster than their labeller by its estimate's error, so
  // a slower labelled touchdown keeps them under success_speed_mps
  double label_touchdown_speed_mps{};
  int eval_episodes{};          // evaluation after training (seeds never trained on)
  double checkpoint_minutes{};  // wall time between checkpoints
};

struct DetectorParams {
  int batch{};
  double learning_rate{};
  double lr_decay_per_epoch{};
  int max_epochs{};
  int patience_epochs{};
  int clean_samples{};
  int attacked_per_eps{};
  std::vector<double> eps_255;
  double train_fraction{};
  int background_samples{};
  // Attack data set, detector training and the experiments
  // (docs/attacks-and-detector.md).
  std::uint64_t seed{};          // flights of the data set and of the experiments
  int attack_steps{};            // frames attacked from the random onset (paper Sec. 4.3: 30)
  int flights_per_chunk{};       // data set checkpoint granularity
  int pgd_steps{};               // PGD iterations
  double pgd_step_fraction{};    // PGD step as a fraction of eps
  double validation_fraction{};  // of the training flights, for early stopping
  double adadelta_rho{};
  double adadelta_eps{};
  double max_train_minutes{};  // wall-time cap of each detector training
  double weight_decay{};       // L2 on the detector's parameters, added to the gradient
  double input_noise{};        // std of Gaussian noise on the standardised training inputs
  // "none", or "balanced": each class weighs half of the training loss (and
  // of the validation loss that stops it), as in the paper's 1:1 data set.
  std::string class_weights{};
  // Share of the validation negatives the exported threshold lets through
  // (a false-alarm budget); 0: the sigmoid's midpoint, 0.5.
  double threshold_false_alarms{};
  // Which validation negatives the budget is applied to: "pooled" (clean,
  // benign and after-attack frames together) or "each_kind" (to each kind
  // apart: the exported threshold is the highest of the three).
  std::string threshold_negatives{};
  // The executive's alarm is on an exponential average of P(attack), this
  // the newest frame's weight (1: no averaging); exported into the bundle.
  double alarm_average_weight{};
  // ...and declares an attack when at least alarm_at_least of the last
  // alarm_of_last judged frames were above the threshold (`alarm_k_of_n`;
  // [1, 1]: each frame's own); exported into the bundle.
  int alarm_at_least{}, alarm_of_last{};
  // What the detector reads each step: "shap" (the frame's A x F matrix, the
  // paper's) or "shap_and_change" (also its change since the step before:
  // 2 A LSTM steps); exported into the bundle.
  std::string input{};
  int recovery_hold_steps{};  // steps the executive holds its last trusted command
  // The recovery navigation filter's vision gain (0: the gain search on the
  // clean calibration flights chooses it).
  double recovery_vision_gain{};
  int experiment_episodes{};  // per eps in table6 (paper: 30)
  int benign_episodes{};      // per benign perturbation in table6
};

// The minimum-fuel reference trajectory (sim/fuel_optimal.hpp,
// docs/fuel-optimal.md).
struct FuelOptimalParams {
  int intervals{};  // piecewise-constant thrust intervals N
  double
      touchdown_speed_mps{};  // m/s, largest final descent speed (below reward.success_speed_mps)
  double position_tolerance_m{};    // m, terminal position constraint tolerance
  double speed_tolerance_mps{};     // m/s, terminal lateral speed constraint tolerance
  double glide_slope_deg{};         // deg above the horizontal, z >= tan(angle) |p_xy|; 0 = off
  double smoothing_free_time_n{};   // N, eps of |F| = sqrt(|F|^2 + eps^2), free-t_f phase
  double smoothing_fixed_time_n{};  // N, eps in the fixed-t_f phase on the simulator's grid
  double min_final_time_s{};        // s, bounds of the free final time
  double max_final_time_s{};        // s
  int max_evaluations{};            // NLopt evaluation budget per solve
  std::string algorithm{};          // "LD_SLSQP", "LD_MMA", "LD_CCSAQ" or "AUGLAG_LD_LBFGS"
};

struct Scenario {
  std::filesystem::path file;  // where it was read from
  std::string sha256;          // of the file's bytes
  LanderParams lander;
  AtmosphereParams atmosphere;
  TerrainParams terrain;
  CameraParams camera;
  InitialState initial;
  RewardParams reward;
  EpisodeParams episode;
  BaselineParams baseline;
  NetworkWidths networks;
  SacParams sac;       // the paper's Table 3: the "paper" preset
  SacParams sac_fast;  // the cheaper preset that fits this machine's budget
  TrainParams train;
  DetectorParams detector;
  FuelOptimalParams fuel_optimal;
};

// Reads and validates a scenario. Throws jezero::InputError naming the file,
// the key and the expected type or range for malformed TOML, unknown keys,
// missing keys, wrong types and out-of-range values.
Scenario load_scenario(const std::filesystem::path& file);

}  // namespace jezero::sim
