#include "codegen/quantise.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "codegen/reference.hpp"
#include "common/input_error.hpp"
#include "nn/networks.hpp"
#include "target/fixed.hpp"

namespace jezero::codegen {

namespace {

constexpr double kTwo30 = 1073741824.0;
constexpr double kTwo31 = 2147483648.0;
constexpr double kTwo62 = 4611686018427387904.0;

// A tensor's proved range in LSBs (lo <= 0 <= hi).
struct Range {
  std::int64_t lo = 0, hi = 0;
};

std::int16_t q16(double v, int frac) {
  const double s = std::round(std::ldexp(v, frac));
  return static_cast<std::int16_t>(std::clamp(s, -32768.0, 32767.0));
}

double max_abs(const std::vector<double>& v) {
  double m = 0.0;
  for (double x : v) m = std::max(m, std::abs(x));
  return m;
}

// Weights at their own format, bias at the accumulator's; out_frac is the
// calibrated output format (clamped so that the shift is >= 0).
QLayer make_layer(QLayer::Kind kind, const std::string& name, int in, int out, int px,
                  const std::vector<double>& w, const std::vector<double>& b, QAct act, int in_frac,
                  double out_calib, double w_scale = 1.0) {
  QLayer l;
  l.kind = kind;
  l.name = name;
  l.in = in;
  l.out = out;
  l.px = px;
  l.act = act;
  l.in_frac = in_frac;
  double wmax = 0.0;
  for (double x : w) wmax = std::max(wmax, std::abs(x * w_scale));
  l.w_frac = frac_for(wmax, -8, 40);
  l.w.resize(w.size());
  for (std::size_t i = 0; i < w.size(); ++i) l.w[i] = q16(w[i] * w_scale, l.w_frac);
  l.b.resize(b.size());
  for (std::size_t i = 0; i < b.size(); ++i)
    l.b[i] = static_cast<std::int64_t>(std::llround(std::ldexp(b[i], l.acc_frac())));
  l.out_frac = act == QAct::Tanh || act == QAct::Sigmoid ? target::kTableInFrac
                                                         : frac_for(out_calib, -16, 24);
  l.out_frac = std::min(l.out_frac, l.acc_frac());
  return l;
}

constexpr std::int64_t kInt32Min = -2147483648LL, kInt32Max = 2147483647LL;

bool fits_int32(std::int64_t lo, std::int64_t hi) { return lo >= kInt32Min && hi <= kInt32Max; }

// The smallest and largest contribution w x of one weight over the input
// range [r.lo, r.hi] (r.lo <= 0 <= r.hi, so every partial sum of such terms
// lies between the sums of the smallest and of the largest).
std::int64_t term_lo(std::int64_t w, Range r) { return std::min(w * r.lo, w * r.hi); }
std::int64_t term_hi(std::int64_t w, Range r) { return std::max(w * r.lo, w * r.hi); }

// The largest block among `candidates` (descending) such that in every row
// every block of that many consecutive units (the last one may be shorter)
// holds its sums in int32 whatever the partial sum: contrib(row, unit) gives
// the unit's smallest and largest contribution to each of the block's sums
// (one, or two for the split weights). 0 when even one unit does not fit.
template <std::size_t Sums, class F>
int largest_block(int rows, int units, const std::vector<int>& candidates, F contrib) {
  const auto n = static_cast<std::size_t>(units) + 1;
  std::vector<std::array<std::int64_t, 2 * Sums>> pre(static_cast<std::size_t>(rows) * n);
  for (int r = 0; r < rows; ++r)
    for (int u = 0; u < units; ++u) {
      const std::array<std::int64_t, 2 * Sums> c = contrib(r, u);
      const std::size_t i = static_cast<std::size_t>(r) * n + static_cast<std::size_t>(u);
      for (std::size_t k = 0; k < 2 * Sums; ++k) pre[i + 1][k] = pre[i][k] + c[k];
    }
  for (int b : candidates) {
    bool ok = true;
    for (int r = 0; r < rows && ok; ++r)
      for (int u0 = 0; u0 < units && ok; u0 += b) {
        const std::size_t i0 = static_cast<std::size_t>(r) * n + static_cast<std::size_t>(u0);
        const std::size_t i1 =
            static_cast<std::size_t>(r) * n + static_cast<std::size_t>(std::min(units, u0 + b));
        for (std::size_t k = 0; k < Sums; ++k)
          ok = ok &&
               fits_int32(pre[i1][2 * k] - pre[i0][2 * k], pre[i1][2 * k + 1] - pre[i0][2 * k + 1]);
      }
    if (ok) return b;
  }
  return 0;
}

// Plain int32 blocks shorter than this make a dense layer split its
// weights instead (target::dot_split: twice the int32 multiply-adds, but
// blocks of hundreds of inputs).
constexpr int kMinPlainDenseBlock = 16;

// Block candidates over n units: all of them, then (contiguous inputs, so
// vectorisable lengths first) multiples of 32 down to 32 (a whole number of
// AVX-512 int16 vectors, and of narrower ones: a block of 456 left a scalar
// tail of 8 in every block and took 29 us where 448 took 18 us), the other
// multiples of 8 down to 8, then 4, 2, 1; conv blocks (input channels) take
// every count.
std::vector<int> block_candidates(int n, bool every_count) {
  std::vector<int> c = {n};
  if (every_count) {
    for (int b = n - 1; b >= 1; --b) c.push_back(b);
    return c;
  }
  for (int b = (n - 1) / 32 * 32; b >= 32; b -= 32) c.push_back(b);
  for (int b = (n - 1) / 8 * 8; b >= 8; b -= 8)
    if (b % 32 != 0) c.push_back(b);
  for (int b : {4, 2, 1})
    if (b < n) c.push_back(b);
  return c;
}

// The int32 block (as largest_block) of a plain dot product over `units`
// inputs spanning `in`, with weight(row, unit) in LSBs.
template <class Weight>
int plain_block(int rows, int units, Range in, Weight weight) {
  return largest_block<1>(rows, units, block_candidates(units, false), [&](int r, int u) {
    const std::int64_t w = weight(r, u);
    return std::array{term_lo(w, in), term_hi(w, in)};
  });
}

// Proves the accumulator of `l` (inputs at most xmax_q LSBs in magnitude,
// and in `in` exactly) and picks int32, int32 blocks into int64, or int64.
// Returns the interval bound of the real output; *out gets the output's
// range in LSBs (of the table output, Q15, for tanh / sigmoid).
double prove(QLayer& l, double xmax_q, double in_max_real, const std::vector<double>& w_real,
             const std::vector<double>& b_real, Range in, Range* out) {
  if (l.shift() > 38) throw std::runtime_error("range analysis: shift of " + l.name + " above 38");
  const int per_out = static_cast<int>(l.w.size()) / l.out;
  const double half = l.shift() > 0 ? std::ldexp(1.0, l.shift() - 1) : 0.0;
  double bound = 0.0, real = 0.0;
  l.acc_lo = 0;
  l.acc_hi = 0;
  for (int o = 0; o < l.out; ++o) {
    double s = 0.0, r = 0.0;
    std::int64_t lo = l.b[static_cast<std::size_t>(o)], hi = lo;
    for (int i = 0; i < per_out; ++i) {
      const std::int64_t w = l.w[static_cast<std::size_t>(o * per_out + i)];
      s += std::abs(static_cast<double>(w));
      r += std::abs(w_real[static_cast<std::size_t>(o * per_out + i)]);
      lo += term_lo(w, in);
      hi += term_hi(w, in);
    }
    bound = std::max(
        bound, s * xmax_q + std::abs(static_cast<double>(l.b[static_cast<std::size_t>(o)])) + half);
    real = std::max(real, r * in_max_real + std::abs(b_real[static_cast<std::size_t>(o)]));
    l.acc_lo = std::min(l.acc_lo, lo);
    l.acc_hi = std::max(l.acc_hi, hi);
  }
  l.acc_bound = bound;
  if (bound >= kTwo62)
    throw std::runtime_error("range analysis: accumulator of " + l.name +
                             " may exceed 2^62 even in int64");
  const double exact_max =
      std::max(std::abs(static_cast<double>(l.acc_lo)), static_cast<double>(l.acc_hi));
  // LeakyReLU multiplies the accumulator by its Q24 slope before rounding.
  if (l.act == QAct::LeakyRelu &&
      std::max(bound, exact_max) * static_cast<double>(target::kLeakySlopeQ24) >= kTwo62)
    throw std::runtime_error("range analysis: accumulator of " + l.name +
                             " times the LeakyReLU slope may exceed 2^62");
  l.acc64 = !fits_int32(l.acc_lo, l.acc_hi);
  l.block = 0;
  l.split = false;
  l.split_block = 0;
  if (l.acc64) {
    const bool conv = l.kind == QLayer::Kind::Conv;
    const int unit = conv ? 9 : 1, units = per_out / unit;
    l.block = largest_block<1>(l.out, units, block_candidates(units, conv), [&](int o, int u) {
      std::int64_t lo = 0, hi = 0;
      for (int t = 0; t < unit; ++t) {
        const std::int64_t w = l.w[static_cast<std::size_t>(o * per_out + u * unit + t)];
        lo += term_lo(w, in);
        hi += term_hi(w, in);
      }
      return std::array{lo, hi};
    });
    // A dense layer whose plain blocks are short sums w = 2^8 (w >> 8) +
    // (w & 255) as two int32 sums instead, blocks proved the same way; a conv
    // layer where not even one input channel's nine taps fit int32 gets the
    // split's block too, for the targets where it vectorises.
    const bool try_split =
        conv ? l.block == 0 : l.block < kMinPlainDenseBlock && units >= kMinPlainDenseBlock;
    if (try_split) {
      const int split =
          largest_block<2>(l.out, units, block_candidates(units, conv), [&](int o, int u) {
            std::array<std::int64_t, 4> c{};
            for (int t = 0; t < unit; ++t) {
              const std::int64_t w = l.w[static_cast<std::size_t>(o * per_out + u * unit + t)];
              const std::int64_t wh = w >> 8, wl = w & 255;
              c[0] += term_lo(wh, in);
              c[1] += term_hi(wh, in);
              c[2] += term_lo(wl, in);
              c[3] += term_hi(wl, in);
            }
            return c;
          });
      if (conv) {
        l.split_block = split;
      } else if (split > l.block) {
        l.block = split;
        l.split = true;
      }
    }
  }
  if (out) {
    const bool table = l.act == QAct::Tanh || l.act == QAct::Sigmoid;
    // The layer output is monotone in the accumulator: its range is the
    // output of the accumulator's range.
    const auto act = l.act == QAct::LeakyRelu ? target::Act::LeakyRelu
                     : l.act == QAct::Relu    ? target::Act::Relu
                                              : target::Act::None;
    const auto output = [&](std::int64_t acc) -> std::int64_t {
      return l.out_bits == target::kWideBits ? target::requant_act24(act, acc, l.shift())
                                             : target::requant_act(act, acc, l.shift());
    };
    *out = table ? Range{-32768, 32767}
                 : Range{std::min<std::int64_t>(0, output(l.acc_lo)),
                         std::max<std::int64_t>(0, output(l.acc_hi))};
  }
  return real;
}

double format_max(int frac, int bits = 16) {
  return std::ldexp(std::ldexp(1.0, bits - 1) - 1.0, -frac);
}

TensorInfo info(const std::string& name, int size, int frac, double calib, double interval) {
  TensorInfo t;
  t.name = name;
  t.size = size;
  t.frac = frac;
  t.calib_max = calib;
  t.interval_max = interval;
  return t;
}

void check_bands(const nn::Bundle& b) {
  for (std::size_t k = 0; k < b.agents.size(); ++k) {
    const auto& band = b.agents[k].band;
    const bool top_ok = k == 0 ? std::isinf(band.max_m) : band.max_m == b.agents[k - 1].band.min_m;
    const bool bottom_ok = k + 1 == b.agents.size() ? std::isinf(band.min_m) : true;
    if (!top_ok || !bottom_ok || b.agents[k].index != static_cast<int>(k) + 1)
      throw InputError(b.agents[k].file, "altitude band",
                       "codegen needs agents 1..n with contiguous bands from the top down");
  }
}

// Cumulative rounding: w_j = round(2^16 C_{j+1}) - round(2^16 C_j), C the
// running sum of the weights. The weights sum to exactly 65536, none is
// negative, and every partial sum is within half an LSB of the exact one,
// so the rounding errors alternate instead of piling up on one sample (the
// first rule rounded each weight and put the residual on the largest: 1000
// equal weights became 66 each and -398 on sample 0, which moved SHAP values
// by up to 0.05; docs/codegen.md).
std::vector<std::int32_t> weights_q16(const nn::Background& bg) {
  std::vector<std::int32_t> w(static_cast<std::size_t>(bg.size()));
  double cum = 0.0;
  std::int64_t prev = 0;
  for (std::size_t j = 0; j < bg.weights.size(); ++j) {
    cum += bg.weights[j];
    const std::int64_t next = j + 1 == bg.weights.size()
                                  ? 65536
                                  : std::min<std::int64_t>(65536, std::llround(cum * 65536.0));
    w[j] = static_cast<std::int32_t>(std::max<std::int64_t>(0, next - prev));
    prev = std::max(prev, next);
  }
  return w;
}

std::int32_t to_cm(double m) {
  if (std::isinf(m))
    return m < 0 ? std::numeric_limits<std::int32_t>::min()
                 : std::numeric_limits<std::int32_t>::max();
  return static_cast<std::int32_t>(std::llround(m * 100.0));
}

// The LSTM gates' accumulation plan (target::LstmPlan, docs/integer-spec.md
// "The LSTM gates"): Int32 when the whole sum and its rounding offset stay
// below 2^30; Split32 when, for every gate, the split sums of W x, b + R h
// and the int32 rounding of target::lstm_step are proved within their
// bounds; else Int64. x (SHAP) and h are taken as full int16.
target::LstmPlan lstm_plan(const QDetector& d) {
  if (d.acc_bound < kTwo30) return target::LstmPlan::Int32;
  const int s = d.shift();
  if (s < 8 || s > 30) return target::LstmPlan::Int64;
  const int H = d.hidden, F = d.features;
  for (int g = 0; g < 4 * H; ++g) {
    double hi = 0.0, lo = 0.0;
    double rh = std::abs(static_cast<double>(d.b[static_cast<std::size_t>(g)]));
    for (int i = 0; i < F; ++i) {
      const int w = d.w[static_cast<std::size_t>(g * F + i)];
      hi += std::abs(w >> 8) * 32768.0;
      lo += (w & 255) * 32768.0;
    }
    for (int j = 0; j < H; ++j) rh += std::abs(d.r[static_cast<std::size_t>(g * H + j)]) * 32768.0;
    const double rem = std::ldexp(1.0, s) + std::ldexp(1.0, s - 1) + lo + rh;
    if (hi >= std::ldexp(1.0, 29) || lo >= kTwo31 || rh >= kTwo31 || rem >= kTwo31)
      return target::LstmPlan::Int64;
  }
  return target::LstmPlan::Split32;
}

// One network's layers, formats and proofs from its own calibration maxima.
// Also returns what the agent's DeepSHAP needs: the features on every frame
// and the head pre-activation maxima.
struct NetworkCalibration {
  QNetwork net;
  std::vector<std::vector<double>> features;  // per calibration frame
  std::vector<double> head_pre_max;           // per head layer
};

NetworkCalibration quantise_network(const FAgent& fa, const std::vector<FramePair>& calibration,
                                    int actions) {
  NetworkCalibration out;
  QNetwork& a = out.net;
  std::vector<double>& head_pre_max = out.head_pre_max;
  std::vector<std::vector<double>>& feats = out.features;
  // Calibration maxima per tensor.
  std::vector<double> conv_max(fa.conv.size(), 0.0), ext_max(fa.extractor.size(), 0.0),
      head_max(fa.head.size(), 0.0);
  head_pre_max.assign(fa.head.size(), 0.0);
  for (const FramePair& f : calibration) {
    const FAgentTrace t = run_agent(fa, f.t.data(), f.prev.data());
    for (std::size_t l = 0; l < fa.conv.size(); ++l)
      conv_max[l] = std::max({conv_max[l], max_abs(t.conv_t[l]), max_abs(t.conv_prev[l])});
    for (std::size_t l = 0; l < fa.extractor.size(); ++l)
      ext_max[l] = std::max(ext_max[l], max_abs(t.extractor[l]));
    for (std::size_t l = 0; l < fa.head.size(); ++l) {
      // Tables take Q12 whatever the range; the report shows the pre-activation.
      const bool table = fa.head[l].act == QAct::Tanh || fa.head[l].act == QAct::Sigmoid;
      head_max[l] = std::max(head_max[l], max_abs(table ? t.head_pre[l] : t.head_post[l]));
      head_pre_max[l] = std::max(head_pre_max[l], max_abs(t.head_pre[l]));
    }
    feats.push_back(t.features());
  }
  // Layers, formats, proofs. Frames are uint8 (0..255 LSBs, real 0..1).
  int in_frac = 0;
  double xmax_q = 255.0, in_real = 1.0;
  Range range{0, 255};  // LSBs of the layer's input, exactly
  for (std::size_t l = 0; l < fa.conv.size(); ++l) {
    const FConv& c = fa.conv[l];
    const double scale = l == 0 ? 1.0 / 255.0 : 1.0;
    QLayer ql = make_layer(QLayer::Kind::Conv, "conv" + std::to_string(l), c.cin, c.cout, c.px, c.w,
                           c.b, QAct::LeakyRelu, in_frac, conv_max[l], scale);
    // Real inputs are in [0, 1] for conv0 (bytes / 255), as the weights are scaled.
    const double interval = prove(ql, xmax_q, in_real, c.w, c.b, range, &range);
    a.tensors.push_back(
        info(ql.name, 2 * c.cout * c.px * c.px, ql.out_frac, conv_max[l], interval));
    in_real = std::min(interval, format_max(ql.out_frac));
    in_frac = ql.out_frac;
    xmax_q = std::min(32768.0, std::ceil(std::ldexp(in_real, in_frac)));
    a.conv.push_back(std::move(ql));
  }
  for (std::size_t l = 0; l < fa.extractor.size(); ++l) {
    const FDense& d = fa.extractor[l];
    QLayer ql = make_layer(QLayer::Kind::Dense, "extractor" + std::to_string(l), d.in, d.out, 0,
                           d.w, d.b, d.act, in_frac, ext_max[l]);
    if (l == 0 && fa.extractor.size() > 1) {
      // Wide: the int16 rounding of this tensor (the coarsest, Q5.10 on the
      // shipped bundle) was the largest single cause of the thrust error
      // (docs/codegen.md, "The wide extractor tensor"); its consumer has
      // few MACs, so its int64 products cost little.
      ql.out_bits = target::kWideBits;
      ql.out_frac = std::min(frac_for(ext_max[l], -16, 24) + target::kWideBits - 16, ql.acc_frac());
    }
    const double interval = prove(ql, xmax_q, in_real, d.w, d.b, range, &range);
    a.tensors.push_back(info(ql.name, d.out, ql.out_frac, ext_max[l], interval));
    a.tensors.back().word_bits = ql.out_bits;
    in_real = std::min(interval, format_max(ql.out_frac, ql.out_bits));
    in_frac = ql.out_frac;
    xmax_q = std::min(std::ldexp(1.0, ql.out_bits - 1), std::ceil(std::ldexp(in_real, in_frac)));
    a.extractor.push_back(std::move(ql));
  }
  a.tensors.back().name = "features";
  for (std::size_t l = 0; l < fa.head.size(); ++l) {
    const FDense& d = fa.head[l];
    QLayer ql = make_layer(QLayer::Kind::Dense, "head" + std::to_string(l), d.in, d.out, 0, d.w,
                           d.b, d.act, in_frac, head_max[l]);
    const double interval = prove(ql, xmax_q, in_real, d.w, d.b, range, &range);
    a.tensors.push_back(info(ql.name, d.out, ql.out_frac, head_max[l], interval));
    const bool table = d.act == QAct::Tanh || d.act == QAct::Sigmoid;
    in_real = table ? 1.0 : std::min(interval, format_max(ql.out_frac));
    in_frac = ql.post_frac();
    xmax_q = table ? 32767.0 : std::min(32768.0, std::ceil(std::ldexp(in_real, in_frac)));
    a.head.push_back(std::move(ql));
  }
  a.tensors.push_back(info("actions", actions, 15, 1.0, 1.0));
  return out;
}

}  // namespace

int frac_for(double max_abs_value, int lo, int hi) {
  if (!(max_abs_value > 0.0)) return hi;
  const int n = static_cast<int>(std::floor(std::log2(32767.0 / max_abs_value)));
  return std::clamp(n, lo, hi);
}

std::vector<std::int16_t> make_table(QAct f) {
  std::vector<std::int16_t> t(static_cast<std::size_t>(target::kTableEntries));
  for (int s = 0; s < target::kTableEntries; ++s) {
    const double x = -8.0 + s / 32.0;
    t[static_cast<std::size_t>(s)] = q16(act_value(f, x), target::kTableOutFrac);
  }
  return t;
}

namespace {

// One detector's formats and proofs; its input is the SHAP format (the
// change rows too: saturated to int16, they keep the proof's input bound).
// The calibration matrices set the dense layer's format; with the change,
// each is read after the one before it in the list, whose frames are spread
// over the calibration flights, so the changes are larger than a step's.
QDetector quantise_detector(const FDetector& fd, const std::string& name, int shap_frac,
                            const std::vector<const std::vector<double>*>& calib_shap,
                            bool reads_change) {
  QDetector d;
  d.name = name;
  d.features = fd.features;
  d.hidden = fd.hidden;
  d.x_frac = shap_frac;
  const int acc_frac =
      std::min(d.x_frac + frac_for(max_abs(fd.w), -8, 40), 15 + frac_for(max_abs(fd.r), -8, 40));
  if (acc_frac < target::kTableInFrac)
    throw std::runtime_error("range analysis: " + d.name + " gate accumulator format below Q12");
  d.w_frac = acc_frac - d.x_frac;
  d.r_frac = acc_frac - 15;
  for (double v : fd.w) d.w.push_back(q16(v, d.w_frac));
  for (double v : fd.r) d.r.push_back(q16(v, d.r_frac));
  for (double v : fd.b) d.b.push_back(std::llround(std::ldexp(v, acc_frac)));
  {
    double bound = 0.0;
    const int H = d.hidden, F = d.features;
    for (int g = 0; g < 4 * H; ++g) {
      double s = std::abs(static_cast<double>(d.b[static_cast<std::size_t>(g)]));
      for (int i = 0; i < F; ++i) s += std::abs(d.w[static_cast<std::size_t>(g * F + i)]) * 32768.0;
      for (int j = 0; j < H; ++j) s += std::abs(d.r[static_cast<std::size_t>(g * H + j)]) * 32767.0;
      bound = std::max(bound, s);
    }
    d.acc_bound = bound + std::ldexp(1.0, d.shift() - 1);
    if (d.acc_bound >= kTwo62) throw std::runtime_error("range analysis: " + d.name + " LSTM");
    d.acc64 = d.acc_bound >= kTwo31;
    d.plan = lstm_plan(d);
  }
  double d1_max = 0.0;
  std::vector<double> d1;
  for (std::size_t k = 0; k < calib_shap.size(); ++k) {
    run_detector(
        fd, nn::detector_input(*calib_shap[k], k == 0 ? nullptr : calib_shap[k - 1], reads_change),
        &d1);
    d1_max = std::max(d1_max, max_abs(d1));
  }
  d.head.push_back(make_layer(QLayer::Kind::Dense, d.name + ".dense0", fd.head[0].in,
                              fd.head[0].out, 0, fd.head[0].w, fd.head[0].b, QAct::Relu, 15,
                              d1_max));
  Range range{-32768, 32767};  // h, Q15
  double interval = prove(d.head[0], 32767.0, 1.0, fd.head[0].w, fd.head[0].b, range, &range);
  d.tensors.push_back(
      info(d.name + ".gates", 4 * d.hidden, 12, std::numeric_limits<double>::quiet_NaN(), 8.0));
  d.tensors.push_back(
      info(d.name + ".c", d.hidden, 12, std::numeric_limits<double>::quiet_NaN(), 3.0));
  d.tensors.push_back(
      info(d.name + ".h", d.hidden, 15, std::numeric_limits<double>::quiet_NaN(), 1.0));
  d.tensors.push_back(
      info(d.name + ".dense0", fd.head[0].out, d.head[0].out_frac, d1_max, interval));
  const double in1 = std::min(interval, format_max(d.head[0].out_frac));
  d.head.push_back(make_layer(QLayer::Kind::Dense, d.name + ".dense1", fd.head[1].in,
                              fd.head[1].out, 0, fd.head[1].w, fd.head[1].b, QAct::Sigmoid,
                              d.head[0].out_frac, 0.0));
  interval = prove(d.head[1], std::min(32768.0, std::ceil(std::ldexp(in1, d.head[0].out_frac))),
                   in1, fd.head[1].w, fd.head[1].b, range, nullptr);
  d.tensors.push_back(
      info(d.name + ".dense1", 1, 12, std::numeric_limits<double>::quiet_NaN(), interval));
  return d;
}

}  // namespace

Quantised quantise(const nn::Bundle& b, const std::vector<FramePair>& calibration,
                   const QuantiseOptions& opt) {
  if (calibration.empty()) throw InputError("calibration", "", "no calibration frames");
  check_bands(b);
  Quantised out;
  QFlight& q = out.q;
  q.px = b.arch.image_px;
  q.features = b.arch.features();
  q.actions = b.arch.actions;
  q.thrust_xy_max_n = b.action_scaling.thrust_xy_max_n;
  q.thrust_z_max_n = b.action_scaling.thrust_z_max_n;
  q.bundle_sha256 =
      b.file_sha256.count(nn::kManifestFile) ? b.file_sha256.at(nn::kManifestFile) : "";
  q.tanh_table = make_table(QAct::Tanh);
  q.sigmoid_table = make_table(QAct::Sigmoid);

  const std::size_t frame_bytes = static_cast<std::size_t>(q.px * q.px * 3);
  for (const FramePair& f : calibration)
    if (f.t.size() != frame_bytes || f.prev.size() != frame_bytes)
      throw InputError("calibration", "frame", "frames must be px*px*3 bytes");

  double shap_max = 0.0;
  std::vector<std::vector<std::vector<double>>> calib_shap;  // per agent: float SHAP matrices
  for (std::size_t k = 0; k < b.agents.size(); ++k) {
    FAgent fa = float_agent(b, k);
    QAgent a;
    a.index = fa.index;
    const nn::Background& bg = b.agents[k].background;
    out.backgrounds.push_back(bg);
    a.background = bg.size();
    a.bg_weights_q16 = weights_q16(bg);
    a.alt_min_cm = to_cm(fa.band.min_m);
    a.alt_max_cm = to_cm(fa.band.max_m);
    a.frame_gap_steps = b.agents[k].frame_gap_steps;
    NetworkCalibration nc = quantise_network(fa, calibration, q.actions);
    static_cast<QNetwork&>(a) = std::move(nc.net);
    std::vector<double>& head_pre_max = nc.head_pre_max;
    const std::vector<std::vector<double>>& feats = nc.features;
    for (const FAgent& d : fa.draws)
      a.draws.push_back(quantise_network(d, calibration, q.actions).net);

    // Background at this agent's features format, its head activations as tables.
    const int ff = a.extractor.back().out_frac;
    a.bg_features.resize(static_cast<std::size_t>(bg.size() * q.features));
    for (int j = 0; j < bg.size(); ++j)
      for (int i = 0; i < q.features; ++i) {
        const std::int16_t v = q16(bg.features(i, j), ff);
        a.bg_features[static_cast<std::size_t>(j * q.features + i)] = v;
        a.bg_rounding_max =
            std::max(a.bg_rounding_max, std::abs(bg.features(i, j) - std::ldexp(v, -ff)));
      }

    // The wide pre-activations of DeepSHAP's rescale: int32 with two bits
    // of headroom over the calibration and background pre-activations.
    for (int j = 0; j < bg.size(); ++j) {
      std::vector<double> bf(static_cast<std::size_t>(q.features));
      for (int i = 0; i < q.features; ++i) bf[static_cast<std::size_t>(i)] = bg.features(i, j);
      std::vector<std::vector<double>> pre, post;
      run_head(fa, bf, pre, post);
      for (std::size_t l = 0; l < fa.head.size(); ++l)
        head_pre_max[l] = std::max(head_pre_max[l], max_abs(pre[l]));
    }
    a.shap.resize(fa.head.size());
    for (std::size_t l = 0; l < fa.head.size(); ++l) {
      const double m = std::max(head_pre_max[l], 1e-6) * 4.0;
      const int wf = static_cast<int>(std::floor(std::log2(2147483647.0 / m)));
      a.shap[l].wide_frac = std::min({wf, a.head[l].acc_frac(), 46});
      if (a.head[l].act == QAct::Tanh && a.shap[l].wide_frac < 5)
        throw std::runtime_error("range analysis: tanh pre-activation of " + a.head[l].name +
                                 " too large for the wide format (needs Q5 or finer)");
      a.tensors.push_back(info(a.head[l].name + ".wide", a.head[l].out, a.shap[l].wide_frac,
                               head_pre_max[l], std::numeric_limits<double>::quiet_NaN()));
      a.tensors.back().word_bits = 32;
    }

    // DeepSHAP multiplier and value formats from every calibration frame:
    // a subset spread over them missed the frame that drives the SHAP
    // values highest, which then saturated (docs/codegen.md, "Calibration").
    // The detector calibrates on the spread subset.
    std::vector<double> m_max(fa.head.size(), 0.0), mm;
    std::vector<std::vector<double>> agent_shap;
    const std::size_t nshap = std::min(feats.size(), static_cast<std::size_t>(opt.shap_frames));
    for (std::size_t s = 0, next = 0; s < feats.size(); ++s) {
      std::vector<double> phi = run_shap(fa, feats[s], bg, &mm);
      for (std::size_t l = 0; l < mm.size(); ++l) m_max[l] = std::max(m_max[l], mm[l]);
      shap_max = std::max(shap_max, max_abs(phi));
      // The subset, spread over the whole set (clean and attacked).
      if (next < nshap && s == next * feats.size() / nshap) {
        agent_shap.push_back(std::move(phi));
        ++next;
      }
    }
    calib_shap.push_back(std::move(agent_shap));
    int g_frac = target::kRescaleFrac;
    for (std::size_t l = fa.head.size(); l-- > 0;) {
      QShapLayer& s = a.shap[l];
      const QLayer& ql = a.head[l];
      s.m_frac = std::min(frac_for(m_max[l], -16, 24), g_frac + ql.w_frac);
      const int shift = g_frac + ql.w_frac - s.m_frac;
      double bound = 0.0;
      for (int i = 0; i < ql.in; ++i) {
        double col = 0.0;
        for (int kk = 0; kk < ql.out; ++kk)
          col += std::abs(static_cast<double>(ql.w[static_cast<std::size_t>(kk * ql.in + i)]));
        bound = std::max(bound, col * 32768.0);
      }
      s.acc_bound = bound + (shift > 0 ? std::ldexp(1.0, shift - 1) : 0.0);
      if (s.acc_bound >= kTwo62) throw std::runtime_error("range analysis: SHAP multipliers");
      s.acc64 = s.acc_bound >= kTwo31;
      // Blocks of k (rows of W): column i's terms G[a][k] W[k][i], G int16.
      s.block = s.acc64 ? plain_block(ql.in, ql.out, Range{-32768, 32767},
                                      [&](int i, int kk) {
                                        return ql.w[static_cast<std::size_t>(kk * ql.in + i)];
                                      })
                        : 0;
      a.tensors.push_back(info("shap.M" + std::to_string(l), q.actions * ql.in, s.m_frac, m_max[l],
                               std::numeric_limits<double>::quiet_NaN()));
      g_frac = s.m_frac;
    }
    for (int j = 0; j < bg.size(); ++j) {
      const ref::HeadTrace t =
          ref::head(q, a, &a.bg_features[static_cast<std::size_t>(j * q.features)]);
      for (std::size_t l = 0; l < a.head.size(); ++l) {
        if (a.head[l].act == QAct::None) continue;
        for (std::int64_t v : t.wide[l]) a.shap[l].bg_wide.push_back(static_cast<std::int32_t>(v));
        if (a.head[l].act == QAct::Tanh)
          a.shap[l].bg_post.insert(a.shap[l].bg_post.end(), t.post[l].begin(), t.post[l].end());
      }
    }
    out.agents.push_back(std::move(fa));
    q.agents.push_back(std::move(a));
  }
  // The SHAP format (shared by the agents: it is the detector's input).
  q.shap_frac = frac_for(shap_max, -16, 24);
  for (const QAgent& a : q.agents)
    q.shap_frac = std::min(q.shap_frac, 16 + a.shap.front().m_frac + a.extractor.back().out_frac);
  q.shap_info = info("shap", q.actions * q.features, q.shap_frac, shap_max,
                     std::numeric_limits<double>::quiet_NaN());
  if (b.detector_reads_change) {
    // Between consecutive matrices of the spread-out calibration list: larger
    // than a step's change, so the column overstates what flight sees.
    double change_max = 0.0;
    for (const auto& agent_shap : calib_shap)
      for (std::size_t i = 1; i < agent_shap.size(); ++i)
        for (std::size_t j = 0; j < agent_shap[i].size(); ++j)
          change_max = std::max(change_max, std::abs(agent_shap[i][j] - agent_shap[i - 1][j]));
    q.shap_change_info = info("shap.change", q.actions * q.features, q.shap_frac, change_max,
                              std::numeric_limits<double>::quiet_NaN());
  }

  q.alarm_weight_q15 = static_cast<std::int32_t>(std::lround(b.alarm_average_weight * 32768.0));
  q.alarm_at_least = b.alarm_at_least;
  q.alarm_of_last = b.alarm_of_last;
  q.detector_reads_change = b.detector_reads_change;
  // Detectors: one for every agent, or agent k's own, each calibrated on
  // the SHAP matrices of the agents it watches.
  for (QAgent& a : q.agents) a.detector = static_cast<int>(b.detector_index(a.index));
  for (std::size_t k = 0; k < b.detectors.size(); ++k) {
    std::vector<const std::vector<double>*> watched;
    for (std::size_t ai = 0; ai < q.agents.size(); ++ai)
      if (q.agents[ai].detector == static_cast<int>(k))
        for (const auto& phi : calib_shap[ai]) watched.push_back(&phi);
    out.detectors.push_back(float_detector(b, k));
    q.detectors.push_back(quantise_detector(out.detectors.back(),
                                            nn::detector_name(k, b.detectors.size()), q.shap_frac,
                                            watched, b.detector_reads_change));
    q.detectors.back().attack_threshold_q15 = q16(b.detectors[k].threshold, 15);
  }

  // Saturation on the calibration data, through the integer reference.
  ref::SatCount sat_monitor;
  std::vector<std::int16_t> f(static_cast<std::size_t>(q.features));
  std::vector<std::int16_t> act(static_cast<std::size_t>(q.actions));
  std::vector<std::int16_t> s(static_cast<std::size_t>(q.features * q.actions));
  const std::size_t every =
      std::max<std::size_t>(1, calibration.size() / static_cast<std::size_t>(opt.shap_frames));
  auto fill = [](const ref::SatCount& sat, TensorInfo& t, const std::string& key) {
    auto it = sat.by_tensor.find(key);
    if (it == sat.by_tensor.end()) return;
    t.saturated = it->second.first;
    t.samples = it->second.second;
  };
  for (QAgent& a : q.agents) {
    ref::SatCount sat;
    // The previous matrix the detector reads: the agent's last one judged.
    std::vector<std::int16_t> s_prev;
    for (std::size_t i = 0; i < calibration.size(); ++i) {
      ref::agent(q, a, calibration[i].t.data(), calibration[i].prev.data(), f.data(), act.data(),
                 &sat);
      if (i % every != 0) continue;
      ref::shap(q, a, f.data(), s.data(), &sat);
      bool attack = false;
      ref::detector(q, a.index, s.data(), s_prev.empty() ? nullptr : s_prev.data(), &attack,
                    &sat_monitor);
      s_prev = s;
      auto& e = sat_monitor.by_tensor["shap"];
      for (std::int16_t v : s) e.first += v == 32767 || v == -32768 ? 1 : 0;
      e.second += static_cast<std::int64_t>(s.size());
    }
    for (TensorInfo& t : a.tensors)
      fill(sat, t, t.name == "features" ? a.extractor.back().name : t.name);
    for (QNetwork& d : a.draws) {
      ref::SatCount dsat;
      for (const FramePair& c : calibration)
        ref::network(q, d, c.t.data(), c.prev.data(), f.data(), act.data(), &dsat);
      for (TensorInfo& t : d.tensors)
        fill(dsat, t, t.name == "features" ? d.extractor.back().name : t.name);
    }
  }
  fill(sat_monitor, q.shap_info, "shap");
  if (q.detector_reads_change) fill(sat_monitor, q.shap_change_info, "shap.change");
  for (QDetector& d : q.detectors)
    for (TensorInfo& t : d.tensors) fill(sat_monitor, t, t.name);
  return out;
}

}  // namespace jezero::codegen
