// Markdown, JSON and PNG of the WCET report.
#include "target/host/report.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

#include "common/atomic_file.hpp"
#include "common/plot.hpp"
#include "target/host/evt.hpp"

namespace jezero::wcet {

namespace {

std::string us(double v) { return v >= 1000 ? fmt::format("{:.0f}", v) : fmt::format("{:.1f}", v); }
std::string pval(double p) {
  return p < 1e-4 ? fmt::format("{:.1e}", p) : fmt::format("{:.3f}", p);
}

EvFit fit_of(const nlohmann::json& j) {
  EvFit f;
  f.family = j.at("family");
  f.mu = j.at("mu");
  f.sigma = j.at("sigma");
  f.xi = j.at("xi");
  return f;
}

const cv::Scalar kPalette[] = {{200, 80, 0},  {0, 0, 200},  {0, 150, 0},  {150, 0, 150},
                               {0, 140, 220}, {90, 90, 90}, {200, 200, 0}};

std::vector<Panel> panels(const nlohmann::json& r) {
  std::vector<Panel> out;
  for (const char* task : {"gnc", "monitor"}) {
    Panel hist{fmt::format("{} task: execution time histogram", task), "us", "activations", {}};
    Panel exc{fmt::format("{} task: exceedance per activation", task), "us", "log10 P(X > x)", {}};
    int c = 0;
    double worst_pwcet = 0;
    const nlohmann::json* worst = nullptr;
    for (const auto& t : r["host"]["tasks"]) {
      if (t["task"] != task) continue;
      std::vector<double> v = t["samples_us"].get<std::vector<double>>();
      std::sort(v.begin(), v.end());
      const cv::Scalar col = kPalette[c++ % 7];
      // Histogram as a step line over 40 bins between the 0.1 % and 100 % points.
      const double lo = v[v.size() / 1000], hi = v.back();
      const int bins = 40;
      const double w = std::max(1e-9, (hi - lo) / bins);
      std::vector<double> cnt(bins, 0);
      for (double x : v)
        cnt[static_cast<std::size_t>(std::clamp(static_cast<int>((x - lo) / w), 0, bins - 1))] += 1;
      Series h{{}, {}, col, t["condition"], 1};
      for (int b = 0; b < bins; ++b) {
        h.x.insert(h.x.end(), {lo + b * w, lo + (b + 1) * w});
        h.y.insert(h.y.end(), {cnt[static_cast<std::size_t>(b)], cnt[static_cast<std::size_t>(b)]});
      }
      hist.series.push_back(h);
      Series e{{}, {}, col, t["condition"], 1};
      const double n = static_cast<double>(v.size());
      for (std::size_t i = 0; i + 1 < v.size(); ++i) {
        e.x.push_back(v[i]);
        e.y.push_back(std::log10((n - static_cast<double>(i) - 1) / n));
      }
      exc.series.push_back(e);
      if (t["fitted"].get<bool>() && t["pwcet_us"].get<double>() > worst_pwcet) {
        worst_pwcet = t["pwcet_us"];
        worst = &t;
      }
    }
    if (worst) {
      // The fitted tails of the condition with the largest pWCET, down to 1e-9.
      const int block = (*worst)["block"];
      const double p = (*worst)["p_exceed_per_activation"];
      for (const char* fam : {"gumbel", "gev"}) {
        const EvFit f = fit_of((*worst)[fam]);
        Series s{{},
                 {},
                 fam == std::string("gumbel") ? cv::Scalar(0, 0, 0) : cv::Scalar(0, 100, 255),
                 fmt::format("{} fit ({})", fam, (*worst)["condition"].get<std::string>()),
                 2};
        const double x0 = (*worst)["median_us"], x1 = pwcet(f, block, p);
        for (int i = 0; i <= 100; ++i) {
          const double x = x0 + (x1 - x0) * i / 100.0;
          const double q = exceedance_per_activation(f, block, x);
          if (q > 0) {
            s.x.push_back(x);
            s.y.push_back(std::log10(q));
          }
        }
        exc.series.push_back(s);
      }
    }
    out.push_back(hist);
    out.push_back(exc);
  }
  return out;
}

}  // namespace

std::string report_markdown(const nlohmann::json& r) {
  std::string md = "# WCET report\n\n";
  md += fmt::format("Bundle `{}`, generated code `{}`.\n\n", r["bundle"].get<std::string>(),
                    r["generated_dir"].get<std::string>());
  md += fmt::format("Inputs: {} activation records, {} pass(es) per condition. {}\n\n",
                    r["inputs"]["count"].get<int>(), r["inputs"]["repeat"].get<int>(),
                    r["inputs"]["note"].get<std::string>());
  md += fmt::format(
      "Deadline: {} us (the control period). pWCET: the time exceeded with probability {:g} "
      "per activation, from the Gumbel maximum-likelihood fit of block maxima (the GEV fit "
      "beside it; a shape above 0.1 is flagged as a heavy tail), never below the maximum "
      "observed.\n\n",
      r["deadline_us"].get<double>(), r["p_exceed_per_activation"].get<double>());
  md += "## Warnings\n\n";
  if (r["warnings"].empty())
    md += "None: every measuring thread was pinned and ran SCHED_FIFO with all memory locked.\n\n";
  for (const auto& w : r["warnings"]) md += "- **" + w.get<std::string>() + "**\n";
  if (!r["warnings"].empty()) md += "\n";

  md += "## Host execution times (us)\n\n";
  md +=
      "| task | condition | n | mean | median | p99.9 | max | high-water marks | Ljung-Box p | "
      "runs p | "
      "KS halves p | block | Gumbel pWCET | GEV pWCET (xi) | pWCET | margin to deadline |\n";
  md += "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& t : r["host"]["tasks"]) {
    const auto& s = t["summary_us"];
    const auto& iid = t["iid"];
    const bool fitted = t["fitted"];
    std::string iid_note = iid["independent"].get<bool>() ? "" : " (i.i.d. rejected)";
    if (t.value("heavy_tail", false)) iid_note += " (GEV: heavy tail)";
    md += fmt::format(
        "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {}{} | {} ({:.2f} "
        "%) |\n",
        t["task"].get<std::string>(), t["condition"].get<std::string>(), s["n"].get<int>(),
        us(s["mean"]), us(t["median_us"]), us(t["p999_us"]), us(s["max"]),
        t["high_water_marks"].size(), pval(iid["ljung_box"]["p_value"]),
        pval(iid["runs"]["p_value"]), pval(iid["ks_halves"]["p_value"]), t["block"].get<int>(),
        fitted ? us(t["pwcet_gumbel_us"]) : "-",
        fitted ? fmt::format("{} ({:.3f})", us(t["pwcet_gev_us"]), t["gev"]["xi"].get<double>())
               : "-",
        us(t["pwcet_us"]), iid_note, us(t["margin_us"]),
        100.0 * t["margin_us"].get<double>() / t["deadline_us"].get<double>());
  }
  md += "\nHigh-water marks: how many activations set a new maximum (the last one is the max).\n\n";
  const auto& pair = r["host"]["pair"];
  if (!pair.is_null() && !pair.empty())
    md += fmt::format(
        "Both rate groups at once (period {} us, monitor half a period after the GNC task{}): "
        "monitor "
        "judged {}, idle {}, skipped {} GNC cycles; GNC activations without last cycle's decision: "
        "{}.\n\n",
        pair["period_us"].get<int>(),
        pair.value("period_auto", false)
            ? "; the period is twice the longest single-task activation, so neither real-time "
              "thread is busy more than half the time"
            : "",
        pair["monitor"]["judged"].get<int>(), pair["monitor"]["idle"].get<int>(),
        pair["monitor"]["skipped"].get<int>(), pair["stale_decisions"].get<int>());
  if (!r["host"]["grants"].empty())
    md += "Cold activations: " + r["host"]["grants"][0]["flush"].get<std::string>() +
          ". Between activations the measuring thread sleeps as long as it was busy, so "
          "SCHED_FIFO stays inside the kernel's real-time budget (" +
          r["host"]["grants"][0].value("rt_budget", std::string("?")) +
          ") and is never throttled.\n\n";
  if (!r["host"]["corunner"].get<std::string>().empty())
    md += "Co-runner on the other core: `" + r["host"]["corunner"].get<std::string>() + "`.\n\n";

  md +=
      "## Stack (bytes)\n\n| build | GNC task | monitor task | deepest GNC chain "
      "|\n|---|---|---|---|\n";
  auto chain = [](const nlohmann::json& b) {
    std::string s;
    for (const auto& f : b["chain"]) {
      std::string n = f.get<std::string>();
      if (auto p = n.find('('); p != std::string::npos) n = n.substr(0, p);
      if (auto p = n.rfind(' '); p != std::string::npos) n = n.substr(p + 1);
      s += (s.empty() ? "" : " > ") + n;
    }
    return s;
  };
  md += fmt::format(
      "| host, -fcallgraph-info | {} | {} | {} |\n", r["stack"]["host"]["gnc"]["bytes"].get<long>(),
      r["stack"]["host"]["monitor"]["bytes"].get<long>(), chain(r["stack"]["host"]["gnc"]));
  for (const auto& m : r["mcu"]) {
    long pg = 0, pm = 0;
    for (const auto& rec : m["records"]) {
      pg = std::max(pg, rec["gnc_stack_painted_bytes"].get<long>());
      pm = std::max(pm, rec["monitor_stack_painted_bytes"].get<long>());
    }
    md += fmt::format("| {}, -fcallgraph-info | {} | {} | {} |\n", m["target"].get<std::string>(),
                      m["stack"]["gnc"]["bytes"].get<long>(),
                      m["stack"]["monitor"]["bytes"].get<long>(), chain(m["stack"]["gnc"]));
    md += fmt::format("| {}, painted high-water mark | {} | {} | |\n",
                      m["target"].get<std::string>(), pg, pm);
  }
  md +=
      "\nCall-graph bounds count library callees (memset, memcpy) as 0 bytes; the painted mark is "
      "measured under QEMU (resolution: the 16 B margin and the painter's frame).\n\n";

  if (!r["mcu"].empty()) {
    md += "## Cortex-M builds (QEMU, -icount)\n\n";
    md +=
        "| target | image text / data / bss | flight code ROM | flight code RAM: arenas + "
        "executive "
        "(+ stack) | GNC instructions | monitor instructions |\n|---|---|---|---|---|---|\n";
    for (const auto& m : r["mcu"]) {
      double gmin = 1e300, gmax = 0, mmin = 1e300, mmax = 0;
      for (const auto& rec : m["records"]) {
        gmin = std::min(gmin, rec["gnc_instructions"].get<double>());
        gmax = std::max(gmax, rec["gnc_instructions"].get<double>());
        mmin = std::min(mmin, rec["monitor_instructions"].get<double>());
        mmax = std::max(mmax, rec["monitor_instructions"].get<double>());
      }
      md += fmt::format(
          "| {} | {} / {} / {} | {} | {} + {} (+ {}) | {:.0f} .. {:.0f} | {:.0f} .. {:.0f} |\n",
          m["target"].get<std::string>(), m["text"].get<long>(), m["data"].get<long>(),
          m["bss"].get<long>(), m["flight_code"]["rom_bytes"].get<long>(),
          m["flight_code"]["ram_bytes"].get<long>(),
          m["flight_code"]["executive_static_bytes"].get<long>(),
          std::max(m["stack"]["gnc"]["bytes"].get<long>(),
                   m["stack"]["monitor"]["bytes"].get<long>()),
          gmin, gmax, mmin, mmax);
    }
    md +=
        "\nInstruction counts per activation over the embedded records (min .. max), "
        "deterministic: "
        "QEMU counts instructions, not cycles (no pipeline, cache or wait-state model). The image "
        "holds the embedded input frames; the flight code is `libjezero_wcet_flight.a` "
        "(generated code + executive).\n\n";
    for (const auto& m : r["mcu"])
      md += "- " + m["target"].get<std::string>() + ": `" + m["command"].get<std::string>() + "`\n";
    md += "\n";
  }
  md += "![histograms and exceedance](report.png)\n";
  return md;
}

void write_report(const nlohmann::json& report, const std::filesystem::path& out_dir) {
  std::filesystem::create_directories(out_dir);
  write_file_atomic(out_dir / "report.json", report.dump(1) + "\n");
  write_file_atomic(out_dir / "report.md", report_markdown(report));
  write_panels_png(out_dir / "report.png", panels(report), 2);
}

}  // namespace jezero::wcet
