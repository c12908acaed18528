#include "verify/flight_build.hpp"

#include <spdlog/spdlog.h>

#include <chrono>
#include <fstream>

#include "common/atomic_file.hpp"
#include "common/sha256.hpp"
#include "nn/bundle.hpp"
#include "trainer/bundle_scenario.hpp"

namespace jezero::verify {
namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

nlohmann::json build_key(const std::string& bundle_sha, const CalibrationSettings& cal,
                         const std::string& scenario_sha, const CompileOptions& compile) {
  const std::filesystem::path root =
      compile.source_root.empty() ? JEZERO_SOURCE_DIR : compile.source_root;
  return {{"bundle_sha256", bundle_sha},
          {"generator_version", codegen::kGeneratorVersion},
          {"calibration",
           {{"source", kSimCalibrationVersion},
            {"scenario_sha256", scenario_sha},
            {"frames", cal.frames},
            {"episodes", cal.episodes},
            {"seed", cal.seed},
            {"shap_frames", cal.shap_frames}}},
          {"compiler", compile.compiler.empty() ? JEZERO_HOST_CXX : compile.compiler},
          {"flags", flight_compile_flags(compile)},
          {"fixed_hpp_sha256", sha256_file_hex(root / "target" / "fixed.hpp")},
          {"shim_sha256", sha256_file_hex(root / "verify" / "shim" / "flight_shim.cpp") +
                              sha256_file_hex(root / "verify" / "shim" / "flight_shim_abi.hpp")}};
}

nlohmann::json read_json_or_null(const std::filesystem::path& p) {
  std::ifstream in(p);
  if (!in) return nullptr;
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception&) {
    return nullptr;
  }
}

}  // namespace

nlohmann::json errors_json(const codegen::ErrorFigures& e) {
  nlohmann::json agents = nlohmann::json::array();
  for (const auto& a : e.agents)
    agents.push_back({{"agent", a.index},
                      {"frames", a.frames},
                      {"thrust_error_max_n", a.thrust_max_n},
                      {"thrust_error_mean_n", a.thrust_mean_n},
                      {"shap_error_max", a.shap_max},
                      {"shap_scale", a.shap_scale},
                      {"shap_error_from_features_max", a.shap_from_features_max},
                      {"shap_error_own_max", a.shap_own_max},
                      {"p_attack_error_max", a.p_attack_max},
                      {"p_attack_error_from_shap_max", a.p_attack_from_shap_max},
                      {"p_attack_error_detector_own_max", a.p_attack_detector_own_max}});
  return {{"bounds",
           {{"thrust_error_max_n", codegen::kMaxThrustErrorN},
            {"thrust_error_mean_n", codegen::kMeanThrustErrorN},
            {"shap_error_rel", codegen::kMaxShapErrorRel},
            {"p_attack_error", codegen::kMaxAttackProbError}}},
          {"agents", agents}};
}

codegen::Generated generate_into(const std::filesystem::path& bundle_dir, const sim::Scenario& sc,
                                 const std::string& scenario_label, const CalibrationSettings& cal,
                                 const std::filesystem::path& generated_dir) {
  const nn::Bundle b = nn::read_bundle(bundle_dir);
  trainer::check_frame_gaps(b, bundle_dir.string(), sc);
  const codegen::Calibration c = sim_calibration(sc, scenario_label, b, cal);
  codegen::QuantiseOptions qo;
  qo.shap_frames = cal.shap_frames;
  codegen::Generated g = codegen::generate(bundle_dir, c.frames, c.note, qo);
  codegen::write_generated(g, generated_dir);
  return g;
}

FlightBuild prepare_flight_build(const std::filesystem::path& bundle_dir, const sim::Scenario& sc,
                                 const std::string& scenario_label, const CalibrationSettings& cal,
                                 const CompileOptions& compile,
                                 const std::filesystem::path& cache_root, bool rebuild) {
  FlightBuild b;
  b.bundle_sha256 = sha256_file_hex(bundle_dir / nn::kManifestFile);
  b.key = build_key(b.bundle_sha256, cal, sc.sha256, compile);
  b.dir = cache_root / b.bundle_sha256;
  b.generated_dir = b.dir / "generated";
  b.library = b.dir / "flight.so";
  const std::filesystem::path key_file = b.dir / "key.json";
  if (!rebuild && read_json_or_null(key_file) == b.key && std::filesystem::exists(b.library)) {
    b.codegen_errors = read_json_or_null(b.dir / "codegen_errors.json");
    b.from_cache = true;
    spdlog::info("flight library from the cache: {}", b.library.string());
    return b;
  }
  std::filesystem::remove_all(b.dir);
  std::filesystem::create_directories(b.dir);
  auto t0 = std::chrono::steady_clock::now();
  const codegen::Generated g = generate_into(bundle_dir, sc, scenario_label, cal, b.generated_dir);
  b.codegen_errors = errors_json(g.errors);
  write_file_atomic(b.dir / "codegen_errors.json", b.codegen_errors.dump(2) + "\n");
  b.codegen_s = seconds_since(t0);
  t0 = std::chrono::steady_clock::now();
  compile_flight_library(b.generated_dir, b.library, compile);
  b.compile_s = seconds_since(t0);
  write_file_atomic(key_file, b.key.dump(2) + "\n");
  spdlog::info("flight library built in {:.1f} s (codegen {:.1f} s, compile {:.1f} s): {}",
               b.codegen_s + b.compile_s, b.codegen_s, b.compile_s, b.library.string());
  return b;
}

}  // namespace jezero::verify
