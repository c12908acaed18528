#include "codegen/codegen.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <iterator>

#include "common/atomic_file.hpp"
#include "common/sha256.hpp"
#include "nn/rng.hpp"

namespace jezero::codegen {

Generated generate(const nn::Bundle& b, const std::vector<FramePair>& calibration,
                   const std::string& calibration_note, const QuantiseOptions& opt) {
  Generated g;
  g.quantised = quantise(b, calibration, opt);
  g.emitted = emit(g.quantised.q);
  g.errors = measure_errors(g.quantised, calibration, opt.shap_frames);
  g.emitted.files["report.md"] =
      report_markdown(g.quantised, g.emitted, g.errors, calibration_note, calibration.size());
  return g;
}

Generated generate(const std::filesystem::path& bundle_dir,
                   const std::vector<FramePair>& calibration, const std::string& calibration_note,
                   const QuantiseOptions& opt) {
  nn::Bundle b = nn::read_bundle(bundle_dir);
  b.file_sha256[nn::kManifestFile] = sha256_file_hex(bundle_dir / nn::kManifestFile);
  return generate(b, calibration, calibration_note, opt);
}

void write_generated(const Generated& g, const std::filesystem::path& out) {
  std::filesystem::create_directories(out);
  for (const auto& [name, text] : g.emitted.files) write_file_atomic(out / name, text);
}

std::vector<std::string> diff_generated(const Generated& g, const std::filesystem::path& dir) {
  std::vector<std::string> out;
  for (const auto& [name, text] : g.emitted.files) {
    const std::filesystem::path p = dir / name;
    std::ifstream in(p, std::ios::binary);
    if (!in) {
      out.push_back(name + ": missing from " + dir.string());
      continue;
    }
    const std::string have{std::istreambuf_iterator<char>(in), {}};
    if (have == text) continue;
    std::size_t line = 1, i = 0;
    while (i < have.size() && i < text.size() && have[i] == text[i]) line += have[i++] == '\n';
    out.push_back(name + ": differs from line " + std::to_string(line) + " (" +
                  std::to_string(have.size()) + " bytes committed, " + std::to_string(text.size()) +
                  " regenerated)");
  }
  if (std::filesystem::is_directory(dir))
    for (const auto& e : std::filesystem::directory_iterator(dir))
      if (e.is_regular_file() && !g.emitted.files.count(e.path().filename().string()))
        out.push_back(e.path().filename().string() + ": in " + dir.string() + " but not generated");
  std::sort(out.begin(), out.end());
  return out;
}

std::vector<FramePair> synthetic_frames(int px, int count, std::uint64_t seed) {
  nn::Rng rng(seed);
  const std::size_t n = static_cast<std::size_t>(px * px * 3);
  auto frame = [&](const std::array<double, 9>& p) {
    std::vector<std::uint8_t> f(n);
    for (int y = 0; y < px; ++y)
      for (int x = 0; x < px; ++x)
        for (int c = 0; c < 3; ++c) {
          const double v = p[static_cast<std::size_t>(c)] +
                           p[3] * std::sin(p[4] * x + p[5] * y + c) * p[6] +
                           p[7] * (rng.uniform() - 0.5);
          const double clipped = std::clamp(v * 255.0 * p[8], 0.0, 255.0);
          f[static_cast<std::size_t>((y * px + x) * 3 + c)] = static_cast<std::uint8_t>(clipped);
        }
    return f;
  };
  std::vector<FramePair> out;
  for (int i = 0; i < count; ++i) {
    std::array<double, 9> p{};
    for (double& v : p) v = rng.uniform();
    p[0] = 0.3 + 0.5 * p[0];  // orange-ish: more red than blue
    p[2] *= 0.5;
    p[4] *= 1.5;
    p[5] *= 1.5;
    p[8] = i % 7 == 0 ? 1.6 : 1.0;  // some frames bright enough to clip at 255
    FramePair fp;
    fp.prev = frame(p);
    p[5] += 0.05;  // the scene moves a little between frames
    fp.t = frame(p);
    out.push_back(std::move(fp));
  }
  return out;
}

std::vector<FramePair> with_sign_noise(const std::vector<FramePair>& clean, std::uint64_t seed) {
  static constexpr int kEps[] = {1, 5, 10, 15, 20};
  nn::Rng rng(seed);
  std::vector<FramePair> out = clean;
  for (std::size_t i = 0; i < clean.size(); ++i) {
    FramePair a = clean[i];
    const int eps = kEps[i % 5];
    a.eps = eps;
    for (auto* f : {&a.t, &a.prev})
      for (auto& v : *f) {
        const int s = (rng.next() & 1) ? eps : -eps;
        v = static_cast<std::uint8_t>(std::clamp(static_cast<int>(v) + s, 0, 255));
      }
    out.push_back(std::move(a));
  }
  return out;
}

Calibration with_attack_standin(std::vector<FramePair> clean, const std::string& source,
                                std::uint64_t seed) {
  Calibration c;
  c.frames = with_sign_noise(clean, seed);
  c.note = source + "; " + std::to_string(clean.size()) + " clean + " +
           std::to_string(c.frames.size() - clean.size()) +
           " attacked by the stand-in (random sign noise, eps 1/5/10/15/20 of 255, until the "
           "attack issue lands)";
  return c;
}

Calibration synthetic_calibration(int px, int frames, std::uint64_t seed) {
  return with_attack_standin(synthetic_frames(px, frames, seed),
                             "codegen synthetic frames, seed " + std::to_string(seed), seed);
}

}  // namespace jezero::codegen
