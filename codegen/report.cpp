#include "codegen/report.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "codegen/reference.hpp"
#include "nn/networks.hpp"

namespace jezero::codegen {

ErrorFigures measure_errors(const Quantised& qz, const std::vector<FramePair>& frames,
                            int shap_frames) {
  const QFlight& q = qz.q;
  ErrorFigures e;
  std::vector<std::int16_t> f(static_cast<std::size_t>(q.features));
  std::vector<std::int16_t> act(static_cast<std::size_t>(q.actions));
  std::vector<std::int16_t> s(static_cast<std::size_t>(q.features * q.actions));
  const std::size_t every =
      std::max<std::size_t>(1, frames.size() / static_cast<std::size_t>(std::max(1, shap_frames)));
  for (std::size_t k = 0; k < q.agents.size(); ++k) {
    const QAgent& a = q.agents[k];
    const FAgent& fa = qz.agents[k];
    AgentErrors ae;
    ae.index = a.index;
    const double ff = std::ldexp(1.0, -a.extractor.back().out_frac);
    double sum = 0.0, shap_sum = 0.0;
    // The detector's previous matrices (float and fixed): the last ones judged.
    std::vector<double> phi_last;
    std::vector<std::int16_t> s_last;
    for (std::size_t i = 0; i < frames.size(); ++i) {
      const FAgentTrace t = run_agent(fa, frames[i].t.data(), frames[i].prev.data());
      ref::agent(q, a, frames[i].t.data(), frames[i].prev.data(), f.data(), act.data());
      // An ensemble's thrust is its mean's, float against fixed; the split
      // below stays the agent's own network's (what the features feed).
      std::vector<double> band = t.actions();
      std::vector<std::int16_t> own = act;
      if (!a.draws.empty()) {
        band = band_actions(fa, t.actions(), frames[i].t.data(), frames[i].prev.data());
        ref::network(q, a, frames[i].t.data(), frames[i].prev.data(), f.data(), own.data());
      }
      const double scale[3] = {q.thrust_xy_max_n, q.thrust_xy_max_n, q.thrust_z_max_n / 2.0};
      std::vector<double> fq(f.size());
      for (std::size_t j = 0; j < f.size(); ++j) fq[j] = f[j] * ff;
      std::vector<std::vector<double>> pre, post;
      run_head(fa, fq, pre, post);
      for (int j = 0; j < q.actions; ++j) {
        const std::size_t jj = static_cast<std::size_t>(j);
        const double sc = scale[std::min(j, 2)];
        const double err = std::abs(band[jj] - act[jj] / 32768.0) * sc;
        ae.thrust_max_n = std::max(ae.thrust_max_n, err);
        ae.thrust_from_features_max_n = std::max(ae.thrust_from_features_max_n,
                                                 std::abs(post.back()[jj] - t.actions()[jj]) * sc);
        ae.thrust_head_own_max_n =
            std::max(ae.thrust_head_own_max_n, std::abs(own[jj] / 32768.0 - post.back()[jj]) * sc);
        sum += err;
      }
      for (int j = 0; j < q.features; ++j)
        ae.features_max =
            std::max(ae.features_max, std::abs(t.features()[static_cast<std::size_t>(j)] -
                                               f[static_cast<std::size_t>(j)] * ff));
      ++ae.frames;
      if (i % every != 0) continue;
      // SHAP and detector: fixed on the fixed features, float on the float ones.
      const std::vector<double> phi = run_shap(fa, t.features(), qz.backgrounds[k], nullptr);
      const std::vector<double> phi_fq = run_shap(fa, fq, qz.backgrounds[k], nullptr);
      ref::shap(q, a, f.data(), s.data());
      const double sf = std::ldexp(1.0, -q.shap_frac);
      for (std::size_t j = 0; j < phi.size(); ++j) {
        const double err = std::abs(phi[j] - s[j] * sf);
        ae.shap_max = std::max(ae.shap_max, err);
        ae.shap_from_features_max =
            std::max(ae.shap_from_features_max, std::abs(phi_fq[j] - phi[j]));
        ae.shap_own_max = std::max(ae.shap_own_max, std::abs(s[j] * sf - phi_fq[j]));
        ae.shap_scale = std::max(ae.shap_scale, std::abs(phi[j]));
        shap_sum += err;
      }
      bool attack = false;
      const FDetector& fdet = qz.detectors.at(static_cast<std::size_t>(a.detector));
      // Detectors that read the change get the float and the fixed rows of
      // the change since the frame judged before (none at the first).
      const auto with_change = [&](const std::vector<double>& x,
                                   const std::vector<double>& before) {
        return nn::detector_input(x, before.empty() ? nullptr : &before, q.detector_reads_change);
      };
      const double p = run_detector(fdet, with_change(phi, phi_last));
      const double pq =
          ref::detector(q, a.index, s.data(), s_last.empty() ? nullptr : s_last.data(), &attack) /
          32768.0;
      ae.p_attack_max = std::max(ae.p_attack_max, std::abs(p - pq));
      std::vector<double> sq(s.size()), sq_last;
      for (std::size_t j = 0; j < s.size(); ++j) sq[j] = s[j] * sf;
      for (const std::int16_t v : s_last) sq_last.push_back(v * sf);
      const double p_on_fixed = run_detector(fdet, with_change(sq, sq_last));
      phi_last = phi;
      s_last = s;
      ae.p_attack_from_shap_max = std::max(ae.p_attack_from_shap_max, std::abs(p_on_fixed - p));
      ae.p_attack_detector_own_max =
          std::max(ae.p_attack_detector_own_max, std::abs(pq - p_on_fixed));
      ++ae.shap_frames;
    }
    ae.thrust_mean_n = sum / (static_cast<double>(ae.frames) * q.actions);
    ae.shap_mean = shap_sum / (std::max(1, ae.shap_frames) * static_cast<double>(s.size()));
    ae.shap_bound =
        std::max(kMaxShapErrorRel * ae.shap_scale, kShapErrorLsb * std::ldexp(1.0, -q.shap_frac));
    e.agents.push_back(ae);
  }
  return e;
}

namespace {

std::string num(double v) {
  if (std::isnan(v)) return "-";
  return fmt::format("{:.4g}", v);
}

void tensor_table(std::string& s, const std::vector<TensorInfo>& ts) {
  s += "| tensor | values | format | format max | calibration max | headroom (bits) | interval max "
       "| "
       "saturated / seen |\n|---|---|---|---|---|---|---|---|\n";
  for (const TensorInfo& t : ts)
    s += fmt::format("| {} | {} | Q{}.{} | {} | {} | {} | {} | {} / {} |\n", t.name, t.size,
                     t.word_bits - 1 - t.frac, t.frac, num(t.format_max()), num(t.calib_max),
                     t.calib_max > 0 ? num(t.headroom_bits()) : "-", num(t.interval_max),
                     t.saturated, t.samples);
}

// The chosen accumulation: int32, int64 with int32 blocks, or int64 per product.
std::string accumulation(bool acc64, int block, const char* unit) {
  if (!acc64) return "int32";
  return block > 0 ? fmt::format("int64, int32 blocks of {} {}", block, unit) : "int64 per product";
}

void layer_table(std::string& s, const std::vector<QLayer>& ls) {
  s += "| layer | kind | in x out | act | w format | accumulator | proved max acc (LSB) | partial "
       "sums (LSB) | shift |\n"
       "|---|---|---|---|---|---|---|---|---|\n";
  for (const QLayer& l : ls) {
    const bool conv = l.kind == QLayer::Kind::Conv;
    s += fmt::format(
        "| {} | {} | {} x {} | {} | Q{} | {} Q{}{} | {:.4g} | [{:.4g}, {:.4g}] | {} |\n", l.name,
        conv ? "conv3x3" : "dense", l.in, l.out, qact_name(l.act), l.w_frac,
        accumulation(l.acc64, l.block, conv ? "channels" : "inputs") +
            (l.acc64 && l.block > 0 && l.split ? ", weights split 8 + 8 bits" : ""),
        l.acc_frac(), l.split_note(), l.acc_bound, static_cast<double>(l.acc_lo),
        static_cast<double>(l.acc_hi), l.shift());
  }
}

// A figure's split into its two causes, one row per agent.
void split_table(std::string& s, const char* caption, const char* first, const char* second,
                 const ErrorFigures& err, double AgentErrors::*a, double AgentErrors::*b) {
  s += fmt::format("\n{}\n\n| agent | {} | {} |\n|---|---|---|\n", caption, first, second);
  for (const AgentErrors& e : err.agents)
    s += fmt::format("| {} | {} | {} |\n", e.index, num(e.*a), num(e.*b));
}

}  // namespace

std::vector<std::string> over_bounds(const ErrorFigures& e) {
  std::vector<std::string> out;
  auto check = [&](int agent, const char* what, double v, double bound) {
    if (v > bound)
      out.push_back(fmt::format("agent {}: {} {} > {}", agent, what, num(v), num(bound)));
  };
  for (const AgentErrors& a : e.agents) {
    check(a.index, "max thrust error (N)", a.thrust_max_n, kMaxThrustErrorN);
    check(a.index, "mean thrust error (N)", a.thrust_mean_n, kMeanThrustErrorN);
    check(a.index, "max SHAP error", a.shap_max, a.shap_bound);
    check(a.index, "max P(attack) error", a.p_attack_max, kMaxAttackProbError);
  }
  return out;
}

std::string report_markdown(const Quantised& qz, const Emitted& e, const ErrorFigures& err,
                            const std::string& calibration_note, std::size_t calibration_frames) {
  const QFlight& q = qz.q;
  std::string s = fmt::format(
      "# Generation report\n\nGenerated by jezero codegen {} from bundle manifest {}.\n\n"
      "Calibration: {} frame pairs ({}).\n\n",
      kGeneratorVersion, q.bundle_sha256, calibration_frames, calibration_note);
  s += "## Sizes\n\n| network | parameters | MACs per step | ROM bytes |\n|---|---|---|---|\n";
  for (const QAgent& a : q.agents) {
    const auto sizes = [&](const QNetwork& n, const std::string& what) {
      std::int64_t p = 0, m = 0, rom = 0;
      for (const auto* ls : {&n.conv, &n.extractor, &n.head})
        for (const QLayer& l : *ls) {
          p += l.params();
          m += l.macs() * (ls == &n.conv ? 2 : 1);
          rom += static_cast<std::int64_t>(l.w.size() * 2 + l.b.size() * (l.acc64 ? 8 : 4));
        }
      s += fmt::format("| {} | {} | {} | {} |\n", what, p, m, rom);
    };
    sizes(a, fmt::format("agent {} (extractor + head)", a.index));
    for (std::size_t d = 0; d < a.draws.size(); ++d)
      sizes(a.draws[d], fmt::format("agent {} draw {} of {} (extractor + head; the GNC step flies "
                                    "their mean)",
                                    a.index, d + 2, a.networks()));
    std::int64_t sm = 0, srom = static_cast<std::int64_t>(a.bg_features.size() * 2 +
                                                          a.bg_weights_q16.size() * 4);
    for (std::size_t l = 0; l < a.head.size(); ++l) {
      sm += static_cast<std::int64_t>(q.actions) * a.head[l].in * a.head[l].out * a.background;
      srom +=
          static_cast<std::int64_t>(a.shap[l].bg_wide.size() * 4 + a.shap[l].bg_post.size() * 2);
    }
    s += fmt::format("| agent {} DeepSHAP ({} background samples) | - | {} | {} |\n", a.index,
                     a.background, sm, srom);
  }
  for (const QDetector& d : q.detectors) {
    std::int64_t dp = static_cast<std::int64_t>(d.w.size() + d.r.size() + d.b.size());
    std::int64_t dm = 3 * static_cast<std::int64_t>(d.w.size() + d.r.size());
    for (const QLayer& l : d.head) {
      dp += l.params();
      dm += l.macs();
    }
    std::string watches;
    for (const QAgent& a : q.agents)
      if (&q.detector_of(a) == &d)
        watches += fmt::format("{}{}", watches.empty() ? "" : ", ", a.index);
    s += fmt::format("| {} (watches agent{} {}) | {} | {} | - |\n", d.name,
                     q.detectors.size() == 1 ? "s" : "", watches, dp, dm);
  }
  s += fmt::format("| tables (tanh, sigmoid) | - | - | {} |\n\n", 8 * q.tanh_table.size());
  s += fmt::format(
      "RAM: GNC arena {} bytes (without liveness reuse {}) + wide head trace {} bytes; monitor "
      "arena {} bytes + wide head trace {} bytes + SHAP accumulator {} bytes.\n\n",
      2 * e.gnc.words, 2 * e.gnc.naive_words, 4 * e.wide_words, 2 * e.monitor.words,
      4 * e.wide_words, 8 * q.actions * q.features);

  s += "## Float against fixed point (calibration frames)\n\n";
  for (const QAgent& a : q.agents)
    if (!a.draws.empty())
      s += fmt::format(
          "Agent {} is an ensemble of {} networks: its thrust errors compare the float mean "
          "of their actions with the fixed one (the Q15 mean, rounded to nearest, ties away "
          "from zero); its features, SHAP values and the thrust split are its own network's.\n\n",
          a.index, a.networks());
  s += fmt::format(
      "Bounds: max thrust error {} N, mean {} N; max SHAP error {} of the agent's largest |SHAP| "
      "or {} LSB of Q{} when larger; P(attack) {}.\n\n",
      kMaxThrustErrorN, kMeanThrustErrorN, kMaxShapErrorRel, kShapErrorLsb, q.shap_frac,
      kMaxAttackProbError);
  s += "| agent | frames | max thrust err (N) | mean thrust err (N) | max feature err | SHAP "
       "frames | max SHAP err | relative | SHAP bound | mean SHAP err | max abs SHAP | max "
       "P(attack) err |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const AgentErrors& a : err.agents)
    s += fmt::format("| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |\n", a.index,
                     a.frames, num(a.thrust_max_n), num(a.thrust_mean_n), num(a.features_max),
                     a.shap_frames, num(a.shap_max), num(a.shap_rel()), num(a.shap_bound),
                     num(a.shap_mean), num(a.shap_scale), num(a.p_attack_max));
  const std::vector<std::string> over = over_bounds(err);
  s += "\nBackgrounds in the features format:";
  for (const QAgent& a : q.agents)
    s += a.bg_rounding_max == 0.0
             ? fmt::format(" agent {} exact (Q{});", a.index, a.extractor.back().out_frac)
             : fmt::format(
                   " agent {} rounded to Q{} (max change {}: float DeepSHAP explains "
                   "against the unrounded one, docs/codegen.md);",
                   a.index, a.extractor.back().out_frac, num(a.bg_rounding_max));
  s.back() = '.';
  s += "\n";
  if (over.empty()) {
    s += "\nEvery figure is within its bound.\n";
  } else {
    s += "\n**Over its bound** (the verifier's closed loop says what it costs):\n\n";
    for (const std::string& o : over) s += "- " + o + "\n";
  }
  split_table(s,
              "Split of the max thrust error (N): from the features' error (float head on the "
              "fixed features) and the head's own rounding (fixed head against float head on the "
              "same features).",
              "from features", "head's own", err, &AgentErrors::thrust_from_features_max_n,
              &AgentErrors::thrust_head_own_max_n);
  split_table(s,
              "Split of the max SHAP error: from the features' error (float DeepSHAP on the fixed "
              "features) and the integer DeepSHAP's own rounding (against float DeepSHAP on the "
              "same features).",
              "from features", "DeepSHAP's own", err, &AgentErrors::shap_from_features_max,
              &AgentErrors::shap_own_max);
  split_table(s,
              "Split of the max P(attack) error: from the SHAP values' error (float detector on "
              "the fixed SHAP) and the detector's own rounding (fixed detector against float "
              "detector on the same SHAP).",
              "from SHAP", "detector's own", err, &AgentErrors::p_attack_from_shap_max,
              &AgentErrors::p_attack_detector_own_max);
  s += "\n## Formats\n\nInterval max: proved by interval arithmetic from the input bounds "
       "(frames in [0, 1]), clipped at each tensor's format. Saturated: integer results clamped on "
       "the calibration data (integer reference).\n\n";
  for (const QAgent& a : q.agents) {
    s +=
        fmt::format("### Agent {} (floor {} cm)\n\n", a.index,
                    a.alt_min_cm == INT32_MIN ? std::string("-inf") : std::to_string(a.alt_min_cm));
    layer_table(s, a.conv);
    for (const QLayer& l : a.extractor) layer_table(s, {l});
    layer_table(s, a.head);
    s += "\n";
    tensor_table(s, a.tensors);
    s += "\nDeepSHAP multipliers:\n\n| layer | M format | accumulator | proved max acc (LSB) "
         "|\n|---|---|---|---|\n";
    for (std::size_t l = 0; l < a.shap.size(); ++l)
      s += fmt::format("| head{} | Q{} | {} | {:.4g} |\n", l, a.shap[l].m_frac,
                       accumulation(a.shap[l].acc64, a.shap[l].block, "rows"), a.shap[l].acc_bound);
    s += "\n";
    for (std::size_t d = 0; d < a.draws.size(); ++d) {
      const QNetwork& n = a.draws[d];
      s += fmt::format("#### Agent {}, draw {} of {}\n\n", a.index, d + 2, a.networks());
      layer_table(s, n.conv);
      for (const QLayer& l : n.extractor) layer_table(s, {l});
      layer_table(s, n.head);
      s += "\n";
      tensor_table(s, n.tensors);
      s += "\n";
    }
  }
  s += fmt::format(
      "### SHAP and detector{}\n\nSHAP values Q{} (mean over the background in int64, "
      "Q16 weights).\n\n",
      q.detectors.size() == 1 ? "" : "s", q.shap_frac);
  std::vector<TensorInfo> ts{q.shap_info};
  if (q.detector_reads_change) ts.push_back(q.shap_change_info);
  for (const QDetector& d : q.detectors) {
    s += fmt::format(
        "{}: LSTM x Q{}, W Q{}, R Q{}, accumulator Q{} (proved max {:.4g} LSB), summed {}; {} "
        "steps ({}); gates Q12 -> tables -> Q15, cell Q12 (|c| <= {} after {} steps), h Q15. "
        "Threshold {} (Q15).\n\n",
        d.name, d.x_frac, d.w_frac, d.r_frac, d.acc_frac(), d.acc_bound, d.plan_note(),
        q.detector_steps(),
        q.detector_reads_change ? "the SHAP rows, then their change since the step before"
                                : "the SHAP rows",
        q.detector_steps(), q.detector_steps(), d.attack_threshold_q15);
    layer_table(s, d.head);
    s += "\n";
    ts.insert(ts.end(), d.tensors.begin(), d.tensors.end());
  }
  s += fmt::format(
      "The executive alarms on an exponential average of P(attack), the newest frame weighted "
      "{} / 32768 (target/alarm_filter.hpp{}), when it was above the agent's threshold in at "
      "least {} of the last {} judged frames{}.\n\n",
      q.alarm_weight_q15, q.alarm_weight_q15 == 32768 ? ": no averaging" : "", q.alarm_at_least,
      q.alarm_of_last, q.alarm_of_last == 1 ? " (each frame's own)" : "");
  tensor_table(s, ts);
  return s;
}

}  // namespace jezero::codegen
