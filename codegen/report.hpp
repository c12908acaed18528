#pragma once
// The generation report: per network parameters, MACs, ROM and RAM; the
// format, headroom and calibration saturation of every tensor; the
// accumulator proofs; float-vs-fixed error figures against stated bounds.
#include <string>
#include <vector>

#include "codegen/emit.hpp"
#include "codegen/quantise.hpp"

namespace jezero::codegen {

// Bounds the fixed-point code must meet on calibration frames (the report
// states them; tests/codegen asserts them on the fixture).
// Thrust: 80 N is 0.6 % of the 13.3 kN main engine and 2 % of the 4 kN
// lateral thrust; what int16 activations give on a trained bundle
// (docs/codegen.md, "Measured on runs/exp3").
inline constexpr double kMaxThrustErrorN = 80.0;   // N, any axis, any frame
inline constexpr double kMeanThrustErrorN = 10.0;  // N, mean over axes and frames
// SHAP, per agent: of that agent's largest |SHAP| over the frames, or
// kShapErrorLsb LSBs of the SHAP format (the detector's input) when larger.
inline constexpr double kMaxShapErrorRel = 0.03;
inline constexpr double kShapErrorLsb = 16.0;
inline constexpr double kMaxAttackProbError = 0.02;

struct AgentErrors {
  int index = 1;
  int frames = 0;
  double thrust_max_n = 0.0, thrust_mean_n = 0.0;  // N
  // The split of thrust_max_n: the float head on the dequantised fixed
  // features against the float head on the float features (what the
  // features' error costs), and the fixed head against the float head on the
  // same fixed features (the head's own rounding). N.
  double thrust_from_features_max_n = 0.0, thrust_head_own_max_n = 0.0;
  double features_max = 0.0;  // real units
  int shap_frames = 0;
  double shap_max = 0.0, shap_mean = 0.0, shap_scale = 0.0;  // real units; scale = max |SHAP|
  double shap_bound = 0.0;  // the stated bound for shap_max (real units)
  double shap_rel() const { return shap_scale > 0.0 ? shap_max / shap_scale : 0.0; }
  // Its split: float DeepSHAP on the dequantised fixed features against
  // float DeepSHAP on the float features (what the features' error costs),
  // and the integer DeepSHAP against float DeepSHAP on the same fixed
  // features (its own rounding: multipliers, rescales, mean).
  double shap_from_features_max = 0.0, shap_own_max = 0.0;
  double p_attack_max = 0.0;  // probability
  // Its split, as the thrust's: the float detector on the dequantised fixed
  // SHAP against the float detector on the float SHAP (what the SHAP error
  // costs), and the fixed detector against the float one on the same fixed
  // SHAP (the detector's own rounding).
  double p_attack_from_shap_max = 0.0, p_attack_detector_own_max = 0.0;
};

struct ErrorFigures {
  std::vector<AgentErrors> agents;
};

ErrorFigures measure_errors(const Quantised& qz, const std::vector<FramePair>& frames,
                            int shap_frames);

// Each figure of `e` above the bound the report states, as a sentence
// ("agent 3: max P(attack) error 0.0227 > 0.02"); empty when all hold.
std::vector<std::string> over_bounds(const ErrorFigures& e);

std::string report_markdown(const Quantised& qz, const Emitted& e, const ErrorFigures& err,
                            const std::string& calibration_note, std::size_t calibration_frames);

}  // namespace jezero::codegen
