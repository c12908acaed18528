#pragma once
// The generated fixed-point code inside the host tool: compiled with the host
// compiler and the flight flags into a shared object (beside a small shim,
// verify/shim/flight_shim.cpp, that re-exports the API with C linkage) and
// loaded with dlopen, so the verifier flies exactly the sources the code
// generator wrote for this bundle.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "verify/shim/flight_shim_abi.hpp"

namespace jezero::verify {

struct CompileOptions {
  std::string compiler;  // host C++ compiler; empty: the one that built jezero
  std::string optimisation = "-O2";
  int jobs = 2;                       // compiler processes at once
  std::filesystem::path source_root;  // repo root (target/fixed.hpp, the shim); empty: built-in
};

// The flags every generated source is compiled with: the flight flags of
// tests/codegen and tests/cross plus -fPIC and hidden visibility.
std::vector<std::string> flight_compile_flags(const CompileOptions& o);

// Compiles every .cpp in `generated_dir` and the shim into `library` (a .so).
// Objects and compile.log go beside it. Throws std::runtime_error naming the
// failing command and the end of its output.
void compile_flight_library(const std::filesystem::path& generated_dir,
                            const std::filesystem::path& library, const CompileOptions& o);

// A loaded flight library. Not thread-safe: the generated steps use static
// arenas, as on the flight computer.
class FlightLibrary {
 public:
  explicit FlightLibrary(const std::filesystem::path& library);
  ~FlightLibrary();
  FlightLibrary(const FlightLibrary&) = delete;
  FlightLibrary& operator=(const FlightLibrary&) = delete;

  const shim::FlightConstants& constants() const { return constants_; }
  std::int32_t gnc_step(const std::uint8_t* frame_t, const std::uint8_t* frame_prev,
                        std::int32_t altitude_cm, std::int16_t* features_out,
                        std::int16_t* actions_out) const {
    return gnc_(frame_t, frame_prev, altitude_cm, features_out, actions_out);
  }
  // shap_prev: the agent's shap_out of the step before, or nullptr (the
  // generated monitor_step's).
  std::int32_t monitor_step(std::int32_t agent, const std::int16_t* features,
                            const std::int16_t* shap_prev, std::int16_t* shap_out,
                            std::int16_t* p_attack_q15, bool* attack) const {
    return monitor_(agent, features, shap_prev, shap_out, p_attack_q15, attack);
  }
  std::int32_t select_agent(std::int32_t altitude_cm) const { return select_(altitude_cm); }

 private:
  void* handle_ = nullptr;
  shim::FlightConstants constants_{};
  JezeroShimGncStepFn gnc_ = nullptr;
  JezeroShimMonitorStepFn monitor_ = nullptr;
  JezeroShimSelectAgentFn select_ = nullptr;
};

}  // namespace jezero::verify
