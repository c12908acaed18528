#include "codegen/float_model.hpp"

#include <cmath>
#include <utility>

#include "common/input_error.hpp"
#include "nn/export.hpp"
#include "nn/tensor.hpp"

namespace jezero::codegen {

namespace {

QAct qact_of(nn::Act a) {
  switch (a) {
    case nn::Act::None:
      return QAct::None;
    case nn::Act::LeakyRelu:
      return QAct::LeakyRelu;
    case nn::Act::Relu:
      return QAct::Relu;
    case nn::Act::Tanh:
      return QAct::Tanh;
    case nn::Act::Sigmoid:
      return QAct::Sigmoid;
  }
  return QAct::None;
}

template <class T>
FDense dense_of(const nn::Dense<T>& d, nn::Act a) {
  FDense f;
  f.in = d.in();
  f.out = d.out();
  f.w = nn::row_major<double>(d.W);
  f.b = nn::row_major<double>(d.b);
  f.act = qact_of(a);
  return f;
}

void dense_forward(const FDense& d, const std::vector<double>& x, std::vector<double>& pre,
                   std::vector<double>& post) {
  pre.assign(static_cast<std::size_t>(d.out), 0.0);
  post.resize(pre.size());
  for (int o = 0; o < d.out; ++o) {
    double acc = d.b[static_cast<std::size_t>(o)];
    for (int i = 0; i < d.in; ++i)
      acc += d.w[static_cast<std::size_t>(o * d.in + i)] * x[static_cast<std::size_t>(i)];
    pre[static_cast<std::size_t>(o)] = acc;
    post[static_cast<std::size_t>(o)] = act_value(d.act, acc);
  }
}

// x: CHW (or HWC bytes / 255 for the first layer).
std::vector<double> conv_forward(const FConv& c, const std::vector<double>& x, bool hwc) {
  const int P = c.px;
  std::vector<double> y(static_cast<std::size_t>(c.cout * P * P));
  for (int co = 0; co < c.cout; ++co)
    for (int oy = 0; oy < P; ++oy)
      for (int ox = 0; ox < P; ++ox) {
        double acc = c.b[static_cast<std::size_t>(co)];
        for (int ci = 0; ci < c.cin; ++ci)
          for (int ky = 0; ky < 3; ++ky)
            for (int kx = 0; kx < 3; ++kx) {
              const int iy = oy + ky - 1, ix = ox + kx - 1;
              if (iy < 0 || iy >= P || ix < 0 || ix >= P) continue;
              const int xi = hwc ? (iy * P + ix) * c.cin + ci : (ci * P + iy) * P + ix;
              acc += c.w[static_cast<std::size_t>(((co * c.cin + ci) * 3 + ky) * 3 + kx)] *
                     x[static_cast<std::size_t>(xi)];
            }
        y[static_cast<std::size_t>((co * P + oy) * P + ox)] = act_value(QAct::LeakyRelu, acc);
      }
  return y;
}

}  // namespace

double act_value(QAct a, double x) {
  switch (a) {
    case QAct::None:
      return x;
    case QAct::LeakyRelu:
      return x > 0.0 ? x : nn::kLeakySlope * x;
    case QAct::Relu:
      return x > 0.0 ? x : 0.0;
    case QAct::Tanh:
      return std::tanh(x);
    case QAct::Sigmoid:
      return 1.0 / (1.0 + std::exp(-x));
  }
  return x;
}

namespace {

// One network of agent m's band (its own graph or a draw of its ensemble).
FAgent float_network(const nn::Bundle& b, const nn::AgentModel& m, const nn::Graph& graph,
                     const std::string& file) {
  const nn::Actor<float> actor = nn::actor_from_graph(graph, b.arch, file);
  FAgent a;
  a.index = m.index;
  a.band = m.band;
  for (const auto& c : actor.extractor.conv) {
    if (c.shape.k != 3 || c.shape.stride != 1 || c.shape.pad_top != 1 || c.shape.h != c.shape.w)
      throw InputError(file, "extractor conv", "codegen needs 3x3 stride-1 pad-1 square convs");
    FConv f;
    f.cin = c.shape.cin;
    f.cout = c.shape.cout;
    f.px = c.shape.h;
    f.w = nn::row_major<double>(c.W);
    f.b = nn::row_major<double>(c.b);
    a.conv.push_back(std::move(f));
  }
  for (std::size_t i = 0; i < actor.extractor.dense.layers.size(); ++i)
    a.extractor.push_back(dense_of(actor.extractor.dense.layers[i], actor.extractor.dense.acts[i]));
  const nn::Mlp<double> head = nn::actor_head_from_graph(graph, file);
  for (std::size_t i = 0; i < head.layers.size(); ++i) {
    a.head.push_back(dense_of(head.layers[i], head.acts[i]));
    const QAct act = a.head.back().act;
    const bool last = i + 1 == head.layers.size();
    if (!(act == QAct::LeakyRelu || act == QAct::None || (last && act == QAct::Tanh)))
      throw InputError(file, "actor head layer " + std::to_string(i),
                       "codegen supports LeakyRelu/linear hidden layers and a final Tanh");
  }
  if (a.head.back().act != QAct::Tanh)
    throw InputError(file, "actions", "codegen needs the actions to be tanh-squashed");
  return a;
}

}  // namespace

FAgent float_agent(const nn::Bundle& b, std::size_t agent) {
  const nn::AgentModel& m = b.agents.at(agent);
  FAgent a = float_network(b, m, m.graph, m.file);
  for (const nn::EnsembleMember& d : m.ensemble)
    a.draws.push_back(float_network(b, m, d.graph, d.file));
  return a;
}

std::vector<double> band_actions(const FAgent& a, std::vector<double> own_actions,
                                 const std::uint8_t* frame_t, const std::uint8_t* frame_prev) {
  std::vector<double> mean = std::move(own_actions);
  for (const FAgent& d : a.draws) {
    const std::vector<double> act = run_agent(d, frame_t, frame_prev).actions();
    for (std::size_t i = 0; i < mean.size(); ++i) mean[i] += act[i];
  }
  for (double& v : mean) v /= static_cast<double>(a.networks());
  return mean;
}

FDetector float_detector(const nn::Bundle& b, std::size_t k) {
  const nn::DetectorModel& m = b.detectors.at(k);
  const nn::Detector<float> d = nn::detector_from_graph(m.graph, b.arch, m.file);
  FDetector f;
  f.features = d.lstm.input();
  f.hidden = d.lstm.hidden();
  f.w = nn::row_major<double>(d.lstm.W);
  f.r = nn::row_major<double>(d.lstm.R);
  const nn::Mat<float> bias = d.lstm.Wb + d.lstm.Rb;
  f.b = nn::row_major<double>(bias);
  for (std::size_t i = 0; i < d.head.layers.size(); ++i)
    f.head.push_back(dense_of(d.head.layers[i], d.head.acts[i]));
  if (f.head.size() != 2 || f.head[0].act != QAct::Relu || f.head[1].act != QAct::Sigmoid ||
      f.head[1].out != 1)
    throw InputError(m.file, "detector.dense", "codegen needs dense ReLU then dense Sigmoid to 1");
  return f;
}

FAgentTrace run_agent(const FAgent& a, const std::uint8_t* frame_t,
                      const std::uint8_t* frame_prev) {
  FAgentTrace t;
  const std::size_t n =
      static_cast<std::size_t>(a.conv.front().cin * a.conv.front().px * a.conv.front().px);
  std::vector<double> cat;
  for (int f = 0; f < 2; ++f) {
    const std::uint8_t* bytes = f == 0 ? frame_t : frame_prev;
    std::vector<double> x(n);
    for (std::size_t i = 0; i < n; ++i) x[i] = bytes[i] / 255.0;
    auto& tr = f == 0 ? t.conv_t : t.conv_prev;
    for (std::size_t l = 0; l < a.conv.size(); ++l) {
      x = conv_forward(a.conv[l], x, l == 0);
      tr.push_back(x);
    }
    cat.insert(cat.end(), x.begin(), x.end());
  }
  std::vector<double> pre, post, in = cat;
  for (const auto& d : a.extractor) {
    dense_forward(d, in, pre, post);
    t.extractor.push_back(post);
    in = post;
  }
  run_head(a, t.features(), t.head_pre, t.head_post);
  return t;
}

void run_head(const FAgent& a, const std::vector<double>& features,
              std::vector<std::vector<double>>& pre, std::vector<std::vector<double>>& post) {
  pre.assign(a.head.size(), {});
  post.assign(a.head.size(), {});
  for (std::size_t l = 0; l < a.head.size(); ++l)
    dense_forward(a.head[l], l == 0 ? features : post[l - 1], pre[l], post[l]);
}

std::vector<double> run_shap(const FAgent& a, const std::vector<double>& features,
                             const nn::Background& bg, std::vector<double>* m_max) {
  const std::size_t L = a.head.size();
  const int A = a.head.back().out, F = a.head.front().in;
  std::vector<std::vector<double>> px, pxo, pb, pbo;
  run_head(a, features, px, pxo);
  std::vector<double> phi(static_cast<std::size_t>(A * F), 0.0);
  if (m_max) m_max->assign(L, 0.0);
  for (int j = 0; j < bg.size(); ++j) {
    std::vector<double> b(static_cast<std::size_t>(F));
    for (int i = 0; i < F; ++i) b[static_cast<std::size_t>(i)] = bg.features(i, j);
    run_head(a, b, pb, pbo);
    // G: A x n_l multipliers w.r.t. layer l's output.
    int n = A;
    std::vector<double> g(static_cast<std::size_t>(A * A), 0.0);
    for (int k = 0; k < A; ++k) g[static_cast<std::size_t>(k * A + k)] = 1.0;
    for (std::size_t l = L; l-- > 0;) {
      const FDense& d = a.head[l];
      for (int k = 0; k < n; ++k) {
        const std::size_t kk = static_cast<std::size_t>(k);
        const double dx = px[l][kk] - pb[l][kk];
        double r = 1.0;
        if (d.act != QAct::None) {
          if (std::abs(dx) < nn::kRescaleTiny) {
            const double m = 0.5 * (px[l][kk] + pb[l][kk]);
            r = d.act == QAct::Tanh ? 1.0 - std::tanh(m) * std::tanh(m)
                                    : (m > 0.0 ? 1.0 : nn::kLeakySlope);
          } else {
            r = (pxo[l][kk] - pbo[l][kk]) / dx;
          }
        }
        for (int q = 0; q < A; ++q) g[static_cast<std::size_t>(q * n + k)] *= r;
      }
      std::vector<double> m(static_cast<std::size_t>(A * d.in), 0.0);
      for (int q = 0; q < A; ++q)
        for (int i = 0; i < d.in; ++i) {
          double acc = 0.0;
          for (int k = 0; k < n; ++k)
            acc += g[static_cast<std::size_t>(q * n + k)] *
                   d.w[static_cast<std::size_t>(k * d.in + i)];
          m[static_cast<std::size_t>(q * d.in + i)] = acc;
          if (m_max) (*m_max)[l] = std::max((*m_max)[l], std::abs(acc));
        }
      g = std::move(m);
      n = d.in;
    }
    const double w = bg.weights[static_cast<std::size_t>(j)];
    for (int q = 0; q < A; ++q)
      for (int i = 0; i < F; ++i)
        phi[static_cast<std::size_t>(q * F + i)] +=
            w * g[static_cast<std::size_t>(q * F + i)] *
            (features[static_cast<std::size_t>(i)] - b[static_cast<std::size_t>(i)]);
  }
  return phi;
}

double run_detector(const FDetector& d, const std::vector<double>& shap,
                    std::vector<double>* dense1) {
  const int H = d.hidden, F = d.features;
  const int steps = static_cast<int>(shap.size()) / F;
  std::vector<double> h(static_cast<std::size_t>(H), 0.0), c = h, pre(4 * h.size());
  for (int t = 0; t < steps; ++t) {
    for (int g = 0; g < 4 * H; ++g) {
      double acc = d.b[static_cast<std::size_t>(g)];
      for (int i = 0; i < F; ++i)
        acc += d.w[static_cast<std::size_t>(g * F + i)] * shap[static_cast<std::size_t>(t * F + i)];
      for (int j = 0; j < H; ++j)
        acc += d.r[static_cast<std::size_t>(g * H + j)] * h[static_cast<std::size_t>(j)];
      pre[static_cast<std::size_t>(g)] = acc;
    }
    for (int j = 0; j < H; ++j) {
      const auto s = [&](int gate) { return pre[static_cast<std::size_t>(gate * H + j)]; };
      const double ig = act_value(QAct::Sigmoid, s(0)), og = act_value(QAct::Sigmoid, s(1));
      const double fg = act_value(QAct::Sigmoid, s(2)), gg = std::tanh(s(3));
      const std::size_t jj = static_cast<std::size_t>(j);
      c[jj] = fg * c[jj] + ig * gg;
      h[jj] = og * std::tanh(c[jj]);
    }
  }
  std::vector<double> p1, q1, p2, q2;
  dense_forward(d.head[0], h, p1, q1);
  dense_forward(d.head[1], q1, p2, q2);
  if (dense1) *dense1 = q1;
  return q2[0];
}

}  // namespace jezero::codegen
