#pragma once
// The C++ emitter: a QFlight in, the flight sources out (file name ->
// contents), deterministic to the byte. The files and the API they declare
// are described in docs/codegen.md.
#include <cstdint>
#include <map>
#include <string>

#include "codegen/qmodel.hpp"

namespace jezero::codegen {

inline constexpr const char* kGeneratorVersion = "0.1.0";

// Arena layout of one task, in int16 words.
struct ArenaPlan {
  std::map<std::string, int> offset;  // buffer -> word offset
  int words = 0;                      // arena size
  int naive_words = 0;                // without liveness reuse (for the report)
};

struct Emitted {
  std::map<std::string, std::string> files;
  ArenaPlan gnc, monitor;
  int wide_words = 0;                    // int32 words of each task's wide head trace
  std::int64_t rom_bytes_per_agent = 0;  // largest agent (weights, tables of its SHAP)
};

Emitted emit(const QFlight& q);

}  // namespace jezero::codegen
