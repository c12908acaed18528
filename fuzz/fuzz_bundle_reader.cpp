// libFuzzer target for the model-bundle reader. The first input byte picks
// what the rest of the input becomes:
//   0      ONNX bytes given straight to nn::from_onnx_bytes (+ a dry run)
//   1..4   the content of manifest.json / agent1.onnx / detector.onnx /
//          background1.json inside an otherwise valid tiny bundle; for the
//          last three the manifest's hash is updated so the parsers are reached
// Any InputError is the reader doing its job; anything else (another
// exception, a crash, a sanitizer report) is a bug.
#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "common/input_error.hpp"
#include "common/sha256.hpp"
#include "nn/bundle.hpp"
#include "nn/graph_stats.hpp"
#include "nn/onnx_io.hpp"

namespace fs = std::filesystem;
using namespace jezero;

namespace {

const char* const kFiles[] = {"manifest.json", "agent1.onnx", "detector.onnx", "background1.json"};

nn::ArchSpec tiny() {
  nn::ArchSpec a;
  a.image_px = 4;
  a.conv_channels = {1, 1, 1};
  a.extractor_dense = {3, 3, 2};
  a.actor_hidden = {3};
  a.critic_hidden = {3};
  a.detector_lstm = 2;
  a.detector_dense = 2;
  return a;
}

fs::path g_dir;
std::string g_manifest;

void write(const fs::path& p, const std::string& bytes) {
  std::ofstream(p, std::ios::binary | std::ios::trunc) << bytes;
}

std::string read(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  const char* shm = fs::exists("/dev/shm") ? "/dev/shm" : "/tmp";
  g_dir = fs::path(shm) / ("jezero_fuzz_bundle_" + std::to_string(getpid()));
  fs::remove_all(g_dir);
  nn::Bundle b = nn::make_random_bundle(tiny(), 1, 1, 3);
  nn::write_bundle(g_dir, b);
  g_manifest = read(g_dir / "manifest.json");
  // JEZERO_FUZZ_WRITE_SEEDS=dir: write one seed per mode (valid files), then exit.
  if (const char* seeds = std::getenv("JEZERO_FUZZ_WRITE_SEEDS")) {
    fs::create_directories(seeds);
    write(fs::path(seeds) / "seed_onnx", std::string(1, '\0') + read(g_dir / "agent1.onnx"));
    for (int i = 0; i < 4; ++i)
      write(fs::path(seeds) / ("seed_" + std::string(kFiles[i])),
            std::string(1, static_cast<char>(i + 1)) + read(g_dir / kFiles[i]));
    std::exit(0);
  }
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const int mode = data[0] % 5;
  const std::string body(reinterpret_cast<const char*>(data + 1), size - 1);
  try {
    if (mode == 0) {
      const nn::Graph g = nn::from_onnx_bytes(body, "fuzz.onnx");
      if (g.nodes.size() < 64) (void)nn::graph_stats(g, "fuzz.onnx");
      return 0;
    }
    // restore the valid bundle, then replace one file
    write(g_dir / "manifest.json", g_manifest);
    const std::string name = kFiles[mode - 1];
    if (mode == 1) {
      write(g_dir / name, body);
    } else {
      const std::string keep = read(g_dir / name);
      write(g_dir / name, body);
      nlohmann::json m = nlohmann::json::parse(g_manifest);
      m["files"][name] = sha256_hex(body);
      write(g_dir / "manifest.json", m.dump());
      try {
        (void)nn::read_bundle(g_dir);
      } catch (const InputError&) {
      }
      write(g_dir / name, keep);
      return 0;
    }
    (void)nn::read_bundle(g_dir);
  } catch (const InputError&) {
  }
  return 0;
}
