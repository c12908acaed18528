#pragma once
// The paper's networks built from nn/layers.hpp: the CNN feature extractor
// over the frame pair, the Gaussian tanh-squashed actor, the twin critics and
// the SHAP-matrix LSTM detector. Each forward pass writes into a Pass the
// caller owns (one per use: training batch, target batch, flight), so buffers
// are reused across steps and nothing is allocated once sizes are stable.
#include <cstdint>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "nn/arch.hpp"
#include "nn/layers.hpp"

namespace jezero::nn {

// Dense layers, each followed by its activation.
template <class T>
struct Mlp {
  std::vector<Dense<T>> layers;
  std::vector<Act> acts;

  struct Pass {
    const Mat<T>* input = nullptr;  // must outlive backward
    std::vector<Mat<T>> pre, post;  // per layer
    Mat<T> d, d2;
  };

  Mlp() = default;
  // widths: in, hidden..., out; acts: one per layer (widths.size() - 1).
  Mlp(const std::vector<int>& widths, const std::vector<Act>& activations);
  void init(Rng& rng);
  const Mat<T>& forward(const Mat<T>& x, Pass& p) const;
  void backward(Pass& p, const Mat<T>& dy, Mat<T>* dx);
  void params(const std::string& prefix, std::vector<ParamRef<T>>& out);
  std::int64_t param_count() const;
  std::int64_t macs() const;
  int in() const { return layers.front().in(); }
  int out() const { return layers.back().out(); }
};

// Both frames through the same 3 conv layers (LeakyReLU 0.01), the two maps
// concatenated (current first), then dense, dense (LeakyReLU) and a linear
// dense to the features.
template <class T>
struct Extractor {
  std::vector<Conv2d<T>> conv;  // 3
  Mlp<T> dense;

  struct Pass {
    Mat<T> x2;  // frame_size x 2B: [current | previous]
    std::vector<typename Conv2d<T>::Scratch> cs;
    std::vector<Mat<T>> pre, post;  // per conv
    Mat<T> cat;                     // 2*c3*px*px x B
    typename Mlp<T>::Pass dp;
    Mat<T> dcat, d, d2;
  };

  Extractor() = default;
  explicit Extractor(const ArchSpec& a);
  void init(Rng& rng);
  // frames: frame_size x B, CHW RGB in [0, 1]; returns the features (F x B).
  const Mat<T>& forward(const Mat<T>& frame_t, const Mat<T>& frame_prev, Pass& p) const;
  // dframe_* may be null (no input gradient wanted).
  void backward(Pass& p, const Mat<T>& dfeatures, Mat<T>* dframe_t, Mat<T>* dframe_prev);
  void params(const std::string& prefix, std::vector<ParamRef<T>>& out);
  std::int64_t param_count() const;
  std::int64_t macs() const;  // per sample (both frames)
};

// Actor: extractor, a LeakyReLU trunk, a mean head and a log-std head. What
// flies is tanh(mean).
template <class T>
struct Actor {
  static constexpr double kLogStdMin = -20.0, kLogStdMax = 2.0;
  Extractor<T> extractor;
  Mlp<T> trunk;
  Dense<T> mean, log_std;

  struct Pass {
    typename Extractor<T>::Pass ep;
    typename Mlp<T>::Pass tp;
    Mat<T> features;              // F x B (copy, stable for DeepSHAP and the critic)
    Mat<T> mu;                    // A x B, before tanh
    Mat<T> log_std_raw, log_std;  // A x B, log_std clamped
    Mat<T> action;                // A x B, tanh(mu)
    Mat<T> dtrunk, dtmp, dfeat;
  };

  Actor() = default;
  explicit Actor(const ArchSpec& a);
  void init(Rng& rng);
  void forward(const Mat<T>& frame_t, const Mat<T>& frame_prev, Pass& p) const;
  // Gradients of a loss with respect to mu and log_std (clamped entries get
  // none) and, optionally, an extra gradient on the features.
  void backward(Pass& p, const Mat<T>& dmu, const Mat<T>* dlog_std, const Mat<T>* dfeatures,
                Mat<T>* dframe_t, Mat<T>* dframe_prev);
  // Batch-1 flight path: frames are frame_size floats each; writes F
  // features and A squashed mean actions. Allocates nothing after the first
  // call; runs Eigen single-threaded while it works (set globally, so do not
  // call it while another thread runs Eigen products).
  void act(const T* frame_t, const T* frame_prev, T* features, T* action);
  void params(std::vector<ParamRef<T>>& out);
  std::int64_t param_count() const;
  std::int64_t flight_macs() const;  // extractor + trunk + mean, per sample

 private:
  Pass flight_;
  Mat<T> flight_t_, flight_prev_;
};

// a = tanh(mu + exp(log_std) * eps) and its log-density with the tanh
// correction (Haarnoja et al. 2018, App. C); logp is 1 x B.
template <class T>
void squashed_gaussian_sample(const Mat<T>& mu, const Mat<T>& log_std, const Mat<T>& eps, Mat<T>& a,
                              Mat<T>& logp);
// Given dL/da and dL/dlogp, gradients with respect to mu and log_std.
template <class T>
void squashed_gaussian_backward(const Mat<T>& log_std, const Mat<T>& eps, const Mat<T>& a,
                                const Mat<T>& da, const Mat<T>& dlogp, Mat<T>& dmu,
                                Mat<T>& dlog_std);

// Twin critics Q1, Q2 on [features, action] over their own extractor.
template <class T>
struct Critic {
  Extractor<T> extractor;
  Mlp<T> q1, q2;

  struct Pass {
    typename Extractor<T>::Pass ep;
    Mat<T> input;  // (F + A) x B
    typename Mlp<T>::Pass p1, p2;
    Mat<T> din1, din2, dfeat;
  };

  Critic() = default;
  explicit Critic(const ArchSpec& a);
  void init(Rng& rng);
  // q1, q2: 1 x B, valid until the next forward on p.
  void forward(const Mat<T>& frame_t, const Mat<T>& frame_prev, const Mat<T>& action,
               Pass& p) const;
  const Mat<T>& q1_out(const Pass& p) const { return p.p1.post.back(); }
  const Mat<T>& q2_out(const Pass& p) const { return p.p2.post.back(); }
  // through_extractor = false stops at the features (the actor's update);
  // daction (A x B) is optional.
  void backward(Pass& p, const Mat<T>& dq1, const Mat<T>& dq2, bool through_extractor,
                Mat<T>* daction);
  void params(std::vector<ParamRef<T>>& out);
  std::int64_t param_count() const;
};

// Whether the frame agent flies at `step` has a step before for the change
// input: the one explained last, if the same agent flew it one step earlier.
// A new agent's first frame, or one after a gap, has none (a change of 0).
// In flight, target/executive.cpp applies the same rule.
inline bool is_step_after(int agent_before, std::int64_t step_before, int agent,
                          std::int64_t step) {
  return agent_before == agent && step_before + 1 == step;
}

// One frame's detector input, row by row, as the LSTM and the detector
// graphs read it: the n = A F SHAP values (action by action), then, when
// with_change, their change since `before` (the same agent's n values one
// step before; nullptr: no step before, a change of 0). out holds n, or 2 n.
template <class T>
void detector_input(const T* shap, const T* before, std::size_t n, bool with_change, T* out) {
  for (std::size_t i = 0; i < n; ++i) {
    out[i] = shap[i];
    if (with_change) out[n + i] = before == nullptr ? T(0) : shap[i] - before[i];
  }
}
template <class T>
std::vector<T> detector_input(const std::vector<T>& shap,
                              const std::type_identity_t<std::vector<T>>* before,
                              bool with_change) {
  if (before != nullptr && before->size() != shap.size())
    throw std::invalid_argument("detector_input: the step before has another size");
  std::vector<T> x(with_change ? 2 * shap.size() : shap.size());
  detector_input(shap.data(), before == nullptr ? nullptr : before->data(), shap.size(),
                 with_change, x.data());
  return x;
}

// LSTM over the 3 rows of the 3 x F SHAP matrix (then, reading the change,
// the 3 rows of its change), its last hidden state through dense (ReLU) and
// dense to 1 (sigmoid): P(attack).
template <class T>
struct Detector {
  Lstm<T> lstm;
  Mlp<T> head;

  struct Pass {
    std::vector<Mat<T>> rows;  // 3 x (F x B)
    typename Lstm<T>::Cache lc;
    typename Mlp<T>::Pass hp;
    Mat<T> h, dh;
  };

  Detector() = default;
  Detector(const ArchSpec& a);
  void init(Rng& rng);
  // shap: (3*F) x B, sample column = the 3 x F matrix row-major (action row
  // by row). Returns P(attack), 1 x B.
  const Mat<T>& forward(const Mat<T>& shap, Pass& p) const;
  void backward(Pass& p, const Mat<T>& dprob);
  void params(std::vector<ParamRef<T>>& out);
  std::int64_t param_count() const;
  std::int64_t macs() const;
  int features() const { return lstm.input(); }
};

// Copies every parameter value of `from` into `to` (same architecture);
// target networks and float <-> double use it.
template <template <class> class Net, class S, class D>
void copy_params(Net<S>& from, Net<D>& to) {
  std::vector<ParamRef<S>> a;
  std::vector<ParamRef<D>> b;
  from.params(a);
  to.params(b);
  if (a.size() != b.size()) throw std::invalid_argument("copy_params: different architectures");
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (a[i].value->rows() != b[i].value->rows() || a[i].value->cols() != b[i].value->cols())
      throw std::invalid_argument("copy_params: shape of " + a[i].name + " differs");
    *b[i].value = a[i].value->template cast<D>();
  }
}

}  // namespace jezero::nn
