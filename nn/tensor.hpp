#pragma once
// The one activation layout of nn/: a column per sample, a row per feature,
// features of an image in CHW order. Column j is then exactly sample j of an
// ONNX [B, C, H, W] or [B, F] tensor, so moving data in and out is a copy.
#include <Eigen/Core>
#include <cstddef>
#include <vector>

namespace jezero::nn {

template <class T>
using Mat = Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic>;  // features x batch
template <class T>
using Vec = Eigen::Matrix<T, Eigen::Dynamic, 1>;

// A matrix's values row by row (ONNX and the flight code's order; a SHAP
// matrix, A x F, then reads action by action).
template <class T, class M>
std::vector<T> row_major(const M& m) {
  std::vector<T> v(static_cast<std::size_t>(m.rows() * m.cols()));
  for (Eigen::Index r = 0; r < m.rows(); ++r)
    for (Eigen::Index c = 0; c < m.cols(); ++c)
      v[static_cast<std::size_t>(r * m.cols() + c)] = static_cast<T>(m(r, c));
  return v;
}

}  // namespace jezero::nn
