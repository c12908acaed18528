// The generated flight code (golden files of the tiny fixture) on a target,
// against the host's integer reference interpreter: every output compared
// with the expected values make_vectors embedded, the first mismatch of
// each section printed with its index and input, and an FNV-1a 64 digest
// over every output compared with the host's. Then the primitives of
// target/fixed.hpp over whole int16 domains and 64-bit tie cases, by
// digest. Prints "PASS" or "FAIL" last. Freestanding apart from
// platform_write: no printf, heap or libm, so it runs on bare metal.
#include <cstdint>

#include "cross_vectors.hpp"
#include "jezero_flight.hpp"
#include "jezero_internal.hpp"
#include "target/fixed.hpp"
#include "tests/cross/inputs.hpp"
#include "tests/cross/platform.hpp"

namespace jezero::cross {
namespace {

namespace gen = jezero::generated;
namespace vec = jezero::cross::vectors;
namespace tgt = jezero::target;

constexpr int kGncRow = 1 + gen::kFeatures + gen::kActions;
constexpr int kShapN = gen::kActions * gen::kFeatures;
constexpr int kMonitorRow = 1 + kShapN + 2;
static_assert(vec::kAgents == gen::kAgents, "vectors are for another bundle");
static_assert(sizeof(vec::kGnc) / sizeof(vec::kGnc[0]) ==
                  static_cast<unsigned>(gen::kAgents * kFramePairsPerAgent * kGncRow),
              "vectors and inputs.hpp disagree: rebuild the vectors");

// One line of output, built in place (no printf on bare metal).
class Text {
 public:
  Text& s(const char* t) {
    while (*t != '\0') put(*t++);
    return *this;
  }
  Text& d(std::int64_t v) {
    char tmp[24];
    int n = 0;
    std::uint64_t u = v < 0 ? 0 - static_cast<std::uint64_t>(v) : static_cast<std::uint64_t>(v);
    do {
      tmp[n++] = static_cast<char>('0' + static_cast<int>(u % 10));
      u /= 10;
    } while (u != 0);
    if (v < 0) put('-');
    while (n > 0) put(tmp[--n]);
    return *this;
  }
  Text& x(std::uint64_t v) {
    for (int i = 15; i >= 0; --i) put("0123456789abcdef"[(v >> (4 * i)) & 15u]);
    return *this;
  }
  template <class T>
  Text& list(const T* v, int n) {
    for (int i = 0; i < n; ++i) s(i != 0 ? " " : "").d(v[i]);
    return *this;
  }
  void end() {
    put('\n');
    flush();
  }

 private:
  void put(char c) {
    if (len_ + 2 > static_cast<int>(sizeof buf_)) flush();
    buf_[len_++] = c;
  }
  void flush() {
    buf_[len_] = '\0';
    platform_write(buf_);
    len_ = 0;
  }
  char buf_[512] = {};
  int len_ = 0;
};

template <class T>
bool same(const T* got, const std::int16_t* want, int n) {
  for (int i = 0; i < n; ++i)
    if (static_cast<std::int64_t>(got[i]) != want[i]) return false;
  return true;
}

// Per section: count mismatches and print the first one.
struct Section {
  const char* name;
  int checked = 0, failed = 0;
  bool first() { return failed++ == 0; }
  bool report() const {
    Text()
        .s(failed == 0 ? "ok   " : "FAIL ")
        .s(name)
        .s(": ")
        .d(checked)
        .s(" checked, ")
        .d(failed)
        .s(" mismatched")
        .end();
    return failed == 0;
  }
};

std::uint8_t g_frame_t[gen::kFrameBytes], g_frame_prev[gen::kFrameBytes];

bool gnc_and_monitor(Fnv& out) {
  Section gnc{"gnc_step"}, mon{"monitor_step"};
  const std::int32_t altitude[3] = {150000, 10000, 500};  // cm, one per band
  std::int16_t f[gen::kFeatures], a[gen::kActions], s[kShapN];
  Fnv frames;
  for (int k = 0; k < gen::kAgents; ++k) {
    Rng r{kFrameSeed + static_cast<std::uint64_t>(k)};
    for (int n = 0; n < kFramePairsPerAgent; ++n) {
      make_pair(r, n, g_frame_t, g_frame_prev, gen::kFrameBytes);
      for (std::uint8_t b : g_frame_t) frames.byte(b);
      for (std::uint8_t b : g_frame_prev) frames.byte(b);
      const std::int32_t agent = gen::gnc_step(g_frame_t, g_frame_prev, altitude[k], f, a);
      const std::int16_t* want = vec::kGnc + (k * kFramePairsPerAgent + n) * kGncRow;
      out.i32(agent);
      for (std::int16_t v : f) out.i16(v);
      for (std::int16_t v : a) out.i16(v);
      ++gnc.checked;
      if ((agent != want[0] || !same(f, want + 1, gen::kFeatures) ||
           !same(a, want + 1 + gen::kFeatures, gen::kActions)) &&
          gnc.first()) {
        Text()
            .s("gnc_step mismatch: agent band ")
            .d(k + 1)
            .s(" pair ")
            .d(n)
            .s(" (frame kinds ")
            .d(n % kFrameKinds)
            .s(", ")
            .d((n / kFrameKinds) % kFrameKinds)
            .s(", seed ")
            .x(kFrameSeed + static_cast<std::uint64_t>(k))
            .s(")")
            .end();
        Text()
            .s("  got  ")
            .d(agent)
            .s(" | ")
            .list(f, gen::kFeatures)
            .s(" | ")
            .list(a, gen::kActions)
            .end();
        Text()
            .s("  want ")
            .d(want[0])
            .s(" | ")
            .list(want + 1, gen::kFeatures)
            .s(" | ")
            .list(want + 1 + gen::kFeatures, gen::kActions)
            .end();
      }
      std::int16_t p = 0;
      bool attack = false;
      const std::int32_t status = gen::monitor_step(agent, f, nullptr, s, &p, &attack);
      const std::int16_t* wm = vec::kMonitor + (k * kFramePairsPerAgent + n) * kMonitorRow;
      out.i32(status);
      for (std::int16_t v : s) out.i16(v);
      out.i16(p);
      out.byte(attack ? 1 : 0);
      ++mon.checked;
      if ((status != wm[0] || !same(s, wm + 1, kShapN) || p != wm[1 + kShapN] ||
           (attack ? 1 : 0) != wm[2 + kShapN]) &&
          mon.first()) {
        Text()
            .s("monitor_step mismatch: agent ")
            .d(agent)
            .s(" pair ")
            .d(n)
            .s(" features ")
            .list(f, gen::kFeatures)
            .end();
        Text()
            .s("  got  ")
            .d(status)
            .s(" | ")
            .list(s, kShapN)
            .s(" | ")
            .d(p)
            .s(" ")
            .d(attack ? 1 : 0)
            .end();
        Text()
            .s("  want ")
            .d(wm[0])
            .s(" | ")
            .list(wm + 1, kShapN)
            .s(" | ")
            .d(wm[1 + kShapN])
            .s(" ")
            .d(wm[2 + kShapN])
            .end();
      }
    }
  }
  Section fr{"frames (inputs.hpp on this target)"};
  fr.checked = 1;
  if (frames.h != vec::kFrameDigest && fr.first())
    Text().s("frame digest ").x(frames.h).s(", host ").x(vec::kFrameDigest).end();
  const bool ok_fr = fr.report();
  const bool ok_gnc = gnc.report();
  return mon.report() && ok_gnc && ok_fr;
}

bool shap(Fnv& out) {
  Section sec{"shap_step"};
  std::int16_t s[kShapN];
  for (int k = 0; k < gen::kAgents; ++k) {
    for (int n = 0; n < kShapInputsPerAgent; ++n) {
      const int row = k * kShapInputsPerAgent + n;
      const std::int16_t* x = vec::kShapIn + row * gen::kFeatures;
      const std::int32_t status = gen::shap_step(k + 1, x, s);
      out.i32(status);
      for (std::int16_t v : s) out.i16(v);
      ++sec.checked;
      if ((status != 0 || !same(s, vec::kShapOut + row * kShapN, kShapN)) && sec.first()) {
        Text()
            .s("shap_step mismatch: agent ")
            .d(k + 1)
            .s(" input ")
            .d(n)
            .s(" (kind ")
            .d(n % 5)
            .s(") features ")
            .list(x, gen::kFeatures)
            .end();
        Text().s("  got  ").d(status).s(" | ").list(s, kShapN).end();
        Text().s("  want 0 | ").list(vec::kShapOut + row * kShapN, kShapN).end();
      }
    }
  }
  return sec.report();
}

bool detector(Fnv& out) {
  Section sec{"detector_step"};
  for (int n = 0; n < kDetectorInputs; ++n) {
    const std::int16_t* s = vec::kDetectorIn + n * kShapN;
    // Every agent's detector (one shared, or each its own) sees every kind.
    // The input before as the step before (read when kDetectorReadsChange).
    const std::int16_t* before = n > 0 ? s - kShapN : nullptr;
    const std::int16_t p = gen::detector_step(1 + n % gen::kAgents, s, before);
    out.i16(p);
    ++sec.checked;
    const bool attack = p > gen::kAttackThresholdQ15[n % gen::kAgents];
    if ((p != vec::kDetectorOut[2 * n] || (attack ? 1 : 0) != vec::kDetectorOut[2 * n + 1]) &&
        sec.first()) {
      Text()
          .s("detector_step mismatch: input ")
          .d(n)
          .s(" agent ")
          .d(1 + n % gen::kAgents)
          .s(" (kind ")
          .d(n % 4)
          .s(") shap ")
          .list(s, kShapN)
          .end();
      Text().s("  got ").d(p).s(", want ").d(vec::kDetectorOut[2 * n]).end();
    }
  }
  return sec.report();
}

bool agent_switch(Fnv& out) {
  Section sec{"select_agent and bad agent"};
  for (int i = 0; i < vec::kAltitudes; ++i) {
    const std::int32_t agent = gen::select_agent(vec::kSelect[2 * i]);
    out.i32(agent);
    ++sec.checked;
    if (agent != vec::kSelect[2 * i + 1] && sec.first())
      Text()
          .s("select_agent(")
          .d(vec::kSelect[2 * i])
          .s(") = ")
          .d(agent)
          .s(", want ")
          .d(vec::kSelect[2 * i + 1])
          .end();
  }
  std::int16_t s[kShapN], p = 1;
  bool attack = true;
  const std::int16_t f[gen::kFeatures] = {};
  ++sec.checked;
  if ((gen::monitor_step(0, f, nullptr, s, &p, &attack) != gen::kErrBadAgent || p != 0 || attack ||
       s[0] != 0) &&
      sec.first())
    Text().s("monitor_step(agent 0) did not return kErrBadAgent with zeroed outputs").end();
  return sec.report();
}

// The primitives by digest: whole int16 domains, the tie cases of
// inputs.hpp. A mismatch names the primitive; the host build shows values.
bool primitives() {
  Fnv act, leaky, tanh, sigmoid, tanh_rescale, requant, div;
  for (std::int32_t i = -32768; i <= 32767; ++i) {
    const auto v = static_cast<std::int16_t>(i);
    tanh.i16(tgt::table_lookup(gen::kTanhTable, v));
    sigmoid.i16(tgt::table_lookup(gen::kSigmoidTable, v));
  }
  for (int i = 0; i < kRequantCases; ++i) {
    const RequantCase c = requant_case(i);
    requant.i16(tgt::requant(c.acc, c.shift));
    act.i16(tgt::requant_act(tgt::Act::LeakyRelu, c.acc, act_shift(c)));
    act.i16(tgt::requant_act(tgt::Act::Relu, c.acc, act_shift(c)));
  }
  for (int i = 0; i < kRescaleCases; ++i) {
    const RescaleCase c = rescale_case(i);
    leaky.i16(tgt::rescale_leaky(c.z, c.z0));
    tanh_rescale.i16(tgt::rescale_tanh(c.y, c.y0, c.z, c.z0, c.zf));
    div.i16(tgt::div_q14(div_num(c), div_den(c)));
  }
  struct Row {
    const char* name;
    std::uint64_t got, want;
  };
  const Row rows[] = {{"requant_act ties, shifts 0..38", act.h, vec::kRequantActDigest},
                      {"rescale_leaky grid", leaky.h, vec::kRescaleLeakyDigest},
                      {"tanh table (all int16)", tanh.h, vec::kTanhDigest},
                      {"sigmoid table (all int16)", sigmoid.h, vec::kSigmoidDigest},
                      {"rescale_tanh grid", tanh_rescale.h, vec::kRescaleTanhDigest},
                      {"requant ties, shifts 0..40", requant.h, vec::kRequantDigest},
                      {"div_q14 grid", div.h, vec::kDivDigest}};
  bool ok = true;
  for (const Row& r : rows) {
    const bool match = r.got == r.want;
    ok = ok && match;
    Text().s(match ? "ok   " : "FAIL ").s(r.name).s(": digest ").x(r.got).end();
    if (!match) Text().s("     host digest ").x(r.want).end();
  }
  return ok;
}

}  // namespace

int run_bitexact() {
  Text().s("jezero cross bit-exactness: golden tiny-random code vs the host reference").end();
  Fnv out;
  bool ok = gnc_and_monitor(out);
  ok = shap(out) && ok;
  ok = detector(out) && ok;
  ok = agent_switch(out) && ok;
  const bool digest_ok = out.h == vec::kOutputDigest;
  Text()
      .s(digest_ok ? "ok   " : "FAIL ")
      .s("output digest ")
      .x(out.h)
      .s(", host ")
      .x(vec::kOutputDigest)
      .end();
  ok = primitives() && digest_ok && ok;
  Text().s(ok ? "PASS" : "FAIL").end();
  return ok ? 0 : 1;
}

}  // namespace jezero::cross
