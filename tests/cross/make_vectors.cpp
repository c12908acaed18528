// Writes the cross-target test vectors (a C++ header): the inputs the target
// cannot regenerate from a seed, and every expected output, computed by the
// integer reference interpreter (codegen/reference.cpp) on the tiny fixture
// bundle, the one the golden generated code comes from. The target
// (tests/cross/bitexact_main.cpp) compares each output with these and
// prints the first mismatch.
#include <spdlog/spdlog.h>

#include <array>
#include <cstdint>
#include <filesystem>
#include <ostream>
#include <string>
#include <vector>

#include "codegen/reference.hpp"
#include "common/atomic_file.hpp"
#include "tests/codegen/fixture.hpp"
#include "tests/cross/inputs.hpp"

namespace jezero::cross {
namespace {

namespace cg = jezero::codegen;

// Altitudes around every band edge of the fixture (cm).
constexpr std::array<std::int32_t, 10> kAltitudes = {INT32_MIN, -1,    0,     2999,      3000,
                                                     3001,      39999, 40000, 150000000, INT32_MAX};

struct Vectors {
  std::uint64_t frame_digest = 0;
  std::vector<std::int16_t> gnc;  // per agent, pair: agent, features, actions
  std::vector<std::int16_t> shap_in, shap_out;
  std::vector<std::int16_t> det_in, det_out;  // det_out: p, attack
  std::vector<std::int16_t> monitor;          // per agent, pair: status, shap, p, attack
  std::vector<std::int32_t> select;           // altitude, agent
  std::uint64_t requant_act = 0, rescale_leaky = 0, tanh = 0, sigmoid = 0, rescale_tanh = 0,
                requant = 0, div = 0;
  std::uint64_t output_digest = 0;
};

std::int16_t i16(int v) { return static_cast<std::int16_t>(v); }

// The spec's tanh derivative (docs/integer-spec.md) from the reference's
// primitives: sat16(16384 - round(y^2, 16)).
void networks(const cg::QFlight& q, Vectors& v, Fnv& out) {
  const int bytes = q.px * q.px * q.channels;
  const int nf = q.features, na = q.actions, ns = q.actions * q.features;
  const std::array<std::int32_t, 3> altitude = {150000, 10000, 500};  // cm, one per band
  std::vector<std::uint8_t> ft(static_cast<std::size_t>(bytes)), fp(ft.size());
  std::vector<std::int16_t> f(static_cast<std::size_t>(nf)), a(static_cast<std::size_t>(na)),
      s(static_cast<std::size_t>(ns));
  Fnv frames;
  for (std::size_t k = 0; k < q.agents.size(); ++k) {
    Rng r{kFrameSeed + k};
    for (int n = 0; n < kFramePairsPerAgent; ++n) {
      make_pair(r, n, ft.data(), fp.data(), bytes);
      for (int i = 0; i < bytes; ++i) frames.byte(ft[static_cast<std::size_t>(i)]);
      for (int i = 0; i < bytes; ++i) frames.byte(fp[static_cast<std::size_t>(i)]);
      const int agent = cg::ref::select_agent(q, altitude[k]);
      cg::ref::agent(q, q.agents[static_cast<std::size_t>(agent - 1)], ft.data(), fp.data(),
                     f.data(), a.data());
      v.gnc.push_back(i16(agent));
      v.gnc.insert(v.gnc.end(), f.begin(), f.end());
      v.gnc.insert(v.gnc.end(), a.begin(), a.end());
      out.i32(agent);
      for (auto x : f) out.i16(x);
      for (auto x : a) out.i16(x);
      // The monitor on the GNC task's agent and features, as the executive chains them.
      cg::ref::shap(q, q.agents[static_cast<std::size_t>(agent - 1)], f.data(), s.data());
      bool attack = false;
      const std::int16_t p = cg::ref::detector(q, agent, s.data(), nullptr, &attack);
      v.monitor.push_back(0);
      v.monitor.insert(v.monitor.end(), s.begin(), s.end());
      v.monitor.push_back(p);
      v.monitor.push_back(i16(attack ? 1 : 0));
      out.i32(0);
      for (auto x : s) out.i16(x);
      out.i16(p);
      out.byte(attack ? 1 : 0);
    }
  }
  v.frame_digest = frames.h;

  // SHAP inputs as tests/codegen/test_bitexact.cpp builds them: random,
  // saturating extremes, equal to a background sample (every dx == 0, the
  // derivative fallback), near one, and small.
  Rng r{12345};
  std::vector<std::int16_t> x(static_cast<std::size_t>(nf));
  for (std::size_t k = 0; k < q.agents.size(); ++k) {
    const auto& bg = q.agents[k].bg_features;
    for (int n = 0; n < kShapInputsPerAgent; ++n) {
      const int kind = n % 5;
      for (int i = 0; i < nf; ++i) {
        const std::int16_t b = bg[static_cast<std::size_t>((n % q.agents[k].background) * nf + i)];
        const auto rnd = r.next();
        x[static_cast<std::size_t>(i)] = kind == 0   ? i16(static_cast<int>(rnd & 0xFFFF) - 32768)
                                         : kind == 1 ? i16(i % 2 != 0 ? 32767 : -32768)
                                         : kind == 2 ? b
                                         : kind == 3 ? i16(b + static_cast<int>(rnd % 5) - 2)
                                                     : i16(static_cast<int>(rnd % 4001) - 2000);
      }
      cg::ref::shap(q, q.agents[k], x.data(), s.data());
      v.shap_in.insert(v.shap_in.end(), x.begin(), x.end());
      v.shap_out.insert(v.shap_out.end(), s.begin(), s.end());
      out.i32(0);
      for (auto y : s) out.i16(y);
    }
  }

  // Detector inputs: random, extremes, small values, all +max or all -max.
  for (int n = 0; n < kDetectorInputs; ++n) {
    const int kind = n % 4;
    for (int i = 0; i < ns; ++i) {
      const auto rnd = r.next();
      s[static_cast<std::size_t>(i)] = kind == 0   ? i16(static_cast<int>(rnd & 0xFFFF) - 32768)
                                       : kind == 1 ? i16(i % 3 != 0 ? 32767 : -32768)
                                       : kind == 2 ? i16(static_cast<int>(rnd % 201) - 100)
                                                   : i16((n & 1) != 0 ? 32767 : -32768);
    }
    bool attack = false;
    // As bitexact_main.cpp: input n goes to agent 1 + n % agents.
    const int agent = 1 + n % static_cast<int>(q.agents.size());
    // The input before as the step before (bitexact_main.cpp does the same).
    const std::int16_t* before =
        n > 0 ? v.det_in.data() + v.det_in.size() - static_cast<std::size_t>(ns) : nullptr;
    const std::int16_t p = cg::ref::detector(q, agent, s.data(), before, &attack);
    v.det_in.insert(v.det_in.end(), s.begin(), s.end());
    v.det_out.push_back(p);
    v.det_out.push_back(i16(attack ? 1 : 0));
    out.i16(p);
  }

  for (std::int32_t cm : kAltitudes) {
    const int agent = cg::ref::select_agent(q, cm);
    v.select.push_back(cm);
    v.select.push_back(agent);
    out.i32(agent);
  }
}

void primitives(const cg::QFlight& q, Vectors& v) {
  Fnv act, leaky, tanh, sigmoid, tanh_rescale, requant, div;
  for (int i = -32768; i <= 32767; ++i) {
    const std::int16_t x = i16(i);
    tanh.i16(cg::ref::lookup(q.tanh_table, x));
    sigmoid.i16(cg::ref::lookup(q.sigmoid_table, x));
  }
  for (int i = 0; i < kRequantCases; ++i) {
    const RequantCase c = requant_case(i);
    requant.i16(cg::ref::saturate(cg::ref::round_shift(c.acc, c.shift)));
    // The spec's activation on the accumulator, written out (integer-spec.md).
    const int s = act_shift(c);
    act.i16(cg::ref::saturate(c.acc < 0 ? cg::ref::round_shift(c.acc * 167772, s + 24)
                                        : cg::ref::round_shift(c.acc, s)));
    act.i16(cg::ref::saturate(c.acc < 0 ? 0 : cg::ref::round_shift(c.acc, s)));
  }
  for (int i = 0; i < kRescaleCases; ++i) {
    const RescaleCase c = rescale_case(i);
    leaky.i16(cg::ref::rescale_leaky(c.z, c.z0));
    tanh_rescale.i16(cg::ref::rescale_tanh(c.y, c.y0, c.z, c.z0, c.zf));
    const std::uint64_t n = div_num(c), d = div_den(c);
    div.i16(i16(static_cast<int>(n / d < 16384 ? n / d : 16384)));
  }
  v.requant_act = act.h;
  v.rescale_leaky = leaky.h;
  v.tanh = tanh.h;
  v.sigmoid = sigmoid.h;
  v.rescale_tanh = tanh_rescale.h;
  v.requant = requant.h;
  v.div = div.h;
}

template <class T>
void array(std::ostream& o, const char* type, const char* name, const std::vector<T>& values) {
  o << "inline constexpr " << type << " " << name << "[" << values.size() << "] = {";
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (i % 16 == 0) o << "\n   ";
    // INT32_MIN is not a literal: write it as an expression.
    if (values[i] == INT32_MIN)
      o << " INT32_MIN,";
    else
      o << " " << values[i] << ",";
  }
  o << "\n};\n";
}

void digest(std::ostream& o, const char* name, std::uint64_t h) {
  o << "inline constexpr std::uint64_t " << name << " = 0x" << std::hex << h << std::dec
    << "ULL;\n";
}

void write_header(const std::filesystem::path& path, const cg::QFlight& q, const Vectors& v) {
  write_file_atomic(path, [&](std::ostream& o) {
    o << "// Generated by tests/cross/make_vectors from bundle manifest " << q.bundle_sha256
      << ": do not edit.\n"
      << "// Expected outputs of the integer reference interpreter (codegen/reference.cpp).\n"
      << "#pragma once\n#include <cstdint>\n\nnamespace jezero::cross::vectors {\n\n";
    o << "inline constexpr int kAgents = " << q.agents.size() << ";\n";
    o << "inline constexpr int kAltitudes = " << kAltitudes.size() << ";\n";
    digest(o, "kFrameDigest", v.frame_digest);
    digest(o, "kOutputDigest", v.output_digest);
    digest(o, "kRequantActDigest", v.requant_act);
    digest(o, "kRescaleLeakyDigest", v.rescale_leaky);
    digest(o, "kTanhDigest", v.tanh);
    digest(o, "kSigmoidDigest", v.sigmoid);
    digest(o, "kRescaleTanhDigest", v.rescale_tanh);
    digest(o, "kRequantDigest", v.requant);
    digest(o, "kDivDigest", v.div);
    o << "// per agent, pair: agent, features, actions\n";
    array(o, "std::int16_t", "kGnc", v.gnc);
    o << "// per agent, pair: status, SHAP (action-major), P(attack) Q15, attack\n";
    array(o, "std::int16_t", "kMonitor", v.monitor);
    array(o, "std::int16_t", "kShapIn", v.shap_in);
    array(o, "std::int16_t", "kShapOut", v.shap_out);
    array(o, "std::int16_t", "kDetectorIn", v.det_in);
    o << "// per input: P(attack) Q15, attack\n";
    array(o, "std::int16_t", "kDetectorOut", v.det_out);
    o << "// altitude (cm), agent\n";
    array(o, "std::int32_t", "kSelect", v.select);
    o << "\n}  // namespace jezero::cross::vectors\n";
  });
}

}  // namespace
}  // namespace jezero::cross

int main(int argc, char** argv) {
  // --perturb: one expected feature off by one LSB, for the test that the
  // target program does report a mismatch (cross_harness_detects_mismatch).
  const bool perturb = argc == 3 && std::string(argv[2]) == "--perturb";
  if (argc != 2 && !perturb) {
    spdlog::error("usage: {} OUT_HEADER [--perturb]", argv[0]);
    return 2;
  }
  using namespace jezero::cross;
  const auto& q = jezero::codegen::testing::tiny().quantised.q;
  Vectors v;
  Fnv out;
  networks(q, v, out);
  v.output_digest = out.h;
  primitives(q, v);
  if (perturb) ++v.gnc[1];
  write_header(argv[1], q, v);
  spdlog::info(
      "cross vectors{}: {} frame pairs and {} SHAP inputs per agent, {} detector inputs, "
      "output digest {:016x} -> {}",
      perturb ? " (perturbed)" : "", kFramePairsPerAgent, kShapInputsPerAgent, kDetectorInputs,
      v.output_digest, argv[1]);
  return 0;
}
