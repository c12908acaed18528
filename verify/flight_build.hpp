#pragma once
// Code generation and compilation of a bundle's flight code for the
// verifier, cached by the bundle's SHA-256 (of its manifest.json, which
// hashes every other file of the bundle): a second `jezero verify` of the
// same bundle with the same settings reuses the shared object.
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "codegen/codegen.hpp"
#include "sim/scenario.hpp"
#include "verify/flight_library.hpp"
#include "verify/sim_calibration.hpp"

namespace jezero::verify {

struct FlightBuild {
  std::filesystem::path dir;            // cache_root / bundle sha256
  std::filesystem::path generated_dir;  // the emitted sources and report.md
  std::filesystem::path library;        // flight.so
  std::string bundle_sha256;
  nlohmann::json key;             // everything the build depends on
  nlohmann::json codegen_errors;  // the generator's float-vs-fixed figures (calibration frames)
  bool from_cache = false;
  double codegen_s = 0, compile_s = 0;  // s, 0 when cached
};

// The generator's figures as JSON (per agent) with the bounds it states.
nlohmann::json errors_json(const codegen::ErrorFigures& e);

// Runs the code generator on `bundle_dir` with simulator calibration into
// `generated_dir` (written atomically, file by file).
codegen::Generated generate_into(const std::filesystem::path& bundle_dir, const sim::Scenario& sc,
                                 const std::string& scenario_label, const CalibrationSettings& cal,
                                 const std::filesystem::path& generated_dir);

// Returns the cached build of the bundle when its key matches, else
// generates and compiles it afresh (rebuild = true forces that). The key is
// written last, so a stopped build is never taken for a finished one.
FlightBuild prepare_flight_build(const std::filesystem::path& bundle_dir, const sim::Scenario& sc,
                                 const std::string& scenario_label, const CalibrationSettings& cal,
                                 const CompileOptions& compile,
                                 const std::filesystem::path& cache_root, bool rebuild);

}  // namespace jezero::verify
