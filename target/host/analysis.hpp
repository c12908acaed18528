#pragma once
// The timing figures of one task under one condition (host side): the
// distribution, its high-water marks, the i.i.d. tests and the
// probabilistic WCET from the extreme-value fits, against the deadline.
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <vector>

#include "common/stats.hpp"
#include "target/host/evt.hpp"
#include "target/host/iid.hpp"

namespace jezero::wcet {

struct HighWaterMark {
  int index = 0;     // activation (0-based) that set a new maximum
  double value = 0;  // us
};

struct TaskTiming {
  std::string task;                      // "gnc" or "monitor"
  std::string condition;                 // e.g. "cold, co-runner"
  std::vector<double> us;                // every activation, in order
  Summary summary;                       // us
  double median = 0, p99 = 0, p999 = 0;  // us, nearest rank
  std::vector<HighWaterMark> high_water;
  IidVerdict iid;
  int block = 0;  // activations per block maximum
  EvFit gumbel, gev;
  double pwcet_gumbel = 0, pwcet_gev = 0;  // us at p_exceed per activation
  double pwcet = 0;                        // us: the Gumbel fit's, never below the max observed
  bool heavy_tail = false;  // GEV shape above kHeavyTailXi: the Gumbel may be optimistic
  double p_exceed = 0;      // per activation
  double deadline_us = 0;
  double margin_us = 0;  // deadline - pwcet
  bool fitted = false;   // enough maxima for a fit
};

inline constexpr double kHeavyTailXi = 0.1;

// Nearest-rank quantile q in (0, 1] of unsorted values.
double quantile(std::vector<double> v, double q);
std::vector<HighWaterMark> high_water_marks(const std::vector<double>& v);
TaskTiming analyse(std::string task, std::string condition, std::vector<double> us, int block,
                   double p_exceed, double deadline_us);
nlohmann::json to_json(const TaskTiming& t, bool with_samples);

}  // namespace jezero::wcet
