// Per-task timing analysis for the WCET report.
#include "target/host/analysis.hpp"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <stdexcept>

namespace jezero::wcet {

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const auto rank = static_cast<std::size_t>(std::ceil(q * static_cast<double>(v.size())));
  return v[std::clamp<std::size_t>(rank, 1, v.size()) - 1];
}

std::vector<HighWaterMark> high_water_marks(const std::vector<double>& v) {
  std::vector<HighWaterMark> out;
  for (std::size_t i = 0; i < v.size(); ++i)
    if (out.empty() || v[i] > out.back().value) out.push_back({static_cast<int>(i), v[i]});
  return out;
}

TaskTiming analyse(std::string task, std::string condition, std::vector<double> us, int block,
                   double p_exceed, double deadline_us) {
  if (us.size() < 8)
    throw std::invalid_argument(task + ", " + condition + ": fewer than 8 samples");
  TaskTiming t;
  t.task = std::move(task);
  t.condition = std::move(condition);
  t.us = std::move(us);
  t.summary = summarize(t.us);
  t.median = quantile(t.us, 0.5);
  t.p99 = quantile(t.us, 0.99);
  t.p999 = quantile(t.us, 0.999);
  t.high_water = high_water_marks(t.us);
  t.iid = iid_tests(t.us);
  t.p_exceed = p_exceed;
  t.deadline_us = deadline_us;
  // At least 10 maxima: shrink the block for short runs (CTest).
  t.block = std::max(1, std::min(block, static_cast<int>(t.us.size()) / 10));
  const std::vector<double> maxima = block_maxima(t.us, t.block);
  if (maxima.size() >= 10) {
    t.fitted = true;
    t.gumbel = fit_gumbel(maxima);
    t.gev = fit_gev(maxima);
    t.pwcet_gumbel = pwcet(t.gumbel, t.block, p_exceed);
    t.pwcet_gev = pwcet(t.gev, t.block, p_exceed);
    // The Gumbel tail is the measurement-based convention (the GEV's shape
    // estimate from tens of maxima is too uncertain to extrapolate to 1e-9);
    // the GEV stays beside it in the report, with a flag on a heavy tail.
    t.pwcet = t.gumbel.converged ? t.pwcet_gumbel : t.pwcet_gev;
    t.heavy_tail = t.gev.converged && t.gev.xi > kHeavyTailXi;
    // Never below what was seen.
    t.pwcet = std::max(t.pwcet, t.summary.max);
  } else {
    t.pwcet = t.summary.max;
  }
  t.margin_us = deadline_us - t.pwcet;
  return t;
}

nlohmann::json to_json(const TaskTiming& t, bool with_samples) {
  nlohmann::json hw = nlohmann::json::array();
  for (const auto& h : t.high_water) hw.push_back({{"index", h.index}, {"us", h.value}});
  nlohmann::json j = {{"task", t.task},
                      {"condition", t.condition},
                      {"summary_us", jezero::to_json(t.summary)},
                      {"median_us", t.median},
                      {"p99_us", t.p99},
                      {"p999_us", t.p999},
                      {"high_water_marks", hw},
                      {"iid", to_json(t.iid)},
                      {"block", t.block},
                      {"fitted", t.fitted},
                      {"p_exceed_per_activation", t.p_exceed},
                      {"pwcet_gumbel_us", t.pwcet_gumbel},
                      {"pwcet_gev_us", t.pwcet_gev},
                      {"pwcet_us", t.pwcet},
                      {"heavy_tail", t.heavy_tail},
                      {"deadline_us", t.deadline_us},
                      {"margin_us", t.margin_us}};
  if (t.fitted) {
    j["gumbel"] = to_json(t.gumbel);
    j["gev"] = to_json(t.gev);
  }
  if (with_samples) j["samples_us"] = t.us;
  return j;
}

}  // namespace jezero::wcet
