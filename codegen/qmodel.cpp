#include "codegen/qmodel.hpp"

#include <cmath>
#include <string>

namespace jezero::codegen {

const char* qact_name(QAct a) {
  switch (a) {
    case QAct::None:
      return "none";
    case QAct::LeakyRelu:
      return "leaky_relu";
    case QAct::Relu:
      return "relu";
    case QAct::Tanh:
      return "tanh";
    case QAct::Sigmoid:
      return "sigmoid";
  }
  return "?";
}

double TensorInfo::format_max() const {
  return std::ldexp(std::ldexp(1.0, word_bits - 1) - 1.0, -frac);
}

double TensorInfo::headroom_bits() const {
  return calib_max > 0.0 ? std::log2(format_max() / calib_max) : 0.0;
}

std::int64_t QLayer::macs() const {
  return kind == Kind::Conv ? static_cast<std::int64_t>(w.size()) * px * px
                            : static_cast<std::int64_t>(w.size());
}

std::string QLayer::split_note() const {
  return split_block > 0 ? "; on vector targets int32 blocks of " + std::to_string(split_block) +
                               " channels, weights split 8 + 8 bits"
                         : "";
}

std::string QDetector::plan_note() const {
  switch (plan) {
    case target::LstmPlan::Int32:
      return "int32";
    case target::LstmPlan::Split32:
      return "int32: W x with weights split 8 + 8 bits, R h in one sum, rounded in int32";
    case target::LstmPlan::Int64:
      break;
  }
  return "int64 per product";
}

}  // namespace jezero::codegen
