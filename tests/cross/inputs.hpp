#pragma once
// The inputs of the cross-target bit-exactness test, generated the same way
// on the host (tests/cross/make_vectors.cpp, which computes the expected
// outputs with the integer reference interpreter) and on the target
// (tests/cross/bitexact_main.cpp): frames from a seed, so the target does not
// carry megabytes of frame pairs, and the primitive sweeps' cases. Integer
// code only, no library beyond <cstdint>, so it means the same on every
// target; the target checks the frames' digest against the host's first.
#include <cstdint>

namespace jezero::cross {

// Sizes of the test (the host checks 10 000 per network in tests/codegen;
// these keep a QEMU run at -O0 within seconds).
inline constexpr int kFramePairsPerAgent = 200;
inline constexpr int kShapInputsPerAgent = 200;
inline constexpr int kDetectorInputs = 400;
inline constexpr std::uint64_t kFrameSeed = 0x9E3779B97F4A7C15ULL;

// xorshift64.
struct Rng {
  std::uint64_t s;
  std::uint64_t next() {
    s ^= s << 13;
    s ^= s >> 7;
    s ^= s << 17;
    return s;
  }
};

// FNV-1a 64 over the little-endian bytes of each value, so the digest does
// not depend on the target's byte order.
struct Fnv {
  std::uint64_t h = 14695981039346656037ULL;
  void byte(std::uint8_t b) {
    h ^= b;
    h *= 1099511628211ULL;
  }
  void u64(std::uint64_t v, int bytes) {
    for (int i = 0; i < bytes; ++i) byte(static_cast<std::uint8_t>((v >> (8 * i)) & 0xFFu));
  }
  void i16(std::int16_t v) { u64(static_cast<std::uint64_t>(static_cast<std::uint16_t>(v)), 2); }
  void i32(std::int32_t v) { u64(static_cast<std::uint64_t>(static_cast<std::uint32_t>(v)), 4); }
  void i64(std::int64_t v) { u64(static_cast<std::uint64_t>(v), 8); }
};

// Frame kinds (cycling with the pair index): 0 random bytes, 1 all 0, 2 all
// 255 (the saturating extremes), 3 a 0/255 checkerboard of pixels, 4 bright
// speckle (random bytes pushed to 255 or halved), 5 a horizontal ramp.
inline constexpr int kFrameKinds = 6;

inline void make_frame(Rng& r, int kind, std::uint8_t* f, int bytes) {
  for (int i = 0; i < bytes; ++i) {
    const auto rnd = static_cast<std::uint8_t>(r.next() & 255u);
    std::uint8_t v = rnd;
    if (kind == 1) v = 0;
    if (kind == 2) v = 255;
    if (kind == 3) v = ((i / 3) % 2) != 0 ? 255 : 0;
    if (kind == 4) v = static_cast<std::uint8_t>(rnd > 127 ? 255 : rnd / 2);
    if (kind == 5) v = static_cast<std::uint8_t>(((i / 3) % 24) * 11);
    f[i] = v;
  }
}

// The two frames of pair n (agent-independent sequence, one Rng per agent).
inline void make_pair(Rng& r, int n, std::uint8_t* frame_t, std::uint8_t* frame_prev, int bytes) {
  make_frame(r, n % kFrameKinds, frame_t, bytes);
  make_frame(r, (n / kFrameKinds) % kFrameKinds, frame_prev, bytes);
}

// Requantisation cases: for every shift s in 0..40, accumulators exactly on
// a rounding tie (k 2^s + 2^(s-1)), one LSB either side, both signs, and
// magnitudes from 1 to past the int16 range and near 2^46, so 64-bit
// arithmetic on the 32-bit targets is exercised too.
inline constexpr int kRequantShifts = 41;
inline constexpr int kRequantMagnitudes = 8;
inline constexpr int kRequantCases = kRequantShifts * kRequantMagnitudes * 2 * 3;

struct RequantCase {
  std::int64_t acc;
  int shift;
};

inline RequantCase requant_case(int index) {
  const int delta = index % 3 - 1;
  const int sign = (index / 3) % 2 != 0 ? -1 : 1;
  const int m = (index / 6) % kRequantMagnitudes;
  const int s = index / (6 * kRequantMagnitudes);
  constexpr std::int64_t kMagnitudes[kRequantMagnitudes] = {0,     1,     7,     16383,
                                                            32767, 32768, 40000, 1000003};
  const std::int64_t half = (std::int64_t{1} << s) >> 1;
  const std::int64_t base = kMagnitudes[m] * (std::int64_t{1} << s) + half;
  return {sign * base + delta, s};
}

// DeepLIFT rescale cases: wide pre-activations z, z0 over a grid of signs,
// zero, small and int32-limit magnitudes, tanh outputs y, y0 over a few
// pairs, and wide formats zf around the tiny-|z - z0| threshold's range.
inline constexpr int kRescaleValues = 13;
inline constexpr std::int32_t kRescaleGrid[kRescaleValues] = {
    0, 1, -1, 2, -3, 127, -128, 1000, -4097, 65536, -1048577, 2147483647, -2147483647 - 1};
inline constexpr int kRescaleFormats = 4;
inline constexpr int kRescaleFormat[kRescaleFormats] = {5, 12, 20, 27};
inline constexpr int kRescaleOutputs = 4;
inline constexpr std::int16_t kRescaleY[kRescaleOutputs][2] = {
    {0, 0}, {32767, 32767}, {8192, -8192}, {-32768, 1000}};
inline constexpr int kRescaleCases =
    kRescaleValues * kRescaleValues * kRescaleFormats * kRescaleOutputs;
struct RescaleCase {
  std::int32_t z, z0;
  std::int16_t y, y0;
  int zf;
};
inline RescaleCase rescale_case(int index) {
  const int iy = index % kRescaleOutputs;
  const int f = (index / kRescaleOutputs) % kRescaleFormats;
  const int i0 = (index / (kRescaleOutputs * kRescaleFormats)) % kRescaleValues;
  const int i1 = index / (kRescaleOutputs * kRescaleFormats * kRescaleValues);
  return {kRescaleGrid[i1], kRescaleGrid[i0], kRescaleY[iy][0], kRescaleY[iy][1],
          kRescaleFormat[f]};
}
// The fixed-latency division's operands for a case: num < 2^59, 1 <= den < 2^32.
inline std::uint64_t div_num(const RescaleCase& c) {
  return static_cast<std::uint64_t>(static_cast<std::uint32_t>(c.z)) << c.zf;
}
inline std::uint64_t div_den(const RescaleCase& c) {
  return static_cast<std::uint64_t>(static_cast<std::uint32_t>(c.z0)) | 1u;
}
// The activation on the accumulator takes shifts up to 38.
inline int act_shift(const RequantCase& c) { return c.shift < 38 ? c.shift : 38; }
}  // namespace jezero::cross
