#pragma once
// `jezero experiment table6`: the agents and the detector in the loop (paper
// Sec. 4.3, Table 6). Per eps, `episodes` descents: a clean flight gives the
// episode's length, FGSM then starts at a random step of it and lasts
// attack_steps frames or until touchdown. Measured beside the paper's
// landing success and in-loop detection accuracy (Eq. 26, over every frame
// of the attacked flights): TPR, FPR, AUROC, TPR at 1 % FPR, the detection
// delay from the onset, PGD frames detected by the FGSM-trained detector,
// false alarms on benign perturbations (Gaussian noise sigma = eps, blur,
// brightness +-10 %) beside a control (the same windows, the camera
// untouched), and landing success with the two recovery executives:
// holding the last trusted command, and dead reckoning (the guidance law on
// a navigation filter fitted first on clean calibration flights).
#include <cstdint>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "sim/scenario.hpp"
#include "sim/terrain.hpp"

namespace jezero::trainer {

struct Table6Options {
  std::filesystem::path bundle_dir;
  int episodes = 30;  // per eps ([detector] experiment_episodes)
  std::uint64_t first_seed = 3000000;
  int navigation_flights = 100;  // clean calibration flights of the navigation filter
  std::uint64_t navigation_seed = 3500000;
  int confirm_alarms = 1;  // consecutive suspect frames before the executive distrusts the camera
  bool distrust_on_alarm = false;   // ...or consecutive alarms (the bundle's k of n)
  unsigned recovery_bands = 0b111;  // bit k - 1: recovery acts in agent k's band
  // The executive's alarm threshold: the P(attack) quantile that gives this
  // share of alarms on the clean calibration flights (0: the detector's own).
  double recovery_false_alarms = 0.01;
  // The navigation filter's vision gain, over the scenario's
  // recovery_vision_gain (0: searched on the clean calibration flights,
  // navigation_filter.hpp).
  std::optional<double> vision_gain;
  // If set, every monitored frame of the FGSM, PGD and benign flights (kind,
  // eps, seed, step, agent, attacked, P(attack), its average, the verdict)
  // goes to this CSV, so that an alarm rule can be judged offline on the
  // same flights.
  std::filesystem::path frames_csv;
};

nlohmann::json experiment_table6(const sim::Scenario& sc,
                                 std::shared_ptr<const sim::Terrain> terrain,
                                 const Table6Options& options);
std::string table6_markdown(const nlohmann::json& r);

}  // namespace jezero::trainer
