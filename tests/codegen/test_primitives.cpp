// The integer spec's operations: hand-computed values, and target/fixed.hpp
// against the reference interpreter's independent versions, exhaustively
// where the domain is int16 (every rounding tie included).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <type_traits>
#include <vector>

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
  // The flight code's tables are int32 arrays of the same values (table version 2).
  const std::vector<std::int32_t> tanh32(tanh_t.begin(), tanh_t.end()),
      sig32(sig_t.begin(), sig_t.end());
  EXPECT_EQ(t::table_lookup(tanh32.data(), 0), 0);
  EXPECT_EQ(t::table_lookup(sig32.data(), 0), 16384);
  // Halfway between entries 256 and 257 (x = 64 / 4096): the interpolated mean.
  EXPECT_EQ(t::table_lookup(tanh32.data(), 64), (tanh_t[256] + tanh_t[257] + 1) / 2);
  int ties = 0;
  for (int x = -32768; x <= 32767; ++x) {
    const auto v = static_cast<std::int16_t>(x);
    ASSERT_EQ(t::table_lookup(tanh32.data(), v), ref::lookup(tanh_t, v)) << "x = " << x;
    ASSERT_EQ(t::table_lookup(sig32.data(), v), ref::lookup(sig_t, v)) << "x = " << x;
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

// The ensemble mean: by hand at the ties, then every sum of N int16 values
// for N = 2, 3 and 4 against the reference's.
TEST(Primitives, EnsembleMeanRoundsToNearestTiesAwayFromZero) {
  const std::int32_t sums[] = {3, -3, 1, -1, 5, -5, 0, 2 * -32768, 2 * 32767};
  std::int16_t y[9];
  t::mean_round_all<9, 2>(sums, y);
  const std::int16_t want[] = {2, -2, 1, -1, 3, -3, 0, -32768, 32767};
  for (int i = 0; i < 9; ++i) EXPECT_EQ(y[i], want[i]) << sums[i] << " / 2";
  const std::int32_t thirds[] = {4, 5, -4, -5, 3 * -32768};
  std::int16_t y3[5];
  t::mean_round_all<5, 3>(thirds, y3);
  EXPECT_EQ(y3[0], 1);
  EXPECT_EQ(y3[1], 2);
  EXPECT_EQ(y3[2], -1);
  EXPECT_EQ(y3[3], -2);
  EXPECT_EQ(y3[4], -32768);
  const auto every_sum = [](auto n_tag) {
    constexpr int N = decltype(n_tag)::value;
    for (std::int32_t s = N * -32768; s <= N * 32767; ++s) {
      std::int16_t v = 0;
      t::mean_round_all<1, N>(&s, &v);
      ASSERT_EQ(v, ref::mean_round(s, N)) << s << " / " << N;
    }
  };
  every_sum(std::integral_constant<int, 2>{});
  every_sum(std::integral_constant<int, 3>{});
  every_sum(std::integral_constant<int, 4>{});
  every_sum(std::integral_constant<int, 5>{});
  every_sum(std::integral_constant<int, 7>{});
  // The largest N: the reciprocal is exact up to the largest sum.
  for (const std::int32_t s : {1024 * 32767, 1024 * -32768, 1024 * 32767 - 512, 512, -512, 511}) {
    std::int16_t v = 0;
    t::mean_round_all<1, 1024>(&s, &v);
    EXPECT_EQ(v, ref::mean_round(s, 1024)) << s;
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

// The wide tensor (integer spec, "Wide tensors"): 24 bits in int32, the same
// activation and rounding as int16, saturation at +-2^23; read back by a
// dense layer whose int32 x int16 products take int64.
TEST(Primitives, WideTensorByHand) {
  EXPECT_EQ(t::requant_act24(t::Act::None, 40000LL << 3, 3), 40000);  // past int16, kept
  EXPECT_EQ(t::requant_act24(t::Act::None, 5, 1), 3);                 // 2.5 rounds up
  EXPECT_EQ(t::requant_act24(t::Act::None, -5, 1), -2);               // -2.5 rounds up
  EXPECT_EQ(t::requant_act24(t::Act::LeakyRelu, -40LL << 20, 5), -13107);
  EXPECT_EQ(t::requant_act24(t::Act::None, 1LL << 40, 0), (1 << 23) - 1);
  EXPECT_EQ(t::requant_act24(t::Act::None, -(1LL << 40), 0), -(1 << 23));
  for (std::int64_t acc : {-(1LL << 30), -12345LL, -1LL, 0LL, 1LL, 777LL, 1LL << 35})
    for (int s : {0, 1, 7, 12})
      for (t::Act a : {t::Act::None, t::Act::LeakyRelu, t::Act::Relu}) {
        const std::int64_t wide = t::requant_act24(a, acc, s);
        EXPECT_EQ(t::requant_act(a, acc, s), t::sat16(wide)) << acc << " " << s;
      }
  // [3 -2] [4000000 -8388608]' + 7 = 12000000 + 16777216 + 7 = 28777223 -> round(/ 2^4) = 1798576
  const std::int32_t x[2] = {4000000, -8388608};
  const std::int16_t w[2] = {3, -2};
  const std::int64_t b[1] = {7};
  std::int32_t yw[1];
  t::dense_wide<2, 1, std::int64_t>(x, w, b, 4, t::Act::None, yw);
  EXPECT_EQ(yw[0], 1798576);
  std::int16_t y[1];
  t::dense<2, 1, std::int64_t>(x, w, b, 12, t::Act::None, y);  // 7025.7 -> 7026
  EXPECT_EQ(y[0], 7026);
}

// Naive int64 3x3 conv (zero padding 1, CHW), the definition the fast
// kernels must match.
// The accumulation tests' random numbers: a 64-bit LCG, its top 31 bits.
struct Lcg {
  std::uint64_t state;
  std::int64_t operator()() {
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    return static_cast<std::int64_t>(state >> 33);
  }
};

template <int Cin, int Cout, int H, int W>
std::vector<std::int16_t> conv_naive(const std::int16_t* x, const std::int16_t* w,
                                     const std::int64_t* b, int shift, t::Act act) {
  std::vector<std::int16_t> y(static_cast<std::size_t>(Cout * H * W));
  for (int co = 0; co < Cout; ++co)
    for (int oy = 0; oy < H; ++oy)
      for (int ox = 0; ox < W; ++ox) {
        std::int64_t acc = b[co];
        for (int ci = 0; ci < Cin; ++ci)
          for (int ky = 0; ky < 3; ++ky)
            for (int kx = 0; kx < 3; ++kx) {
              const int iy = oy + ky - 1, ix = ox + kx - 1;
              if (iy < 0 || iy >= H || ix < 0 || ix >= W) continue;
              acc +=
                  std::int64_t{x[(ci * H + iy) * W + ix]} * w[((co * Cin + ci) * 3 + ky) * 3 + kx];
            }
        y[static_cast<std::size_t>((co * H + oy) * W + ox)] = t::requant_act(act, acc, shift);
      }
  return y;
}

TEST(Primitives, ConvByHandWithPadding) {
  // One channel 3x3 of ones, all-ones kernel, bias 0: corners see 4 taps,
  // edges 6, the centre 9.
  const std::int16_t x[9] = {1, 1, 1, 1, 1, 1, 1, 1, 1}, w[9] = {1, 1, 1, 1, 1, 1, 1, 1, 1};
  const std::int32_t b[1] = {0};
  std::int16_t y[9];
  t::conv3x3<1, 1, 3, 3, false, std::int16_t, std::int32_t>(x, w, b, 0, t::Act::None, y);
  const std::int16_t expect[9] = {4, 6, 4, 6, 9, 6, 4, 6, 4};
  for (int i = 0; i < 9; ++i) EXPECT_EQ(y[i], expect[i]) << i;
  // HWC uint8 input, two channels: channel 1 is 2 everywhere, kernel of
  // channel 1 is 1 at the centre only: y = 2 + the 4/6/9 above.
  const std::uint8_t hwc[18] = {1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2};
  const std::int16_t w2[18] = {1, 1, 1, 1, 1, 1, 1, 1, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0};
  t::conv3x3<2, 1, 3, 3, true, std::uint8_t, std::int32_t>(hwc, w2, b, 0, t::Act::None, y);
  for (int i = 0; i < 9; ++i) EXPECT_EQ(y[i], expect[i] + 2) << i;
}

// The three accumulations (int32; int64 per product; int32 blocks added to
// int64) give the naive int64 result whenever the blocks fit int32: extreme
// inputs (-32768 / 32767) and random ones, weights small enough that one
// input channel's nine taps fit int32 (9 * 7000 * 32768 < 2^31), the whole
// sum (8 channels) not.
TEST(Primitives, ConvAccumulationsAgree) {
  constexpr int Cin = 8, Cout = 3, H = 5, W = 16;
  Lcg next{12345ULL};
  std::vector<std::int16_t> x(Cin * H * W), w(Cout * Cin * 9);
  std::vector<std::int64_t> b64(Cout);
  for (int trial = 0; trial < 50; ++trial) {
    for (auto& v : w) v = static_cast<std::int16_t>(next() % 14001 - 7000);
    for (auto& v : x)
      v = trial < 10 ? static_cast<std::int16_t>(next() % 2 ? 32767 : -32768)
                     : static_cast<std::int16_t>(next() % 65536 - 32768);
    if (trial % 5 == 0)  // every weight at the bound, inputs of its sign: the block's maximum
      for (int i = 0; i < Cout * Cin * 9; ++i) w[static_cast<std::size_t>(i)] = 7000;
    for (auto& v : b64) v = next() % 2000001 - 1000000;
    for (const t::Act act : {t::Act::None, t::Act::LeakyRelu, t::Act::Relu}) {
      const int shift = 16;
      const auto expect = conv_naive<Cin, Cout, H, W>(x.data(), w.data(), b64.data(), shift, act);
      std::vector<std::int16_t> y(expect.size());
      t::conv3x3<Cin, Cout, H, W, false, std::int16_t, std::int64_t>(x.data(), w.data(), b64.data(),
                                                                     shift, act, y.data());
      ASSERT_EQ(y, expect) << "int64, trial " << trial;
      t::conv3x3<Cin, Cout, H, W, false, std::int16_t, std::int64_t, 1>(
          x.data(), w.data(), b64.data(), shift, act, y.data());
      ASSERT_EQ(y, expect) << "blocks of 1, trial " << trial;
      t::conv3x3<Cin, Cout, H, W, false, std::int16_t, std::int64_t, 3>(  // 3, 3, 2: a tail
          x.data(), w.data(), b64.data(), shift, act, y.data());
      // Blocks of 3 channels can exceed int32 at these weights: checked only when they fit.
      std::int64_t worst = 0;
      for (int co = 0; co < Cout; ++co)
        for (int c0 = 0; c0 < Cin; c0 += 3) {
          std::int64_t s = 0;
          for (int i = c0 * 9; i < std::min(Cin, c0 + 3) * 9; ++i)
            s += std::abs(w[static_cast<std::size_t>(co * Cin * 9 + i)]) * 32768LL;
          worst = std::max(worst, s);
        }
      if (worst < (1LL << 31)) {
        ASSERT_EQ(y, expect) << "blocks of 3, trial " << trial;
      }
    }
  }
  // Small weights: the whole sum fits int32.
  std::vector<std::int32_t> b32(Cout);
  for (int trial = 0; trial < 20; ++trial) {
    for (auto& v : w) v = static_cast<std::int16_t>(next() % 201 - 100);
    for (auto& v : x) v = static_cast<std::int16_t>(next() % 65536 - 32768);
    for (int co = 0; co < Cout; ++co)
      b32[static_cast<std::size_t>(co)] =
          static_cast<std::int32_t>(b64[static_cast<std::size_t>(co)] = next() % 2000001 - 1000000);
    const auto expect =
        conv_naive<Cin, Cout, H, W>(x.data(), w.data(), b64.data(), 9, t::Act::LeakyRelu);
    std::vector<std::int16_t> y(expect.size());
    t::conv3x3<Cin, Cout, H, W, false, std::int16_t, std::int32_t>(x.data(), w.data(), b32.data(),
                                                                   9, t::Act::LeakyRelu, y.data());
    ASSERT_EQ(y, expect) << "int32, trial " << trial;
  }
}

// The split weights (2^8 sum x (w >> 8) + sum x (w & 255) in int32 blocks)
// give the naive int64 result at full-range weights and inputs, where one
// channel's nine taps already exceed int32: called through conv3x3_plan
// directly, since conv3x3 takes them only on vector targets (kVectorInt32),
// and through conv3x3, whichever path this build's target takes. Blocks of
// 8 channels: 72 taps of |x (w >> 8)| <= 2^22 and of x (w & 255) < 2^23.
TEST(Primitives, ConvSplitWeightsAgree) {
  constexpr int Cin = 8, Cout = 4, H = 6, W = 24;
  Lcg next{424242ULL};
  std::vector<std::int16_t> x(Cin * H * W), w(Cout * Cin * 9);
  std::vector<std::int64_t> b(Cout);
  for (int trial = 0; trial < 40; ++trial) {
    const bool extreme = trial < 8;
    for (auto& v : w)
      v = extreme ? static_cast<std::int16_t>(next() % 2 ? 32767 : -32768)
                  : static_cast<std::int16_t>(next() % 65536 - 32768);
    for (auto& v : x)
      v = extreme ? static_cast<std::int16_t>(next() % 2 ? 32767 : -32768)
                  : static_cast<std::int16_t>(next() % 65536 - 32768);
    if (trial == 0)  // -32768 everywhere: the largest positive products
      std::fill(w.begin(), w.end(), std::int16_t{-32768}),
          std::fill(x.begin(), x.end(), std::int16_t{-32768});
    for (auto& v : b) v = next() % 2000001 - 1000000;
    for (const t::Act act : {t::Act::None, t::Act::LeakyRelu}) {
      const int shift = 30;
      const auto expect = conv_naive<Cin, Cout, H, W>(x.data(), w.data(), b.data(), shift, act);
      std::vector<std::int16_t> y(expect.size());
      t::conv3x3_plan<Cin, Cout, H, W, false, std::int16_t, std::int64_t, 8, true>(
          x.data(), w.data(), b.data(), shift, act, y.data());
      ASSERT_EQ(y, expect) << "split, blocks of 8, trial " << trial;
      t::conv3x3_plan<Cin, Cout, H, W, false, std::int16_t, std::int64_t, 3, true>(  // 3, 3, 2
          x.data(), w.data(), b.data(), shift, act, y.data());
      ASSERT_EQ(y, expect) << "split, blocks of 3, trial " << trial;
      t::conv3x3<Cin, Cout, H, W, false, std::int16_t, std::int64_t, 0, 8>(
          x.data(), w.data(), b.data(), shift, act, y.data());
      ASSERT_EQ(y, expect) << "as generated (vector target: " << t::kVectorInt32 << "), trial "
                           << trial;
    }
  }
}

// One LSTM step from the spec: int64 sums over row-major [4H][I] and
// [4H][H] weights, the reference's rounding and table lookup.
template <int I, int H>
void lstm_naive(const std::vector<std::int16_t>& x, const std::vector<std::int16_t>& w,
                const std::vector<std::int16_t>& r, const std::vector<std::int64_t>& b, int shift,
                const std::vector<std::int16_t>& sig, const std::vector<std::int16_t>& tnh,
                std::vector<std::int16_t>& h, std::vector<std::int16_t>& c) {
  std::vector<std::int64_t> gate(4 * H);
  for (int g = 0; g < 4 * H; ++g) {
    std::int64_t acc = b[static_cast<std::size_t>(g)];
    for (int i = 0; i < I; ++i)
      acc += std::int64_t{x[static_cast<std::size_t>(i)]} * w[static_cast<std::size_t>(g * I + i)];
    for (int j = 0; j < H; ++j)
      acc += std::int64_t{h[static_cast<std::size_t>(j)]} * r[static_cast<std::size_t>(g * H + j)];
    const std::int16_t pre = ref::saturate(ref::round_shift(acc, shift));
    gate[static_cast<std::size_t>(g)] = ref::lookup(g < 3 * H ? sig : tnh, pre);
  }
  for (int j = 0; j < H; ++j) {
    const auto J = static_cast<std::size_t>(j), Hs = static_cast<std::size_t>(H);
    c[J] = ref::saturate(ref::round_shift(gate[2 * Hs + J] * c[J], 15) +
                         ref::round_shift(gate[J] * gate[3 * Hs + J], 18));
    h[J] = ref::saturate(ref::round_shift(gate[Hs + J] * ref::lookup(tnh, c[J]), 15));
  }
}

// The three accumulation plans of lstm_step against the spec, each on
// weights inside the bounds the generator proves for it (codegen/quantise.cpp
// lstm_plan), full-range inputs and state, and three steps of recurrence.
TEST(Primitives, LstmPlansAgree) {
  constexpr int I = 16, H = 8, G = 4 * H;
  const auto sig = make_table(QAct::Sigmoid), tnh = make_table(QAct::Tanh);
  const std::vector<std::int32_t> sig32(sig.begin(), sig.end()), tnh32(tnh.begin(), tnh.end());
  Lcg next{777ULL};
  const auto draw = [&](int lim) { return static_cast<std::int16_t>(next() % (2 * lim) - lim); };
  for (const t::LstmPlan plan : {t::LstmPlan::Int32, t::LstmPlan::Split32, t::LstmPlan::Int64}) {
    // Int32: |acc| < 2^30 with x, h up to 2^15; Split32: R h and the bias
    // within int32, W x full range; Int64: everything full range.
    const int w_lim = plan == t::LstmPlan::Int32 ? 1024 : 32768;
    const int r_lim = plan == t::LstmPlan::Int64 ? 32768 : 1024;
    // Shifts that put typical pre-activations inside the tables' [-8, 8).
    const int shift = plan == t::LstmPlan::Int32 ? 16 : plan == t::LstmPlan::Split32 ? 20 : 24;
    const std::int64_t b_lim = plan == t::LstmPlan::Int64 ? (std::int64_t{1} << 36) : (1 << 24);
    for (int trial = 0; trial < 30; ++trial) {
      std::vector<std::int16_t> w(G * I), r(G * H), h(H), c(H);
      std::vector<std::int64_t> b(G);
      for (auto& v : w)
        v = trial < 3 ? static_cast<std::int16_t>(next() % 2 ? w_lim - 1 : -w_lim) : draw(w_lim);
      for (auto& v : r) v = draw(r_lim);
      for (auto& v : b)
        v = static_cast<std::int64_t>(next() % static_cast<std::uint64_t>(2 * b_lim)) - b_lim;
      for (auto& v : h) v = draw(32768);
      for (auto& v : c) v = draw(32768);
      std::vector<std::int16_t> wt(w.size()), rt(r.size());
      for (int g = 0; g < G; ++g) {
        for (int i = 0; i < I; ++i)
          wt[static_cast<std::size_t>(i * G + g)] = w[static_cast<std::size_t>(g * I + i)];
        for (int j = 0; j < H; ++j)
          rt[static_cast<std::size_t>(j * G + g)] = r[static_cast<std::size_t>(g * H + j)];
      }
      std::vector<std::int16_t> h_ref = h, c_ref = c, h_t = h, c_t = c, gates(G);
      for (int step = 0; step < 3; ++step) {
        std::vector<std::int16_t> x(I);
        for (auto& v : x)
          v = trial < 3 ? static_cast<std::int16_t>(next() % 2 ? 32767 : -32768) : draw(32768);
        lstm_naive<I, H>(x, w, r, b, shift, sig, tnh, h_ref, c_ref);
        if (plan == t::LstmPlan::Int64) {
          t::lstm_step<I, H, t::LstmPlan::Int64>(x.data(), wt.data(), rt.data(), b.data(), shift,
                                                 sig32.data(), tnh32.data(), h_t.data(), c_t.data(),
                                                 gates.data());
        } else {
          const std::vector<std::int32_t> b32(b.begin(), b.end());
          if (plan == t::LstmPlan::Int32)
            t::lstm_step<I, H, t::LstmPlan::Int32>(x.data(), wt.data(), rt.data(), b32.data(),
                                                   shift, sig32.data(), tnh32.data(), h_t.data(),
                                                   c_t.data(), gates.data());
          else
            t::lstm_step<I, H, t::LstmPlan::Split32>(x.data(), wt.data(), rt.data(), b32.data(),
                                                     shift, sig32.data(), tnh32.data(), h_t.data(),
                                                     c_t.data(), gates.data());
        }
        ASSERT_EQ(h_t, h_ref) << "plan " << static_cast<int>(plan) << ", trial " << trial
                              << ", step " << step;
        ASSERT_EQ(c_t, c_ref) << "plan " << static_cast<int>(plan) << ", trial " << trial;
      }
    }
  }
}

TEST(Primitives, DenseAndBackpropAccumulationsAgree) {
  constexpr int In = 70, Out = 5, A = 3;  // 70 = 4 blocks of 16 + a tail of 6
  Lcg next{777ULL};
  std::vector<std::int16_t> x(In), w(Out * In), g(A * Out);
  std::vector<std::int64_t> b(Out);
  for (int trial = 0; trial < 200; ++trial) {
    // |w| <= 4095: 16 products of at most 4095 * 32768 fit int32 (full
    // range for the split weights, every tenth trial).
    const bool full = trial % 10 == 9;
    for (auto& v : w)
      v = full ? static_cast<std::int16_t>(next() % 65536 - 32768)
               : static_cast<std::int16_t>(next() % 8191 - 4095);
    for (auto& v : x)
      v = trial < 20 ? static_cast<std::int16_t>(next() % 2 ? 32767 : -32768)
                     : static_cast<std::int16_t>(next() % 65536 - 32768);
    for (auto& v : g) v = static_cast<std::int16_t>(next() % 65536 - 32768);
    for (auto& v : b) v = next() % 2000001 - 1000000;
    std::int16_t expect[Out], y[Out];
    std::int32_t zexpect[Out], z[Out];
    for (int o = 0; o < Out; ++o) {
      std::int64_t acc = b[static_cast<std::size_t>(o)];
      for (int i = 0; i < In; ++i)
        acc +=
            std::int64_t{x[static_cast<std::size_t>(i)]} * w[static_cast<std::size_t>(o * In + i)];
      expect[o] = t::requant_act(t::Act::LeakyRelu, acc, 18);
      zexpect[o] = t::sat32(t::rshift_round(acc, 20));
    }
    t::dense<In, Out, std::int64_t>(x.data(), w.data(), b.data(), 18, t::Act::LeakyRelu, y);
    for (int o = 0; o < Out; ++o) ASSERT_EQ(y[o], expect[o]) << trial;
    if (!full) {
      t::dense<In, Out, std::int64_t, 16>(x.data(), w.data(), b.data(), 18, t::Act::LeakyRelu, y);
      for (int o = 0; o < Out; ++o) ASSERT_EQ(y[o], expect[o]) << trial;
    }
    // Split weights, blocks of 64 + a tail of 6 (64 * 32768 * 255 < 2^31).
    t::dense<In, Out, std::int64_t, 64, true>(x.data(), w.data(), b.data(), 18, t::Act::LeakyRelu,
                                              y);
    for (int o = 0; o < Out; ++o) ASSERT_EQ(y[o], expect[o]) << trial;
    if (full) continue;  // the plain blocks below need |w| <= 4095
    t::dense_trace<In, Out, std::int64_t, 16>(x.data(), w.data(), b.data(), 18, t::Act::LeakyRelu,
                                              20, y, z);
    for (int o = 0; o < Out; ++o) {
      ASSERT_EQ(y[o], expect[o]) << trial;
      ASSERT_EQ(z[o], zexpect[o]) << trial;
    }
    // M = G W: G [A][Out], W [Out][In]; blocks of 2 rows (2 * 32768 * 4095 < 2^31).
    std::int16_t mexpect[A * In], m[A * In];
    for (int a = 0; a < A; ++a)
      for (int i = 0; i < In; ++i) {
        std::int64_t acc = 0;
        for (int k = 0; k < Out; ++k)
          acc += std::int64_t{g[static_cast<std::size_t>(a * Out + k)]} *
                 w[static_cast<std::size_t>(k * In + i)];
        mexpect[a * In + i] = t::requant(acc, 11);
      }
    t::backprop_dense<A, Out, In, std::int64_t>(g.data(), w.data(), 11, m);
    for (int i = 0; i < A * In; ++i) ASSERT_EQ(m[i], mexpect[i]) << trial;
    t::backprop_dense<A, Out, In, std::int64_t, 2>(g.data(), w.data(), 11, m);
    for (int i = 0; i < A * In; ++i) ASSERT_EQ(m[i], mexpect[i]) << trial;
  }
}

TEST(Primitives, FracFor) {
  EXPECT_EQ(frac_for(1.0, -16, 24), 14);  // 1.0 * 2^14 = 16384 <= 32767 < 2^15
  EXPECT_EQ(frac_for(0.99, -16, 24), 15);
  EXPECT_EQ(frac_for(0.0, -16, 24), 24);
  EXPECT_EQ(frac_for(1e6, -16, 24), -5);
}

}  // namespace
}  // namespace jezero::codegen
