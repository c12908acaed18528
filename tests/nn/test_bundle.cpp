// The model bundle: a written bundle reads back identically; every kind of
// bad bundle is refused with an error naming the file and the fault.
#include <gtest/gtest.h>

#include <limits>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "common/input_error.hpp"
#include "common/sha256.hpp"
#include "nn/bundle.hpp"
#include "nn/export.hpp"
#include "nn/onnx_io.hpp"
#include "tests/nn/nn_fixtures.hpp"

namespace jezero::nn {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

class BundleTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("jezero_nn_bundle_" +
            std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir_);
    bundle_ = make_random_bundle(test::tiny_arch(), 5, 3, 8, {7, 1});
    write_bundle(dir_, bundle_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string read(const std::string& name) {
    std::ifstream in(dir_ / name, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), {}};
  }
  void write(const std::string& name, const std::string& bytes) {
    std::ofstream(dir_ / name, std::ios::binary | std::ios::trunc) << bytes;
  }
  json manifest() { return json::parse(read(kManifestFile)); }
  // Formats 1-3 name their one detector as detector.file; formats 1-4
  // hold one threshold for every detector.
  static json with_format(json m, int version) {
    m["format_version"] = version;
    if (version < 9) m["detector"].erase("alarm_k_of_n");
    if (version < 8)
      for (json& a : m["agents"]) a.erase("ensemble");
    if (version < 7) m["detector"].erase("reads");
    if (version < 6) m["detector"].erase("alarm_average_weight");
    if (version < 5) {
      m["detector"]["threshold"] = m["detector"]["thresholds"][0];
      m["detector"].erase("thresholds");
    }
    if (version < 4) {
      m["detector"]["file"] = m["detector"]["files"][0];
      m["detector"].erase("files");
      m["detector"].erase("per_agent");
    }
    return m;
  }
  void set_manifest(const json& m) { write(kManifestFile, m.dump(2)); }
  // Replaces a file and records its new hash, so only the content is wrong.
  void replace_hashed(const std::string& name, const std::string& bytes) {
    write(name, bytes);
    json m = manifest();
    m["files"][name] = sha256_hex(bytes);
    set_manifest(m);
  }
  std::string error() {
    try {
      read_bundle(dir_);
    } catch (const InputError& e) {
      return e.what();
    }
    return "(no error)";
  }

  fs::path dir_;
  Bundle bundle_;
};

TEST_F(BundleTest, RoundTrip) {
  const Bundle b = read_bundle(dir_);
  ASSERT_EQ(b.agents.size(), 3u);
  EXPECT_EQ(b.agents[0].band.min_m, 400.0);
  EXPECT_TRUE(std::isinf(b.agents[0].band.max_m));
  EXPECT_EQ(b.agents[1].band.min_m, 30.0);
  EXPECT_EQ(b.agents[1].band.max_m, 400.0);
  EXPECT_TRUE(std::isinf(b.agents[2].band.min_m));
  EXPECT_EQ(b.arch.conv_channels, bundle_.arch.conv_channels);
  EXPECT_EQ(b.arch.actor_hidden, bundle_.arch.actor_hidden);
  EXPECT_EQ(b.action_scaling.thrust_xy_max_n, 4000.0);
  EXPECT_EQ(b.action_scaling.thrust_z_max_n, 13258.0);
  EXPECT_EQ(b.training.seed, 5u);
  EXPECT_EQ(b.file_sha256, bundle_.file_sha256);
  EXPECT_EQ(b.format_version, 9);
  EXPECT_FALSE(b.has_ensemble());
  EXPECT_FALSE(b.detector_reads_change);
  EXPECT_EQ(b.alarm_average_weight, 1.0);
  EXPECT_EQ(b.alarm_at_least, 1);
  EXPECT_EQ(b.alarm_of_last, 1);
  ASSERT_EQ(b.detectors.size(), 1u);
  EXPECT_EQ(b.detector_threshold(2), 0.5);
  EXPECT_FALSE(b.detector_per_agent());
  EXPECT_EQ(&b.detector_of(3), &b.detectors[0]);  // the one detector watches every agent
  EXPECT_EQ(b.agents[0].frame_gap_steps, 7);
  EXPECT_EQ(b.agents[1].frame_gap_steps, 1);
  EXPECT_EQ(b.agents[2].frame_gap_steps, 1);  // past the list: 1
  EXPECT_EQ(b.file_sha256.size(), 7u);        // 3 agents + 3 backgrounds + detector
  for (std::size_t k = 0; k < 3; ++k) {
    const Background& got = b.agents[k].background;
    EXPECT_EQ(b.agents[k].background_file, "background" + std::to_string(k + 1) + ".json");
    EXPECT_EQ(got.features, bundle_.agents[k].background.features);  // exact through JSON
    EXPECT_EQ(got.weights, bundle_.agents[k].background.weights);
  }
  for (std::size_t k = 0; k < 3; ++k)
    for (const auto& [name, t] : bundle_.agents[k].graph.initializers)
      EXPECT_EQ(b.agents[k].graph.initializers.at(name).data, t.data) << name;
  EXPECT_EQ(b.file_sha256.at("agent1.onnx"), sha256_file_hex(dir_ / "agent1.onnx"));
}

// An agent's ensemble: the other draws' graphs come back as written, each
// hashed; the agent's own network, background and detector are unchanged.
TEST_F(BundleTest, EnsembleRoundTrips) {
  Bundle other = make_random_bundle(test::tiny_arch(), 6, 3, 8, {7, 1});
  Bundle two = make_random_bundle(test::tiny_arch(), 7, 3, 8, {7, 1});
  Bundle b = bundle_;
  b.agents[1].ensemble = {{"agent2_draw2.onnx", other.agents[1].graph},
                          {"agent2_draw3.onnx", two.agents[1].graph}};
  fs::remove_all(dir_);
  write_bundle(dir_, b);
  const Bundle back = read_bundle(dir_);
  EXPECT_TRUE(back.has_ensemble());
  EXPECT_EQ(back.agents[0].networks(), 1);
  ASSERT_EQ(back.agents[1].networks(), 3);
  EXPECT_EQ(back.agents[1].ensemble[1].file, "agent2_draw3.onnx");
  for (const auto& [name, t] : two.agents[1].graph.initializers)
    EXPECT_EQ(back.agents[1].ensemble[1].graph.initializers.at(name).data, t.data) << name;
  EXPECT_EQ(back.file_sha256.size(), 9u);  // 7 + the two draws
  EXPECT_EQ(back.file_sha256.at("agent2.onnx"), bundle_.file_sha256.at("agent2.onnx"));
  EXPECT_EQ(manifest()["agents"][1]["ensemble"],
            json::array({"agent2_draw2.onnx", "agent2_draw3.onnx"}));
  EXPECT_EQ(manifest()["agents"][2]["ensemble"], json::array());
}

TEST_F(BundleTest, EnsembleFaultsAreNamed) {
  Bundle b = bundle_;
  b.agents[1].ensemble = {{"agent2_draw2.onnx", bundle_.agents[0].graph}};
  fs::remove_all(dir_);
  write_bundle(dir_, b);
  json m = manifest();
  m["agents"][1]["ensemble"] = json::array({"agent2.onnx"});
  set_manifest(m);
  EXPECT_NE(error().find("agents[1].ensemble[0]"), std::string::npos) << error();
  EXPECT_NE(error().find("the agent's own file"), std::string::npos) << error();
  m["agents"][1]["ensemble"] = json::array({"agent2_draw2.onnx", "agent2_draw2.onnx"});
  set_manifest(m);
  EXPECT_NE(error().find("twice"), std::string::npos) << error();
  m["agents"][1]["ensemble"] = "agent2_draw2.onnx";
  set_manifest(m);
  EXPECT_NE(error().find("expected a list of file names"), std::string::npos) << error();
  m["agents"][1].erase("ensemble");
  set_manifest(m);
  EXPECT_NE(error().find("agents[1].ensemble"), std::string::npos) << error();
  // A draw with the wrong shape is refused like an agent's own network.
  m["agents"][1]["ensemble"] = json::array({"detector.onnx"});
  set_manifest(m);
  EXPECT_NE(error().find("detector.onnx"), std::string::npos) << error();
  // Format 7 has no ensembles: the field is not read, so the draw's file
  // is one the manifest hashes for nothing.
  m["agents"][1]["ensemble"] = json::array({"agent2_draw2.onnx"});
  set_manifest(with_format(m, 7));
  EXPECT_NE(error().find("agent2_draw2.onnx is hashed but not used"), std::string::npos) << error();
  m["files"].erase("agent2_draw2.onnx");
  set_manifest(with_format(m, 7));
  EXPECT_FALSE(read_bundle(dir_).has_ensemble());
}

TEST_F(BundleTest, FormatThreeReadsItsOneDetector) {
  set_manifest(with_format(manifest(), 3));
  const Bundle b = read_bundle(dir_);
  EXPECT_EQ(b.format_version, 3);
  ASSERT_EQ(b.detectors.size(), 1u);
  EXPECT_EQ(b.detectors[0].file, "detector.onnx");
  EXPECT_EQ(b.detectors[0].graph.initializers.at("detector.lstm.W").data,
            bundle_.detectors[0].graph.initializers.at("detector.lstm.W").data);
}

TEST_F(BundleTest, OneDetectorPerAgentRoundTrips) {
  Bundle per = make_random_bundle(test::tiny_arch(), 5, 3, 8, {7, 1}, true);
  const fs::path dir = dir_ / "per_agent";
  write_bundle(dir, per);
  const Bundle b = read_bundle(dir);
  ASSERT_TRUE(b.detector_per_agent());
  ASSERT_EQ(b.detectors.size(), 3u);
  EXPECT_EQ(b.file_sha256.size(), 9u);  // 3 agents + 3 backgrounds + 3 detectors
  for (int k = 1; k <= 3; ++k) {
    EXPECT_EQ(b.detector_of(k).file, "detector" + std::to_string(k) + ".onnx");
    EXPECT_EQ(b.detector_of(k).graph.initializers.at("detector.lstm.W").data,
              per.detectors[static_cast<std::size_t>(k - 1)]
                  .graph.initializers.at("detector.lstm.W")
                  .data);
  }
  EXPECT_NE(b.detectors[0].graph.initializers.at("detector.lstm.W").data,
            b.detectors[1].graph.initializers.at("detector.lstm.W").data);
  // The same seed draws the same agents and backgrounds as with one detector.
  EXPECT_EQ(b.agents[2].background.features, bundle_.agents[2].background.features);
  EXPECT_EQ(b.file_sha256.at("agent2.onnx"), bundle_.file_sha256.at("agent2.onnx"));
}

// Each detector carries its own alarm threshold (format 5), exact through JSON.
TEST_F(BundleTest, OneThresholdPerDetectorRoundTrips) {
  Bundle per = make_random_bundle(test::tiny_arch(), 5, 3, 8, {7, 1}, true);
  const std::vector<double> t = {0.9123456789012345, 0.25, 0.999};
  for (std::size_t k = 0; k < 3; ++k) per.detectors[k].threshold = t[k];
  const fs::path dir = dir_ / "thresholds";
  write_bundle(dir, per);
  const Bundle b = read_bundle(dir);
  for (int k = 1; k <= 3; ++k)
    EXPECT_EQ(b.detector_threshold(k), t[static_cast<std::size_t>(k - 1)]) << "agent " << k;
  per.detectors[1].threshold = 1.0;
  EXPECT_THROW(write_bundle(dir_ / "bad", per), std::invalid_argument);
}

TEST_F(BundleTest, FormatFourHoldsOneThresholdForEveryDetector) {
  Bundle per = make_random_bundle(test::tiny_arch(), 5, 3, 8, {7, 1}, true);
  const fs::path dir = dir_ / "format4";
  write_bundle(dir, per);
  std::ifstream in(dir / kManifestFile);
  json m = with_format(json::parse(in), 4);
  m["detector"]["threshold"] = 0.8;
  std::ofstream(dir / kManifestFile, std::ios::trunc) << m.dump(2);
  const Bundle b = read_bundle(dir);
  EXPECT_EQ(b.format_version, 4);
  for (int k = 1; k <= 3; ++k) EXPECT_EQ(b.detector_threshold(k), 0.8) << "agent " << k;
  EXPECT_EQ(b.alarm_average_weight, 1.0);
}

// Format 6: the executive's alarm average, exact through JSON; formats
// before it alarm on each frame's own P.
TEST_F(BundleTest, AlarmAverageWeightRoundTripsAndIsBounded) {
  Bundle per = make_random_bundle(test::tiny_arch(), 5, 3, 8, {7, 1}, true);
  per.alarm_average_weight = 0.3;
  const fs::path dir = dir_ / "average";
  write_bundle(dir, per);
  EXPECT_EQ(read_bundle(dir).alarm_average_weight, 0.3);
  std::ifstream in(dir / kManifestFile);
  const json m = json::parse(in);
  json five = with_format(m, 5);
  std::ofstream(dir / kManifestFile, std::ios::trunc) << five.dump(2);
  EXPECT_EQ(read_bundle(dir).alarm_average_weight, 1.0);
  json mine = manifest();
  mine["detector"]["alarm_average_weight"] = 1.5;
  set_manifest(mine);
  EXPECT_NE(error().find("detector.alarm_average_weight"), std::string::npos) << error();
  per.alarm_average_weight = 0.0;
  EXPECT_THROW(write_bundle(dir_ / "bad", per), std::invalid_argument);
}

// Format 9: the executive's k of n, as two integers; formats before it
// declare an attack on each frame's own verdict (1 of 1).
TEST_F(BundleTest, AlarmKOfNRoundTripsAndIsBounded) {
  Bundle per = make_random_bundle(test::tiny_arch(), 5, 3, 8, {7, 1}, true);
  per.alarm_at_least = 2;
  per.alarm_of_last = 3;
  const fs::path dir = dir_ / "k_of_n";
  write_bundle(dir, per);
  const Bundle back = read_bundle(dir);
  EXPECT_EQ(back.alarm_at_least, 2);
  EXPECT_EQ(back.alarm_of_last, 3);
  std::ifstream in(dir / kManifestFile);
  const json written = json::parse(in);
  EXPECT_EQ(written["detector"]["alarm_k_of_n"], json::array({2, 3}));
  std::ofstream(dir / kManifestFile, std::ios::trunc) << with_format(written, 8).dump(2);
  EXPECT_EQ(read_bundle(dir).alarm_at_least, 1);
  EXPECT_EQ(read_bundle(dir).alarm_of_last, 1);
  for (const json& bad : {json::array({3, 2}), json::array({0, 1}), json::array({1, 17}),
                          json::array({2}), json(2), json::array({1.5, 2})}) {
    json mine = manifest();
    mine["detector"]["alarm_k_of_n"] = bad;
    set_manifest(mine);
    EXPECT_NE(error().find("'detector.alarm_k_of_n': expected [k, n]: integers with 1 <= k <= n "
                           "<= 16"),
              std::string::npos)
        << bad << ": " << error();
  }
  per.alarm_at_least = 4;
  EXPECT_THROW(write_bundle(dir_ / "bad", per), std::invalid_argument);
}

// Format 7: detectors that read the SHAP rows and then their change have
// 6 LSTM steps; the manifest says so, older formats read 3.
TEST_F(BundleTest, DetectorsThatReadTheChangeRoundTrip) {
  Bundle b = make_random_bundle(test::tiny_arch(), 5, 3, 8, {7, 1}, true);
  const fs::path dir = dir_ / "change";
  b.detector_reads_change = true;
  EXPECT_THROW(write_bundle(dir, b), std::invalid_argument);  // its graphs read 3 steps
  Rng rng(3);
  for (std::size_t k = 0; k < b.detectors.size(); ++k) {
    Detector<float> det(b.arch);
    det.init(rng);
    b.detectors[k].graph = detector_graph(det, "detector" + std::to_string(k + 1), 6);
  }
  write_bundle(dir, b);
  const Bundle r = read_bundle(dir);
  EXPECT_TRUE(r.detector_reads_change);
  EXPECT_EQ(r.detector_steps(), 6);
  std::ifstream in(dir / kManifestFile);
  const json m = json::parse(in);
  EXPECT_EQ(m["detector"]["reads"], "shap_and_change");
  // A 6-step detector in a bundle that says "shap" is refused by name.
  json wrong = m;
  wrong["detector"]["reads"] = "shap";
  std::ofstream(dir / kManifestFile, std::ios::trunc) << wrong.dump(2);
  try {
    read_bundle(dir);
    ADD_FAILURE() << "a 6-step detector read as 3";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("detector1.onnx"), std::string::npos) << e.what();
  }
  json mine = manifest();
  mine["detector"]["reads"] = "pixels";
  set_manifest(mine);
  EXPECT_NE(error().find("detector.reads"), std::string::npos) << error();
  mine["detector"].erase("reads");
  set_manifest(mine);
  EXPECT_NE(error().find("detector.reads"), std::string::npos) << error();
  // Format 6 has no key: its detectors read the frame's rows.
  mine["detector"]["reads"] = "shap";
  set_manifest(with_format(mine, 6));
  EXPECT_FALSE(read_bundle(dir_).detector_reads_change);
}

TEST_F(BundleTest, ThresholdsAreOnePerDetectorInTheOpenInterval) {
  json m = manifest();
  m["detector"]["thresholds"] = {0.5, 0.5};
  set_manifest(m);
  std::string e = error();
  EXPECT_NE(e.find("detector.thresholds"), std::string::npos) << e;
  EXPECT_NE(e.find("one per detector file"), std::string::npos) << e;
  m["detector"]["thresholds"] = {1.0};
  set_manifest(m);
  e = error();
  EXPECT_NE(e.find("detector.thresholds[0]"), std::string::npos) << e;
  EXPECT_NE(e.find("(0, 1)"), std::string::npos) << e;
  m["detector"]["thresholds"] = {"high"};
  set_manifest(m);
  EXPECT_NE(error().find("detector.thresholds[0]"), std::string::npos);
}

TEST_F(BundleTest, DetectorCountMustBeOneOrOnePerAgent) {
  json m = manifest();
  m["detector"]["files"] = {"detector.onnx", "detector.onnx"};
  set_manifest(m);
  const std::string e = error();
  EXPECT_NE(e.find("detector.files"), std::string::npos) << e;
  EXPECT_NE(e.find("1 file name"), std::string::npos) << e;
}

TEST_F(BundleTest, WeightedSummaryBackgroundRoundTrips) {
  Bundle b = bundle_;
  b.agents[1].background.summary = true;
  b.agents[1].background.weights = {0.5, 0.1, 0.1, 0.1, 0.05, 0.05, 0.05, 0.05};
  write_bundle(dir_, b);
  const Bundle back = read_bundle(dir_);
  EXPECT_TRUE(back.agents[1].background.summary);
  EXPECT_FALSE(back.agents[0].background.summary);
  EXPECT_EQ(back.agents[1].background.weights, b.agents[1].background.weights);
}

TEST_F(BundleTest, EachAgentHasItsOwnBackground) {
  // Each agent's background is its own features on the same random frames:
  // different networks, different features.
  EXPECT_NE(bundle_.agents[0].background.features, bundle_.agents[1].background.features);
  EXPECT_NE(bundle_.agents[1].background.features, bundle_.agents[2].background.features);
  const json m = manifest();
  for (int k = 0; k < 3; ++k) {
    const json& bg = m["agents"][k]["shap_background"];
    EXPECT_EQ(bg["file"], "background" + std::to_string(k + 1) + ".json");
    EXPECT_EQ(bg["samples"], 8);
  }
  EXPECT_FALSE(m.contains("shap_background"));
}

TEST_F(BundleTest, FormatOneReadsTheSharedBackgroundForEveryAgent) {
  // A format-1 bundle: one top-level background.json (agent 1's features).
  json m = with_format(manifest(), 1);
  const std::string shared = read("background1.json");
  for (int k = 0; k < 3; ++k) {
    m["agents"][k].erase("shap_background");
    const std::string name = "background" + std::to_string(k + 1) + ".json";
    m["files"].erase(name);
    fs::remove(dir_ / name);
  }
  write("background.json", shared);
  m["files"]["background.json"] = sha256_hex(shared);
  m["shap_background"] = {{"file", "background.json"}, {"samples", 8}, {"summary", false}};
  set_manifest(m);
  const Bundle b = read_bundle(dir_);
  EXPECT_EQ(b.format_version, 1);
  for (std::size_t k = 0; k < 3; ++k) {
    EXPECT_EQ(b.agents[k].background.features, bundle_.agents[0].background.features) << k;
    EXPECT_EQ(b.agents[k].frame_gap_steps, 1) << k;  // before format 3: the paper's I_(t-1)
  }
  // Written again, it becomes the current format with a file per agent.
  Bundle again = b;
  write_bundle(dir_ / "v2", again);
  const Bundle v2 = read_bundle(dir_ / "v2");
  EXPECT_EQ(v2.format_version, kBundleFormatVersion);
  EXPECT_EQ(v2.agents[2].background.features, bundle_.agents[0].background.features);
}

TEST_F(BundleTest, FormatTwoWithoutAgentBackground) {
  json m = manifest();
  m["agents"][1].erase("shap_background");
  set_manifest(m);
  const std::string e = error();
  EXPECT_NE(e.find("agents[1].shap_background"), std::string::npos) << e;
}

TEST_F(BundleTest, FrameGapIsRequiredAndBoundedFromFormatThree) {
  json m = manifest();
  m["agents"][0]["frame_gap_steps"] = 0;
  set_manifest(m);
  std::string e = error();
  EXPECT_NE(e.find("'agents[0].frame_gap_steps': expected 1..50 control periods"),
            std::string::npos)
      << e;
  m["agents"][0].erase("frame_gap_steps");
  set_manifest(m);
  e = error();
  EXPECT_NE(e.find("agents[0].frame_gap_steps"), std::string::npos) << e;
  m = with_format(m, 2);  // older bundles pair adjacent frames
  set_manifest(m);
  EXPECT_EQ(read_bundle(dir_).agents[0].frame_gap_steps, 1);
}

TEST_F(BundleTest, RepeatedFileNamesAreRefusedOnWrite) {
  Bundle b = bundle_;
  b.agents[2].background_file = "background1.json";
  EXPECT_THROW(write_bundle(dir_ / "clash", b), std::invalid_argument);
}

TEST_F(BundleTest, MissingManifest) {
  fs::remove(dir_ / kManifestFile);
  EXPECT_NE(error().find("manifest.json"), std::string::npos) << error();
}

TEST_F(BundleTest, CorruptManifest) {
  write(kManifestFile, "{ \"format\": ");
  const std::string e = error();
  EXPECT_NE(e.find("manifest.json"), std::string::npos) << e;
  EXPECT_NE(e.find("not valid JSON"), std::string::npos) << e;
}

TEST_F(BundleTest, WrongFieldType) {
  json m = manifest();
  m["action_scaling"]["thrust_z_max_n"] = "lots";
  set_manifest(m);
  const std::string e = error();
  EXPECT_NE(e.find("action_scaling.thrust_z_max_n"), std::string::npos) << e;
}

TEST_F(BundleTest, UndefinedEvaluationFigureRoundTripsAsNaN) {
  // The fuel gap to the optimum is undefined when nothing landed: written as
  // null, read back as NaN, while a string there is refused by name.
  Bundle b = bundle_;
  b.training.evaluation = {
      {"success_rate", 0.0},
      {"fuel_minus_optimum_kg_mean", std::numeric_limits<double>::quiet_NaN()}};
  write_bundle(dir_, b);
  EXPECT_TRUE(manifest()["training"]["evaluation"]["fuel_minus_optimum_kg_mean"].is_null());
  const Bundle back = read_bundle(dir_);
  EXPECT_EQ(back.training.evaluation.at("success_rate"), 0.0);
  EXPECT_TRUE(std::isnan(back.training.evaluation.at("fuel_minus_optimum_kg_mean")));
  json m = manifest();
  m["training"]["evaluation"]["success_rate"] = "all";
  set_manifest(m);
  const std::string e = error();
  EXPECT_NE(e.find("training.evaluation.success_rate"), std::string::npos) << e;
}

TEST_F(BundleTest, FutureFormatVersion) {
  json m = manifest();
  m["format_version"] = 99;
  set_manifest(m);
  EXPECT_NE(error().find("format_version"), std::string::npos) << error();
}

TEST_F(BundleTest, WrongHash) {
  std::string bytes = read("agent2.onnx");
  bytes[bytes.size() / 2] ^= 0x01;
  write("agent2.onnx", bytes);
  const std::string e = error();
  EXPECT_NE(e.find("agent2.onnx"), std::string::npos) << e;
  EXPECT_NE(e.find("SHA-256"), std::string::npos) << e;
}

TEST_F(BundleTest, TruncatedOnnx) {
  const std::string bytes = read("agent1.onnx");
  replace_hashed("agent1.onnx", bytes.substr(0, bytes.size() / 3));
  const std::string e = error();
  EXPECT_NE(e.find("agent1.onnx"), std::string::npos) << e;
}

TEST_F(BundleTest, MissingFile) {
  fs::remove(dir_ / "detector.onnx");
  const std::string e = error();
  EXPECT_NE(e.find("detector.onnx"), std::string::npos) << e;
  EXPECT_NE(e.find("cannot open"), std::string::npos) << e;
}

TEST_F(BundleTest, UnhashedFile) {
  json m = manifest();
  m["files"].erase("background2.json");
  set_manifest(m);
  const std::string e = error();
  EXPECT_NE(e.find("no SHA-256 for background2.json"), std::string::npos) << e;
}

TEST_F(BundleTest, PathOutsideBundle) {
  json m = manifest();
  m["agents"][0]["file"] = "../agent1.onnx";
  set_manifest(m);
  EXPECT_NE(error().find("plain name"), std::string::npos) << error();
}

TEST_F(BundleTest, WrongShape) {
  // An agent with 5 features where the manifest's architecture says 4.
  ArchSpec other = test::tiny_arch();
  other.extractor_dense[2] = 5;
  Rng rng(3);
  Actor<float> actor(other);
  actor.init(rng);
  replace_hashed("agent3.onnx", to_onnx_bytes(agent_graph(actor, other, "agent3")));
  const std::string e = error();
  EXPECT_NE(e.find("agent3.onnx"), std::string::npos) << e;
  EXPECT_NE(e.find("features"), std::string::npos) << e;
  EXPECT_NE(e.find("expected [batch,4]"), std::string::npos) << e;
}

TEST_F(BundleTest, InternallyInconsistentShape) {
  // Declared outputs fine, but a weight of the wrong size inside.
  Graph g = bundle_.agents[0].graph;
  auto& w = g.initializers.at("actor.trunk1.weight");
  w.shape = {5, 4};
  w.data.resize(20);
  replace_hashed("agent1.onnx", to_onnx_bytes(g));
  const std::string e = error();
  EXPECT_NE(e.find("agent1.onnx"), std::string::npos) << e;
  EXPECT_NE(e.find("actor.trunk1"), std::string::npos) << e;
}

TEST_F(BundleTest, UnsupportedOperator) {
  Graph g = bundle_.detectors[0].graph;
  for (auto& n : g.nodes)
    if (n.op == "Sigmoid") n.op = "Softmax";
  replace_hashed("detector.onnx", to_onnx_bytes(g));
  const std::string e = error();
  EXPECT_NE(e.find("detector.onnx"), std::string::npos) << e;
  EXPECT_NE(e.find("Softmax"), std::string::npos) << e;
}

TEST_F(BundleTest, BadBackgroundWeights) {
  json bg = json::parse(read("background3.json"));
  bg["weights"][0] = -1.0;
  replace_hashed("background3.json", bg.dump());
  const std::string e = error();
  EXPECT_NE(e.find("background3.json"), std::string::npos) << e;
  EXPECT_NE(e.find("negative"), std::string::npos) << e;
}

TEST_F(BundleTest, BackgroundOfWrongWidth) {
  json bg = json::parse(read("background1.json"));
  bg["features"][2].push_back(0.0);
  replace_hashed("background1.json", bg.dump());
  const std::string e = error();
  EXPECT_NE(e.find("features[2]"), std::string::npos) << e;
}

TEST_F(BundleTest, NotAFolder) {
  const std::string e = [&] {
    try {
      read_bundle(dir_ / "agent1.onnx");
    } catch (const InputError& ex) {
      return std::string(ex.what());
    }
    return std::string("(no error)");
  }();
  EXPECT_NE(e.find("not a folder"), std::string::npos) << e;
}

}  // namespace
}  // namespace jezero::nn
