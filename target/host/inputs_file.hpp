#pragma once
// The activation inputs the WCET harness replays (written by `jezero wcet`,
// read by target/host/harness/timing_main.cpp): a little-endian binary file
//   "JZWCETI1", uint32 count, uint32 frame_bytes, then per record
//   int32 altitude_cm, uint8 kind (0 clean, else eps * 255 of the attack),
//   uint8 agent (the band's, 1..3, for the report), frame_t, frame_prev.
// Header-only and host-side (std::vector, exceptions).
#include <cstdint>
#include <cstring>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace jezero::wcet {

struct InputRecord {
  std::int32_t altitude_cm = 0;
  std::uint8_t eps_255 = 0;  // 0: clean frame pair
  std::uint8_t agent = 0;
  std::vector<std::uint8_t> frame_t, frame_prev;
};

inline constexpr char kInputsMagic[9] = "JZWCETI1";

inline std::string inputs_bytes(const std::vector<InputRecord>& recs, std::uint32_t frame_bytes) {
  std::string out(kInputsMagic, 8);
  auto put32 = [&](std::uint32_t v) {
    for (int i = 0; i < 4; ++i) out.push_back(static_cast<char>((v >> (8 * i)) & 0xFFU));
  };
  put32(static_cast<std::uint32_t>(recs.size()));
  put32(frame_bytes);
  for (const auto& r : recs) {
    if (r.frame_t.size() != frame_bytes || r.frame_prev.size() != frame_bytes)
      throw std::invalid_argument("inputs_bytes: frame size differs from frame_bytes");
    put32(static_cast<std::uint32_t>(r.altitude_cm));
    out.push_back(static_cast<char>(r.eps_255));
    out.push_back(static_cast<char>(r.agent));
    out.append(reinterpret_cast<const char*>(r.frame_t.data()), frame_bytes);
    out.append(reinterpret_cast<const char*>(r.frame_prev.data()), frame_bytes);
  }
  return out;
}

// Throws std::runtime_error naming the file on any inconsistency.
inline std::vector<InputRecord> read_inputs(const std::string& path, std::uint32_t frame_bytes) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw std::runtime_error(path + ": cannot open");
  const std::string bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  auto get32 = [&](std::size_t at) {
    std::uint32_t v = 0;
    for (int i = 0; i < 4; ++i)
      v |= static_cast<std::uint32_t>(
               static_cast<unsigned char>(bytes[at + static_cast<std::size_t>(i)]))
           << (8 * i);
    return v;
  };
  if (bytes.size() < 16 || bytes.compare(0, 8, kInputsMagic) != 0)
    throw std::runtime_error(path + ": not a JZWCETI1 inputs file");
  const std::uint32_t count = get32(8), fb = get32(12);
  if (fb != frame_bytes)
    throw std::runtime_error(path + ": frame_bytes " + std::to_string(fb) + ", the code expects " +
                             std::to_string(frame_bytes));
  const std::size_t rec = 6 + 2 * static_cast<std::size_t>(fb);
  if (bytes.size() != 16 + rec * count) throw std::runtime_error(path + ": truncated");
  std::vector<InputRecord> out(count);
  for (std::uint32_t i = 0; i < count; ++i) {
    const std::size_t at = 16 + rec * i;
    out[i].altitude_cm = static_cast<std::int32_t>(get32(at));
    out[i].eps_255 = static_cast<std::uint8_t>(bytes[at + 4]);
    out[i].agent = static_cast<std::uint8_t>(bytes[at + 5]);
    const auto* p = reinterpret_cast<const std::uint8_t*>(bytes.data() + at + 6);
    out[i].frame_t.assign(p, p + fb);
    out[i].frame_prev.assign(p + fb, p + 2 * fb);
  }
  return out;
}

}  // namespace jezero::wcet
