#include "codegen/reference.hpp"

#include <algorithm>
#include <cstdlib>

namespace jezero::codegen::ref {

namespace {

using Vec16 = std::vector<std::int16_t>;

// floor(n / d) for d > 0.
std::int64_t floor_div(std::int64_t n, std::int64_t d) {
  std::int64_t q = n / d;
  if (n % d != 0 && n < 0) q -= 1;
  return q;
}

// The spec's layer output: the activation applied to the exact accumulator,
// one rounding, then the saturation.
std::int64_t activate(QAct a, std::int64_t acc, int s) {
  std::int64_t v = round_shift(acc, s);
  if (acc < 0 && a == QAct::LeakyRelu) v = round_shift(acc * 167772, s + 24);
  if (acc < 0 && a == QAct::Relu) v = 0;
  return v;
}

std::int16_t output(QAct a, std::int64_t acc, int s, SatCount* sat, const std::string& name) {
  return saturate(activate(a, acc, s), sat, name);
}

// A wide tensor's saturation: 24 bits (the spec's "Wide tensors").
std::int64_t saturate_wide(std::int64_t v, SatCount* sat, const std::string& name) {
  const std::int64_t lim = std::int64_t{1} << 23;
  const std::int64_t c = std::clamp<std::int64_t>(v, -lim, lim - 1);
  if (sat) {
    auto& e = sat->by_tensor[name];
    e.first += c != v ? 1 : 0;
    e.second += 1;
  }
  return c;
}

// One extractor layer over int16 or wide inputs; the outputs at the layer's
// width (int16 or wide), held in int64.
std::vector<std::int64_t> extractor_layer(const QLayer& l, const std::vector<std::int64_t>& x,
                                          SatCount* sat) {
  std::vector<std::int64_t> y(static_cast<std::size_t>(l.out));
  for (int o = 0; o < l.out; ++o) {
    std::int64_t acc = l.b[static_cast<std::size_t>(o)];
    for (int i = 0; i < l.in; ++i)
      acc += l.w[static_cast<std::size_t>(o * l.in + i)] * x[static_cast<std::size_t>(i)];
    const std::int64_t v = activate(l.act, acc, l.shift());
    y[static_cast<std::size_t>(o)] =
        l.out_bits == 24 ? saturate_wide(v, sat, l.name) : saturate(v, sat, l.name);
  }
  return y;
}

// One layer; y is the stored output (the table input for tanh / sigmoid),
// post the value after the table (= y otherwise), wide the pre-activation
// at Q(wide_frac) clamped to int32 (when wide_frac is given).
void layer(const QFlight& q, const QLayer& l, const std::vector<std::int64_t>& x, Vec16& y,
           Vec16& post, std::vector<std::int64_t>* wide, int wide_frac, SatCount* sat) {
  y.assign(static_cast<std::size_t>(l.out), 0);
  post.assign(y.size(), 0);
  if (wide) wide->assign(y.size(), 0);
  for (int o = 0; o < l.out; ++o) {
    std::int64_t acc = l.b[static_cast<std::size_t>(o)];
    for (int i = 0; i < l.in; ++i)
      acc += l.w[static_cast<std::size_t>(o * l.in + i)] * x[static_cast<std::size_t>(i)];
    const std::size_t oo = static_cast<std::size_t>(o);
    const bool table = l.act == QAct::Tanh || l.act == QAct::Sigmoid;
    y[oo] = output(table ? QAct::None : l.act, acc, l.shift(), sat, l.name);
    if (l.act == QAct::Tanh)
      post[oo] = lookup(q.tanh_table, y[oo]);
    else if (l.act == QAct::Sigmoid)
      post[oo] = lookup(q.sigmoid_table, y[oo]);
    else
      post[oo] = y[oo];
    if (wide) {
      const std::int64_t v = round_shift(acc, l.acc_frac() - wide_frac);
      (*wide)[oo] = std::clamp<std::int64_t>(v, INT32_MIN, INT32_MAX);
      if (sat) {
        auto& e = sat->by_tensor[l.name + ".wide"];
        e.first += (*wide)[oo] != v ? 1 : 0;
        e.second += 1;
      }
    }
  }
}

std::vector<std::int64_t> widen(const Vec16& v) { return {v.begin(), v.end()}; }

// One frame through the convs; input HWC bytes, output CHW.
Vec16 convs(const QNetwork& a, const std::uint8_t* frame, SatCount* sat) {
  const int P = a.conv.front().px;
  // Input as CHW int64 so every layer reads the same layout.
  std::vector<std::int64_t> x(static_cast<std::size_t>(a.conv.front().in * P * P));
  for (int c = 0; c < a.conv.front().in; ++c)
    for (int p = 0; p < P * P; ++p)
      x[static_cast<std::size_t>(c * P * P + p)] = frame[p * a.conv.front().in + c];
  Vec16 y;
  for (const QLayer& l : a.conv) {
    y.assign(static_cast<std::size_t>(l.out * P * P), 0);
    for (int co = 0; co < l.out; ++co)
      for (int r = 0; r < P; ++r)
        for (int col = 0; col < P; ++col) {
          std::int64_t acc = l.b[static_cast<std::size_t>(co)];
          for (int ci = 0; ci < l.in; ++ci)
            for (int dr = -1; dr <= 1; ++dr)
              for (int dc = -1; dc <= 1; ++dc) {
                const int rr = r + dr, cc = col + dc;
                if (rr < 0 || cc < 0 || rr >= P || cc >= P) continue;
                acc += l.w[static_cast<std::size_t>(((co * l.in + ci) * 3 + dr + 1) * 3 + dc + 1)] *
                       x[static_cast<std::size_t>((ci * P + rr) * P + cc)];
              }
          y[static_cast<std::size_t>((co * P + r) * P + col)] =
              output(l.act, acc, l.shift(), sat, l.name);
        }
    x = widen(y);
  }
  return y;
}

// The convs over both frames and the extractor: the features (int16; the
// last extractor layer is never wide).
void extract(const QNetwork& n, const std::uint8_t* frame_t, const std::uint8_t* frame_prev,
             std::int16_t* features, SatCount* sat) {
  Vec16 cat = convs(n, frame_t, sat);
  const Vec16 prev = convs(n, frame_prev, sat);
  cat.insert(cat.end(), prev.begin(), prev.end());
  std::vector<std::int64_t> x = widen(cat);
  for (const QLayer& l : n.extractor) x = extractor_layer(l, x, sat);
  for (std::size_t i = 0; i < x.size(); ++i) features[i] = static_cast<std::int16_t>(x[i]);
}

}  // namespace

std::int64_t round_shift(std::int64_t v, int s) {
  if (s == 0) return v;
  const std::int64_t d = std::int64_t{1} << s;
  return floor_div(v + d / 2, d);
}

std::int16_t saturate(std::int64_t v, SatCount* sat, const std::string& name) {
  const std::int64_t c = std::clamp<std::int64_t>(v, -32768, 32767);
  if (sat) {
    auto& e = sat->by_tensor[name];
    e.first += c != v ? 1 : 0;
    e.second += 1;
  }
  return static_cast<std::int16_t>(c);
}

std::int16_t lookup(const Vec16& table, std::int16_t x_q12) {
  // Position of x in table segments (of 128 Q12 LSBs) from -8.
  const std::int64_t u = std::int64_t{x_q12} + 32768;
  const std::int64_t seg = u / 128, f = u % 128;
  const std::int64_t lo = table[static_cast<std::size_t>(seg)];
  const std::int64_t hi = table[static_cast<std::size_t>(seg + 1)];
  return static_cast<std::int16_t>(
      std::clamp<std::int64_t>(lo + round_shift((hi - lo) * f, 7), -32768, 32767));
}

std::int16_t rescale_leaky(std::int64_t z, std::int64_t z0) {
  if (z == z0) return z > 0 ? 16384 : 164;
  const auto L = [](std::int64_t v) { return v > 0 ? v * (std::int64_t{1} << 24) : v * 167772; };
  const std::int64_t d = std::llabs(z - z0) * 1024;
  const std::int64_t qv = (std::llabs(L(z) - L(z0)) + d / 2) / d;
  return static_cast<std::int16_t>(std::min<std::int64_t>(qv, 16384));
}

std::int16_t rescale_tanh(std::int64_t y, std::int64_t y0, std::int64_t z, std::int64_t z0,
                          int zf) {
  const std::int64_t dz = z - z0, dy = y - y0;
  if (std::llabs(dz) < (std::int64_t{1} << (zf - 4)))
    return static_cast<std::int16_t>(
        std::clamp<std::int64_t>(16384 - round_shift(y * y0, 16), 0, 16384));
  if (dy == 0 || (dy < 0) != (dz < 0)) return 0;
  const std::int64_t qv = (std::llabs(dy) << (zf - 1)) / std::llabs(dz);
  return static_cast<std::int16_t>(std::min<std::int64_t>(qv, 16384));
}

std::int16_t mean_round(std::int64_t sum, int n) {
  const std::int64_t q = (std::llabs(sum) + n / 2) / n;
  return static_cast<std::int16_t>(sum < 0 ? -q : q);
}

void network(const QFlight& q, const QNetwork& n, const std::uint8_t* frame_t,
             const std::uint8_t* frame_prev, std::int16_t* features, std::int16_t* actions,
             SatCount* sat) {
  extract(n, frame_t, frame_prev, features, sat);
  std::vector<std::int64_t> x(features, features + n.head.front().in);
  Vec16 y, post;
  for (const QLayer& l : n.head) {
    layer(q, l, x, y, post, nullptr, 0, sat);
    x = widen(post);
  }
  std::copy(post.begin(), post.end(), actions);
}

void agent(const QFlight& q, const QAgent& a, const std::uint8_t* frame_t,
           const std::uint8_t* frame_prev, std::int16_t* features, std::int16_t* actions,
           SatCount* sat) {
  // The agent's own head through head(): its wide pre-activations count in `sat`.
  extract(a, frame_t, frame_prev, features, sat);
  const HeadTrace h = head(q, a, features, sat);
  std::copy(h.post.back().begin(), h.post.back().end(), actions);
  if (a.draws.empty()) return;
  std::vector<std::int64_t> sum(actions, actions + q.actions);
  std::vector<std::int16_t> f(static_cast<std::size_t>(q.features)),
      act(static_cast<std::size_t>(q.actions));
  for (const QNetwork& d : a.draws) {
    network(q, d, frame_t, frame_prev, f.data(), act.data(), nullptr);
    for (std::size_t i = 0; i < sum.size(); ++i) sum[i] += act[i];
  }
  for (std::size_t i = 0; i < sum.size(); ++i) actions[i] = mean_round(sum[i], a.networks());
}

HeadTrace head(const QFlight& q, const QAgent& a, const std::int16_t* features, SatCount* sat) {
  HeadTrace t;
  std::vector<std::int64_t> x(features, features + a.head.front().in);
  for (std::size_t l = 0; l < a.head.size(); ++l) {
    Vec16 pre, post;
    std::vector<std::int64_t> wide;
    layer(q, a.head[l], x, pre, post, &wide, a.shap.size() > l ? a.shap[l].wide_frac : 0, sat);
    x = widen(post);
    t.pre.push_back(pre);
    t.post.push_back(post);
    t.wide.push_back(wide);
  }
  return t;
}

void shap(const QFlight& q, const QAgent& a, const std::int16_t* features, std::int16_t* out,
          SatCount* sat) {
  const std::size_t L = a.head.size();
  const int A = a.head.back().out, F = a.head.front().in;
  const HeadTrace x = head(q, a, features);
  std::vector<std::int64_t> acc(static_cast<std::size_t>(A * F), 0);
  for (int j = 0; j < a.background; ++j) {
    const std::int16_t* b = &a.bg_features[static_cast<std::size_t>(j * F)];
    const HeadTrace bt = head(q, a, b);
    int n = A;
    std::vector<std::int64_t> g(static_cast<std::size_t>(A * A), 0);
    for (int k = 0; k < A; ++k) g[static_cast<std::size_t>(k * A + k)] = 16384;
    int g_frac = 14;
    for (std::size_t l = L; l-- > 0;) {
      const QLayer& d = a.head[l];
      if (d.act != QAct::None) {
        for (int k = 0; k < n; ++k) {
          const std::size_t kk = static_cast<std::size_t>(k);
          const std::int16_t r = d.act == QAct::LeakyRelu
                                     ? rescale_leaky(x.wide[l][kk], bt.wide[l][kk])
                                     : rescale_tanh(x.post[l][kk], bt.post[l][kk], x.wide[l][kk],
                                                    bt.wide[l][kk], a.shap[l].wide_frac);
          for (int p = 0; p < A; ++p) {
            auto& v = g[static_cast<std::size_t>(p * n + k)];
            v = saturate(round_shift(v * r, 14));
          }
        }
      }
      const int m_frac = a.shap[l].m_frac;
      std::vector<std::int64_t> m(static_cast<std::size_t>(A * d.in), 0);
      for (int p = 0; p < A; ++p)
        for (int i = 0; i < d.in; ++i) {
          std::int64_t s = 0;
          for (int k = 0; k < n; ++k)
            s += g[static_cast<std::size_t>(p * n + k)] *
                 d.w[static_cast<std::size_t>(k * d.in + i)];
          m[static_cast<std::size_t>(p * d.in + i)] = saturate(
              round_shift(s, g_frac + d.w_frac - m_frac), sat, "shap.M" + std::to_string(l));
        }
      g = std::move(m);
      g_frac = m_frac;
      n = d.in;
    }
    const std::int64_t w = a.bg_weights_q16[static_cast<std::size_t>(j)];
    for (int p = 0; p < A; ++p)
      for (int i = 0; i < F; ++i)
        acc[static_cast<std::size_t>(p * F + i)] +=
            w * g[static_cast<std::size_t>(p * F + i)] *
            (std::int64_t{features[i]} - b[static_cast<std::size_t>(i)]);
  }
  const int shift = 16 + a.shap.front().m_frac + a.extractor.back().out_frac - q.shap_frac;
  for (std::size_t i = 0; i < acc.size(); ++i)
    out[i] = saturate(round_shift(acc[i], shift), sat, "shap");
}

std::vector<std::int16_t> detector_rows(const QFlight& q, const std::int16_t* shap,
                                        const std::int16_t* shap_prev, SatCount* sat) {
  const int n = q.actions * q.features;
  std::vector<std::int16_t> x(shap, shap + n);
  if (!q.detector_reads_change) return x;
  for (int i = 0; i < n; ++i)
    x.push_back(shap_prev == nullptr
                    ? std::int16_t{0}
                    : saturate(std::int64_t{shap[i]} - shap_prev[i], sat, "shap.change"));
  return x;
}

std::int16_t detector(const QFlight& q, int agent, const std::int16_t* shap,
                      const std::int16_t* shap_prev, bool* attack, SatCount* sat) {
  *attack = false;
  if (agent < 1 || agent > static_cast<int>(q.agents.size())) return 0;
  const QDetector& d = q.detector_of(q.agents[static_cast<std::size_t>(agent - 1)]);
  const std::string gates = d.name + ".gates", cell = d.name + ".c", hidden = d.name + ".h";
  const int H = d.hidden, F = d.features;
  const std::vector<std::int16_t> rows = detector_rows(q, shap, shap_prev, sat);
  const std::int16_t* shap_values = rows.data();
  std::vector<std::int64_t> h(static_cast<std::size_t>(H), 0), c = h;
  std::vector<std::int64_t> gate(static_cast<std::size_t>(4 * H));
  for (int t = 0; t < q.detector_steps(); ++t) {
    for (int g = 0; g < 4 * H; ++g) {
      std::int64_t acc = d.b[static_cast<std::size_t>(g)];
      for (int i = 0; i < F; ++i)
        acc += std::int64_t{d.w[static_cast<std::size_t>(g * F + i)]} * shap_values[t * F + i];
      for (int j = 0; j < H; ++j)
        acc +=
            std::int64_t{d.r[static_cast<std::size_t>(g * H + j)]} * h[static_cast<std::size_t>(j)];
      const std::int16_t pre = saturate(round_shift(acc, d.shift()), sat, gates);
      gate[static_cast<std::size_t>(g)] = lookup(g < 3 * H ? q.sigmoid_table : q.tanh_table, pre);
    }
    for (int j = 0; j < H; ++j) {
      const std::size_t jj = static_cast<std::size_t>(j);
      const std::int64_t ig = gate[jj], og = gate[jj + static_cast<std::size_t>(H)];
      const std::int64_t fg = gate[jj + 2 * static_cast<std::size_t>(H)];
      const std::int64_t gg = gate[jj + 3 * static_cast<std::size_t>(H)];
      c[jj] = saturate(round_shift(fg * c[jj], 15) + round_shift(ig * gg, 18), sat, cell);
      const std::int64_t tc = lookup(q.tanh_table, static_cast<std::int16_t>(c[jj]));
      h[jj] = saturate(round_shift(og * tc, 15), sat, hidden);
    }
  }
  Vec16 pre, post;
  std::vector<std::int64_t> x = h;
  for (const QLayer& l : d.head) {
    layer(q, l, x, pre, post, nullptr, 0, sat);
    x = widen(post);
  }
  *attack = post[0] > d.attack_threshold_q15;
  return post[0];
}

int select_agent(const QFlight& q, std::int32_t altitude_cm) {
  // Agents are ordered from the highest band down and the bands are
  // contiguous (quantise checks it): the first whose floor is below flies.
  for (const QAgent& a : q.agents)
    if (altitude_cm >= a.alt_min_cm) return a.index;
  return q.agents.back().index;
}

}  // namespace jezero::codegen::ref
