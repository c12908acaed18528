#include "nn/export.hpp"

#include <set>

#include "common/input_error.hpp"

namespace jezero::nn {

namespace {

using RowMatF = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

Tensor tensor_of(const Mat<float>& m, std::vector<std::int64_t> shape) {
  RowMatF r = m;  // ONNX is row-major
  Tensor t;
  t.shape = std::move(shape);
  t.data.assign(r.data(), r.data() + r.size());
  return t;
}

Attr int_attr(std::int64_t v) {
  Attr a;
  a.kind = Attr::Kind::Int;
  a.i = v;
  return a;
}
Attr float_attr(float v) {
  Attr a;
  a.kind = Attr::Kind::Float;
  a.f = v;
  return a;
}
Attr ints_attr(std::vector<std::int64_t> v) {
  Attr a;
  a.kind = Attr::Kind::Ints;
  a.ints = std::move(v);
  return a;
}

Node node(std::string op, std::string name, std::vector<std::string> in,
          std::vector<std::string> out) {
  Node n;
  n.op = std::move(op);
  n.name = std::move(name);
  n.inputs = std::move(in);
  n.outputs = std::move(out);
  return n;
}

void add_dense(Graph& g, const Dense<float>& d, const std::string& prefix, const std::string& in,
               const std::string& out) {
  g.initializers[prefix + ".weight"] = tensor_of(d.W, {d.out(), d.in()});
  g.initializers[prefix + ".bias"] = tensor_of(d.b, {d.out()});
  Node n = node("Gemm", prefix, {in, prefix + ".weight", prefix + ".bias"}, {out});
  n.attrs["transB"] = int_attr(1);
  g.nodes.push_back(std::move(n));
}

void add_act(Graph& g, Act a, const std::string& name, const std::string& in,
             const std::string& out) {
  switch (a) {
    case Act::None:
      break;
    case Act::LeakyRelu: {
      Node n = node("LeakyRelu", name, {in}, {out});
      n.attrs["alpha"] = float_attr(static_cast<float>(kLeakySlope));
      g.nodes.push_back(std::move(n));
      break;
    }
    case Act::Relu:
      g.nodes.push_back(node("Relu", name, {in}, {out}));
      break;
    case Act::Tanh:
      g.nodes.push_back(node("Tanh", name, {in}, {out}));
      break;
    case Act::Sigmoid:
      g.nodes.push_back(node("Sigmoid", name, {in}, {out}));
      break;
  }
}

// Appends an Mlp; returns the name of its output.
std::string add_mlp(Graph& g, const Mlp<float>& m, const std::string& prefix, std::string in,
                    const std::string& final_out) {
  for (std::size_t i = 0; i < m.layers.size(); ++i) {
    const std::string p = prefix + std::to_string(i);
    const bool last = i + 1 == m.layers.size();
    const bool has_act = m.acts[i] != Act::None;
    const std::string lin = last && !has_act ? final_out : p + ".out";
    add_dense(g, m.layers[i], p, in, lin);
    in = lin;
    if (has_act) {
      const std::string o = last ? final_out : p + ".act";
      add_act(g, m.acts[i], p + ".act", in, o);
      in = o;
    }
  }
  return in;
}

const Tensor& init_of(const Graph& g, const std::string& name, const std::string& file) {
  auto it = g.initializers.find(name);
  if (it == g.initializers.end())
    throw InputError(file, name, "initialiser missing (not a graph nn/ wrote)");
  return it->second;
}

void load(Mat<float>& m, const Graph& g, const std::string& name, const std::string& file) {
  const Tensor& t = init_of(g, name, file);
  if (t.size() != m.size())
    throw InputError(file, name,
                     "has " + std::to_string(t.size()) + " values, the architecture needs " +
                         std::to_string(m.size()));
  m = Eigen::Map<const RowMatF>(t.data.data(), m.rows(), m.cols());
}

void load_mlp(Mlp<float>& m, const Graph& g, const std::string& prefix, const std::string& file) {
  for (std::size_t i = 0; i < m.layers.size(); ++i) {
    load(m.layers[i].W, g, prefix + std::to_string(i) + ".weight", file);
    load(m.layers[i].b, g, prefix + std::to_string(i) + ".bias", file);
  }
}

}  // namespace

Graph agent_graph(const Actor<float>& actor, const ArchSpec& arch, const std::string& name) {
  Graph g;
  g.name = name;
  const std::int64_t px = arch.image_px;
  g.inputs = {{kFrameT, {-1, 3, px, px}}, {kFramePrev, {-1, 3, px, px}}};
  g.outputs = {{kFeatures, {-1, arch.features()}}, {kActions, {-1, arch.actions}}};
  for (std::size_t i = 0; i < actor.extractor.conv.size(); ++i) {
    const auto& c = actor.extractor.conv[i];
    const std::string p = "extractor.conv" + std::to_string(i);
    g.initializers[p + ".weight"] =
        tensor_of(c.W, {c.shape.cout, c.shape.cin, c.shape.k, c.shape.k});
    g.initializers[p + ".bias"] = tensor_of(c.b, {c.shape.cout});
  }
  std::vector<std::string> maps;
  for (const std::string frame : {kFrameT, kFramePrev}) {
    std::string in = frame;
    for (std::size_t i = 0; i < actor.extractor.conv.size(); ++i) {
      const std::string p = "extractor.conv" + std::to_string(i);
      const std::string tag = p + "." + frame;
      Node n = node("Conv", tag, {in, p + ".weight", p + ".bias"}, {tag + ".out"});
      n.attrs["kernel_shape"] = ints_attr({3, 3});
      n.attrs["strides"] = ints_attr({1, 1});
      n.attrs["pads"] = ints_attr({1, 1, 1, 1});
      g.nodes.push_back(std::move(n));
      add_act(g, Act::LeakyRelu, tag + ".act", tag + ".out", tag + ".act");
      in = tag + ".act";
    }
    maps.push_back(in);
  }
  Node cat = node("Concat", "extractor.concat", maps, {"extractor.concat"});
  cat.attrs["axis"] = int_attr(1);
  g.nodes.push_back(std::move(cat));
  Node flat = node("Flatten", "extractor.flatten", {"extractor.concat"}, {"extractor.flat"});
  flat.attrs["axis"] = int_attr(1);
  g.nodes.push_back(std::move(flat));
  add_mlp(g, actor.extractor.dense, "extractor.dense", "extractor.flat", kFeatures);
  const std::string h = add_mlp(g, actor.trunk, "actor.trunk", kFeatures, "actor.trunk.out");
  add_dense(g, actor.mean, "actor.mean", h, "actor.mean.out");
  add_act(g, Act::Tanh, "actor.squash", "actor.mean.out", kActions);
  return g;
}

Graph detector_graph(const Detector<float>& d, const std::string& name, int steps) {
  Graph g;
  g.name = name;
  const std::int64_t F = d.lstm.input(), H = d.lstm.hidden();
  g.inputs = {{kShapInput, {steps, -1, F}}};
  g.outputs = {{kAttackProb, {-1, 1}}};
  g.initializers["detector.lstm.W"] = tensor_of(d.lstm.W, {1, 4 * H, F});
  g.initializers["detector.lstm.R"] = tensor_of(d.lstm.R, {1, 4 * H, H});
  Mat<float> b(8 * H, 1);
  b << d.lstm.Wb, d.lstm.Rb;
  g.initializers["detector.lstm.B"] = tensor_of(b, {1, 8 * H});
  Node l = node("LSTM", "detector.lstm",
                {kShapInput, "detector.lstm.W", "detector.lstm.R", "detector.lstm.B"},
                {"detector.lstm.Y", "detector.lstm.Y_h"});
  l.attrs["hidden_size"] = int_attr(H);
  g.nodes.push_back(std::move(l));
  Tensor shape;
  shape.shape = {2};
  shape.data = {-1.0f, static_cast<float>(H)};
  g.initializers["detector.h_shape"] = shape;
  g.nodes.push_back(
      node("Reshape", "detector.h", {"detector.lstm.Y_h", "detector.h_shape"}, {"detector.h"}));
  add_mlp(g, d.head, "detector.dense", "detector.h", kAttackProb);
  return g;
}

Mlp<double> actor_head_from_graph(const Graph& g, const std::string& file) {
  std::map<std::string, const Node*> producer;
  for (const auto& n : g.nodes)
    for (const auto& o : n.outputs) producer[o] = &n;
  auto weight = [&](const Node& n, std::size_t i) -> const Tensor& {
    if (i >= n.inputs.size() || !g.initializers.count(n.inputs[i]))
      throw InputError(file, "node " + n.label(),
                       "actor head: operand " + std::to_string(i) + " must be an initialiser");
    return g.initializers.at(n.inputs[i]);
  };
  // Walk upstream from the actions to the features.
  std::vector<Dense<double>> layers;
  std::vector<Act> acts;
  Act pending = Act::None;
  std::string cur = kActions;
  while (cur != kFeatures) {
    auto it = producer.find(cur);
    if (it == producer.end())
      throw InputError(file, cur, "actor head: no path from 'features' to 'actions'");
    const Node& n = *it->second;
    const std::string where = "node " + n.label();
    auto set_act = [&](Act a) {
      if (pending != Act::None)
        throw InputError(file, where, "actor head: two activations in a row");
      pending = a;
    };
    if (n.op == "Tanh") {
      set_act(Act::Tanh);
    } else if (n.op == "Sigmoid") {
      set_act(Act::Sigmoid);
    } else if (n.op == "Relu") {
      set_act(Act::Relu);
    } else if (n.op == "LeakyRelu") {
      if (std::abs(n.attr_float("alpha", 0.01f) - static_cast<float>(kLeakySlope)) > 1e-7f)
        throw InputError(file, where, "actor head: LeakyRelu alpha must be 0.01");
      set_act(Act::LeakyRelu);
    } else if (n.op == "Identity") {
    } else if (n.op == "Gemm" || n.op == "Add") {
      const Tensor* w = nullptr;
      const Tensor* b = nullptr;
      std::string next;
      bool transB = false;
      if (n.op == "Gemm") {
        if (n.attr_int("transA", 0) != 0 || n.attr_float("alpha", 1.0f) != 1.0f ||
            n.attr_float("beta", 1.0f) != 1.0f)
          throw InputError(file, where,
                           "actor head: Gemm with transA, alpha or beta is not supported");
        w = &weight(n, 1);
        b = n.inputs.size() > 2 && !n.inputs[2].empty() ? &weight(n, 2) : nullptr;
        transB = n.attr_int("transB", 0) != 0;
        next = n.inputs[0];
      } else {
        // MatMul + Add
        const bool first_const = g.initializers.count(n.inputs[0]) > 0;
        b = &weight(n, first_const ? 0 : 1);
        auto mm = producer.find(n.inputs[first_const ? 1 : 0]);
        if (mm == producer.end() || mm->second->op != "MatMul")
          throw InputError(file, where, "actor head: Add must follow a MatMul");
        w = &weight(*mm->second, 1);
        next = mm->second->inputs[0];
      }
      if (w->shape.size() != 2) throw InputError(file, where, "actor head: weight must be rank 2");
      const auto out = transB ? w->shape[0] : w->shape[1];
      const auto in = transB ? w->shape[1] : w->shape[0];
      Dense<double> d(static_cast<int>(in), static_cast<int>(out));
      Eigen::Map<const RowMatF> wm(w->data.data(), w->shape[0], w->shape[1]);
      if (transB) {
        d.W = wm.cast<double>();
      } else {
        d.W = wm.transpose().cast<double>();
      }
      if (b != nullptr) {
        if (b->size() != out) throw InputError(file, where, "actor head: bias size does not match");
        for (std::int64_t i = 0; i < out; ++i)
          d.b(i, 0) = static_cast<double>(b->data[static_cast<std::size_t>(i)]);
      }
      layers.insert(layers.begin(), std::move(d));
      acts.insert(acts.begin(), pending);
      pending = Act::None;
      cur = next;
      continue;
    } else {
      throw InputError(file, where,
                       "actor head: operator " + n.op + " between features and actions");
    }
    cur = n.inputs.at(0);
  }
  if (pending != Act::None)
    throw InputError(file, kFeatures, "actor head: starts with an activation, not a dense layer");
  if (layers.empty()) throw InputError(file, kActions, "actor head: no dense layer");
  Mlp<double> m;
  m.layers = std::move(layers);
  m.acts = std::move(acts);
  for (std::size_t i = 1; i < m.layers.size(); ++i)
    if (m.layers[i].in() != m.layers[i - 1].out())
      throw InputError(file, kActions, "actor head: layer sizes do not chain");
  return m;
}

Actor<float> actor_from_graph(const Graph& g, const ArchSpec& arch, const std::string& file) {
  Actor<float> a(arch);
  for (std::size_t i = 0; i < a.extractor.conv.size(); ++i) {
    const std::string p = "extractor.conv" + std::to_string(i);
    load(a.extractor.conv[i].W, g, p + ".weight", file);
    load(a.extractor.conv[i].b, g, p + ".bias", file);
  }
  load_mlp(a.extractor.dense, g, "extractor.dense", file);
  load_mlp(a.trunk, g, "actor.trunk", file);
  load(a.mean.W, g, "actor.mean.weight", file);
  load(a.mean.b, g, "actor.mean.bias", file);
  return a;
}

Detector<float> detector_from_graph(const Graph& g, const ArchSpec& arch, const std::string& file) {
  Detector<float> d(arch);
  load(d.lstm.W, g, "detector.lstm.W", file);
  load(d.lstm.R, g, "detector.lstm.R", file);
  Mat<float> b(8 * d.lstm.hidden(), 1);
  load(b, g, "detector.lstm.B", file);
  d.lstm.Wb = b.topRows(4 * d.lstm.hidden());
  d.lstm.Rb = b.bottomRows(4 * d.lstm.hidden());
  load_mlp(d.head, g, "detector.dense", file);
  return d;
}

}  // namespace jezero::nn
