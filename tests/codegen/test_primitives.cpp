// The integer spec's operations: hand-computed values, and target/fixed.hpp
// against the reference interpreter's independent versions, exhaustively
// where the domain is int16 (every rounding tie included).
#include <gtest/gtest.h>

#include <cstdint>

#include "codegen/quantise.hpp"
#include "codegen/reference.hpp"
#include "target/fixed.hpp"

namespace jezero::codegen {
namespace {

namespace t = jezero::target;

TEST(Primitives, RoundHalfUpByHand) {
  EXPECT_EQ(t::rshift_round(3, 1), 2);    // 1.5 -> 2
  EXPECT_EQ(t::rshift_round(-3, 1), -1);  // -1.5 -> -1 (towards +inf)
  EXPECT_EQ(t::rshift_round(5, 2), 1);    // 1.25 -> 1
  EXPECT_EQ(t::rshift_round(6, 2), 2);    // 1.5 -> 2
  EXPECT_EQ(t::rshift_round(-6, 2), -1);  // -1.5 -> -1
  EXPECT_EQ(t::rshift_round(-7, 2), -2);  // -1.75 -> -2
  EXPECT_EQ(t::rshift_round(7, 0), 7);
  for (std::int64_t v : {3LL, -3LL, 5LL, 6LL, -6LL, -7LL, 1LL << 40, -(1LL << 40) - 1})
    for (int s : {0, 1, 2, 7, 15, 31})
      EXPECT_EQ(t::rshift_round(v, s), ref::round_shift(v, s)) << v << " >> " << s;
}

TEST(Primitives, SaturationByHand) {
  EXPECT_EQ(t::sat16(40000), 32767);
  EXPECT_EQ(t::sat16(-40000), -32768);
  EXPECT_EQ(t::sat16(-32768), -32768);
  EXPECT_EQ(t::sat16(1LL << 61), 32767);
  EXPECT_EQ(t::requant(65535 * 2 + 1, 1), 32767);  // 65535.5 -> saturated
  EXPECT_EQ(t::requant(-65537, 1), -32768);
}

TEST(Primitives, TablesEveryInt16) {
  const auto tanh_t = make_table(QAct::Tanh), sig_t = make_table(QAct::Sigmoid);
  EXPECT_EQ(tanh_t[256], 0);      // tanh(0)
  EXPECT_EQ(sig_t[256], 16384);   // sigmoid(0) = 0.5
  EXPECT_EQ(tanh_t[512], 32767);  // tanh(8) saturates at Q15
  EXPECT_EQ(t::table_lookup(tanh_t.data(), 0), 0);
  EXPECT_EQ(t::table_lookup(sig_t.data(), 0), 16384);
  // Halfway between entries 256 and 257 (x = 64 / 4096): the interpolated mean.
  EXPECT_EQ(t::table_lookup(tanh_t.data(), 64), (tanh_t[256] + tanh_t[257] + 1) / 2);
  int ties = 0;
  for (int x = -32768; x <= 32767; ++x) {
    const auto v = static_cast<std::int16_t>(x);
    ASSERT_EQ(t::table_lookup(tanh_t.data(), v), ref::lookup(tanh_t, v)) << "x = " << x;
    ASSERT_EQ(t::table_lookup(sig_t.data(), v), ref::lookup(sig_t, v)) << "x = " << x;
    const int u = x + 32768, s = u >> 7, f = u & 127;
    ties += ((tanh_t[static_cast<std::size_t>(s + 1)] - tanh_t[static_cast<std::size_t>(s)]) * f) %
                128 ==
            64;
  }
  EXPECT_GT(ties, 0);
  // Monotone tables never leave int16 and keep the activation monotone.
  for (std::size_t s = 1; s < tanh_t.size(); ++s) {
    EXPECT_LE(tanh_t[s - 1], tanh_t[s]);
    EXPECT_LE(sig_t[s - 1], sig_t[s]);
  }
}

std::uint64_t g_state = 88172645463325252ULL;
std::uint64_t next() {
  g_state ^= g_state << 13;
  g_state ^= g_state >> 7;
  g_state ^= g_state << 17;
  return g_state;
}

TEST(Primitives, ActivationOnTheAccumulatorByHand) {
  // The bug this rule removes: a pre-activation of -40 at a Q15 output.
  // acc = -40 at Q20 (-40 * 2^20), output Q15 (s = 5): -40 * 167772 / 2^24 =
  // -0.3999996 = -13107.19 -> -13107 at Q15 (the old rule gave -32768 * 0.01 = -328).
  EXPECT_EQ(t::requant_act(t::Act::LeakyRelu, -40LL << 20, 5), -13107);
  EXPECT_EQ(t::requant_act(t::Act::LeakyRelu, 1000, 2), 250);
  EXPECT_EQ(t::requant_act(t::Act::LeakyRelu, 40LL << 20, 5), 32767);  // positive saturates
  // -3 * 0.01 / 2 = -0.015 -> 0; -200 * 0.01 = -1.99999 -> -2; -150 * 167772 / 2^24 =
  // -1.4999991 -> -1 (not a tie: the Q24 slope is just below 0.01).
  EXPECT_EQ(t::requant_act(t::Act::LeakyRelu, -3, 1), 0);
  EXPECT_EQ(t::requant_act(t::Act::LeakyRelu, -200, 0), -2);
  EXPECT_EQ(t::requant_act(t::Act::LeakyRelu, -150, 0), -1);
  // Negative ties only exist in saturation: 167772 = 4 * 41943 (odd), so
  // acc * 167772 is an odd multiple of 2^(s+23) only when |result| >= 41943^2 / 2.
  EXPECT_EQ(t::requant_act(t::Act::LeakyRelu, -(41943LL << 21), 0), -32768);
  EXPECT_EQ(t::requant_act(t::Act::LeakyRelu, 3, 1), 2);  // positive tie 1.5 -> 2
  EXPECT_EQ(t::requant_act(t::Act::Relu, -5000, 3), 0);
  EXPECT_EQ(t::requant_act(t::Act::Relu, 13, 1), 7);    // 6.5 -> 7
  EXPECT_EQ(t::requant_act(t::Act::None, -13, 1), -6);  // -6.5 -> -6
  for (int i = 0; i < 200000; ++i) {
    const std::int64_t acc = static_cast<std::int64_t>(next() % (1ULL << 44)) - (1LL << 43);
    const int sh = static_cast<int>(next() % 39);
    for (auto [a, qa] :
         {std::pair{t::Act::LeakyRelu, QAct::LeakyRelu}, std::pair{t::Act::Relu, QAct::Relu},
          std::pair{t::Act::None, QAct::None}}) {
      const std::int64_t r = qa == QAct::LeakyRelu && acc < 0
                                 ? ref::round_shift(acc * 167772, sh + 24)
                             : qa == QAct::Relu && acc < 0 ? 0
                                                           : ref::round_shift(acc, sh);
      ASSERT_EQ(t::requant_act(a, acc, sh), ref::saturate(r)) << acc << " >> " << sh;
    }
  }
  EXPECT_EQ(t::sat32(1LL << 40), 2147483647);
  EXPECT_EQ(t::sat32(-(1LL << 40)), -2147483647 - 1);
  EXPECT_EQ(t::sat32(-5), -5);
}

TEST(Primitives, RescaleLeakyByHandAndAgainstReference) {
  EXPECT_EQ(t::rescale_leaky(500, 20), 16384);  // both positive: 1
  EXPECT_EQ(t::rescale_leaky(-500, -20), 164);  // both negative: round(167772 / 1024)
  EXPECT_EQ(t::rescale_leaky(7, 7), 16384);     // z == z0 > 0: derivative 1
  EXPECT_EQ(t::rescale_leaky(0, 0), 164);       // z == z0 <= 0: derivative 0.01
  // Crossing: z = 100, z0 = -100: (100 * 2^24 + 100 * 167772) / (200 * 2^10) = 8273.92 -> 8274.
  EXPECT_EQ(t::rescale_leaky(100, -100), 8274);
  EXPECT_EQ(t::rescale_leaky(-100, 100), 8274);
  EXPECT_EQ(t::rescale_leaky(2147483647, -2147483647 - 1), 8274);  // extremes
  for (int i = 0; i < 400000; ++i) {
    const int mag = static_cast<int>(next() % 32);
    const auto z =
        static_cast<std::int32_t>(static_cast<std::int64_t>(next() % (1ULL << 32)) - (1LL << 31)) >>
        mag;
    const auto z0 = i % 3 == 0 ? z + static_cast<std::int32_t>(next() % 5) - 2
                    : i % 3 == 1
                        ? -z
                        : static_cast<std::int32_t>(
                              static_cast<std::int64_t>(next() % (1ULL << 32)) - (1LL << 31)) >>
                              mag;
    ASSERT_EQ(t::rescale_leaky(z, z0), ref::rescale_leaky(z, z0)) << z << " " << z0;
  }
}

TEST(Primitives, RescaleTanhByHandAndAgainstReference) {
  // zf = 20: tiny when |dz| < 2^16. Secant 1 - y y0: y = y0 = 0 -> 16384.
  EXPECT_EQ(t::rescale_tanh(0, 0, 5, 5, 20), 16384);
  EXPECT_EQ(t::rescale_tanh(32767, 32767, 0, 100, 20), 1);  // 16384 - round(32767^2 / 2^16)
  // dz = 2^19 (0.5), dy = 8192 (0.25): r = 0.5 = 8192.
  EXPECT_EQ(t::rescale_tanh(8192, 0, 1 << 19, 0, 20), 8192);
  EXPECT_EQ(t::rescale_tanh(-8192, 0, -(1 << 19), 0, 20), 8192);
  EXPECT_EQ(t::rescale_tanh(8192, 0, -(1 << 19), 0, 20), 0);         // opposite signs
  EXPECT_EQ(t::rescale_tanh(32767, -32768, 1 << 17, 0, 20), 16384);  // > 1 clamped
  for (int i = 0; i < 400000; ++i) {
    const int zf = 5 + static_cast<int>(next() % 24);
    const auto y = static_cast<std::int16_t>(static_cast<int>(next() & 0xFFFF) - 32768);
    const auto y0 = i % 2 ? static_cast<std::int16_t>(static_cast<int>(next() & 0xFFFF) - 32768)
                          : static_cast<std::int16_t>(y + static_cast<int>(next() % 9) - 4);
    const int mag = static_cast<int>(next() % 32);
    const auto z =
        static_cast<std::int32_t>(static_cast<std::int64_t>(next() % (1ULL << 32)) - (1LL << 31)) >>
        mag;
    const auto z0 = i % 4 == 0
                        ? z + static_cast<std::int32_t>(next() % 65) - 32
                        : static_cast<std::int32_t>(
                              static_cast<std::int64_t>(next() % (1ULL << 32)) - (1LL << 31)) >>
                              mag;
    ASSERT_EQ(t::rescale_tanh(y, y0, z, z0, zf), ref::rescale_tanh(y, y0, z, z0, zf))
        << y << " " << y0 << " " << z << " " << z0 << " zf " << zf;
  }
}

TEST(Primitives, DivisionOfFixedLatency) {
  EXPECT_EQ(t::div_q14(100, 3), 33);
  EXPECT_EQ(t::div_q14(16384 * 7, 7), 16384);
  EXPECT_EQ(t::div_q14(16384 * 7 - 1, 7), 16383);
  EXPECT_EQ(t::div_q14(1ULL << 61, 1), 16384);
  EXPECT_EQ(t::div_q14(0, 12345), 0);
  for (int i = 0; i < 200000; ++i) {
    const std::uint64_t den = 1 + next() % (1ULL << (1 + next() % 47));
    const std::uint64_t num = next() % (den << 15);
    ASSERT_EQ(static_cast<std::uint64_t>(t::div_q14(num, den)),
              std::min<std::uint64_t>(num / den, 16384))
        << num << " / " << den;
  }
}

TEST(Primitives, DenseByHand) {
  // y = requant([1 2; 3 4] [10 20]' + [1 -1], 1): (50 + 1) / 2 -> 26 (25.5 up), (110 - 1) / 2 -> 55
  // (54.5 up)
  const std::int16_t x[2] = {10, 20}, w[4] = {1, 2, 3, 4};
  const std::int32_t b[2] = {1, -1};
  std::int16_t y[2];
  t::dense<2, 2, std::int32_t>(x, w, b, 1, t::Act::None, y);
  EXPECT_EQ(y[0], 26);
  EXPECT_EQ(y[1], 55);
}

TEST(Primitives, FracFor) {
  EXPECT_EQ(frac_for(1.0, -16, 24), 14);  // 1.0 * 2^14 = 16384 <= 32767 < 2^15
  EXPECT_EQ(frac_for(0.99, -16, 24), 15);
  EXPECT_EQ(frac_for(0.0, -16, 24), 24);
  EXPECT_EQ(frac_for(1e6, -16, 24), -5);
}

}  // namespace
}  // namespace jezero::codegen
