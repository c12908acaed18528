#include "nn/bundle.hpp"

#include <spdlog/spdlog.h>
#include <cmath>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <stdexcept>

#include "common/atomic_file.hpp"
#include "common/input_error.hpp"
#include "common/sha256.hpp"
#include "nn/export.hpp"
#include "nn/onnx_io.hpp"
#include "nn/runner.hpp"

namespace jezero::nn {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// The executive's k of the last n (Bundle::alarm_at_least, alarm_of_last).
bool valid_k_of_n(int k, int n) { return k >= 1 && k <= n && n <= kMaxAlarmFrames; }

json band_json(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

json arch_json(const ArchSpec& a) {
  return {{"image_px", a.image_px},
          {"conv_channels", a.conv_channels},
          {"extractor_dense", a.extractor_dense},
          {"actor_hidden", a.actor_hidden},
          {"critic_hidden", a.critic_hidden},
          {"actions", a.actions},
          {"detector_lstm", a.detector_lstm},
          {"detector_dense", a.detector_dense}};
}

std::string read_all(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) throw InputError(p.string(), "", "cannot open the file (missing from the bundle?)");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Typed access to a manifest field, with errors naming the field path.
class Reader {
 public:
  Reader(std::string file) : file_(std::move(file)) {}
  const json& at(const json& j, const std::string& key, const std::string& path) const {
    if (!j.is_object() || !j.contains(key)) throw InputError(file_, path + key, "missing");
    return j.at(key);
  }
  template <class V>
  V get(const json& j, const std::string& key, const std::string& path,
        const char* expected) const {
    const json& v = at(j, key, path);
    try {
      return v.get<V>();
    } catch (const std::exception&) {
      throw InputError(file_, path + key,
                       std::string("expected ") + expected + ", found " + v.dump());
    }
  }
  double number_or_inf(const json& j, const std::string& key, const std::string& path,
                       double inf) const {
    const json& v = at(j, key, path);
    if (v.is_null()) return inf;
    if (!v.is_number())
      throw InputError(file_, path + key, "expected a number of metres or null, found " + v.dump());
    return v.get<double>();
  }
  [[noreturn]] void fail(const std::string& field, const std::string& what) const {
    throw InputError(file_, field, what);
  }
  const std::string& file() const { return file_; }

 private:
  std::string file_;
};

ArchSpec arch_from(const Reader& r, const json& j) {
  ArchSpec a;
  const std::string p = "arch.";
  a.image_px = r.get<int>(j, "image_px", p, "an integer");
  a.conv_channels = r.get<std::array<int, 3>>(j, "conv_channels", p, "3 integers");
  a.extractor_dense = r.get<std::array<int, 3>>(j, "extractor_dense", p, "3 integers");
  a.actor_hidden = r.get<std::vector<int>>(j, "actor_hidden", p, "a list of integers");
  a.critic_hidden = r.get<std::vector<int>>(j, "critic_hidden", p, "a list of integers");
  a.actions = r.get<int>(j, "actions", p, "an integer");
  a.detector_lstm = r.get<int>(j, "detector_lstm", p, "an integer");
  a.detector_dense = r.get<int>(j, "detector_dense", p, "an integer");
  try {
    a.validate();
  } catch (const std::invalid_argument& e) {
    r.fail("arch", e.what());
  }
  return a;
}

std::string dims(const std::vector<std::int64_t>& s) {
  std::string o = "[";
  for (std::size_t i = 0; i < s.size(); ++i)
    o += (i ? "," : "") + (s[i] < 0 ? std::string("batch") : std::to_string(s[i]));
  return o + "]";
}

void expect_io(const Graph& g, const std::string& file, bool is_input, const std::string& name,
               const std::vector<std::int64_t>& shape) {
  const ValueInfo* v = is_input ? g.input(name) : g.output(name);
  if (v == nullptr)
    throw InputError(
        file, name,
        std::string("graph has no ") + (is_input ? "input" : "output") + " of this name");
  if (v->shape.size() != shape.size())
    throw InputError(file, name, "shape " + dims(v->shape) + ", expected " + dims(shape));
  for (std::size_t d = 0; d < shape.size(); ++d)
    if (shape[d] >= 0 && v->shape[d] != shape[d])
      throw InputError(file, name, "shape " + dims(v->shape) + ", expected " + dims(shape));
}

// Runs the graph once at batch 2 so that every internal shape is checked.
void dry_run(const Graph& g, const std::string& file, const std::map<std::string, Value<float>>& in,
             const std::map<std::string, std::vector<std::int64_t>>& out_shapes) {
  Runner<float> r(g, file);
  auto outs = r.run(in);
  for (const auto& [name, shape] : out_shapes) {
    const auto& v = outs.at(name);
    if (v.shape != shape)
      throw InputError(file, name, "computes shape " + dims(v.shape) + ", expected " + dims(shape));
  }
}

json background_json(const Background& bg) {
  json rows = json::array();
  for (int j = 0; j < bg.size(); ++j) {
    std::vector<double> v(bg.features.col(j).data(),
                          bg.features.col(j).data() + bg.features.rows());
    rows.push_back(v);
  }
  return {{"format", "jezero-shap-background"},
          {"summary", bg.summary},
          {"features", rows},
          {"weights", bg.weights}};
}

std::string background_file_name(int agent) {
  return "background" + std::to_string(agent) + ".json";
}

Background background_from(const std::string& file, std::string_view bytes, int features) {
  json j;
  try {
    j = json::parse(bytes);
  } catch (const std::exception& e) {
    throw InputError(file, "", std::string("not valid JSON: ") + e.what());
  }
  Reader r(file);
  if (r.get<std::string>(j, "format", "", "a string") != "jezero-shap-background")
    r.fail("format", "expected \"jezero-shap-background\"");
  const auto rows =
      r.get<std::vector<std::vector<double>>>(j, "features", "", "a list of feature vectors");
  Background bg;
  bg.summary = r.get<bool>(j, "summary", "", "true or false");
  bg.weights = r.get<std::vector<double>>(j, "weights", "", "a list of numbers");
  bg.features.resize(features, static_cast<Eigen::Index>(rows.size()));
  for (std::size_t i = 0; i < rows.size(); ++i) {
    if (static_cast<int>(rows[i].size()) != features)
      r.fail("features[" + std::to_string(i) + "]", "has " + std::to_string(rows[i].size()) +
                                                        " values, expected " +
                                                        std::to_string(features));
    for (int k = 0; k < features; ++k)
      bg.features(k, static_cast<Eigen::Index>(i)) = rows[i][static_cast<std::size_t>(k)];
  }
  try {
    validate(bg, features);
  } catch (const std::invalid_argument& e) {
    r.fail("", e.what());
  }
  return bg;
}

}  // namespace

std::vector<AltitudeBand> default_bands(double agent1_above_m, double agent3_below_m, int agents) {
  const double inf = std::numeric_limits<double>::infinity();
  if (agents == 1) return {{-inf, inf}};
  if (agents == 2) return {{agent1_above_m, inf}, {-inf, agent1_above_m}};
  std::vector<AltitudeBand> b{
      {agent1_above_m, inf}, {agent3_below_m, agent1_above_m}, {-inf, agent3_below_m}};
  for (int i = 3; i < agents; ++i) b.push_back({-inf, agent3_below_m});
  return b;
}

std::size_t Bundle::detector_index(int index) const {
  if (detectors.empty()) throw std::logic_error("bundle without a detector");
  if (detectors.size() == 1) return 0;
  if (index < 1 || index > static_cast<int>(detectors.size()))
    throw std::out_of_range("no detector for agent " + std::to_string(index));
  return static_cast<std::size_t>(index - 1);
}

bool Bundle::has_ensemble() const {
  for (const AgentModel& a : agents)
    if (!a.ensemble.empty()) return true;
  return false;
}

std::string detector_name(std::size_t k, std::size_t count) {
  return count == 1 ? "detector" : "detector" + std::to_string(k + 1);
}

void write_bundle(const fs::path& dir, Bundle& b) {
  fs::create_directories(dir);
  b.file_sha256.clear();
  auto put = [&](const std::string& name, const std::string& bytes) {
    write_file_atomic(dir / name, bytes);
    b.file_sha256[name] = sha256_hex(bytes);
  };
  json agents = json::array();
  if (b.detectors.size() != 1 && b.detectors.size() != b.agents.size())
    throw std::invalid_argument("write_bundle: one detector, or one per agent");
  std::set<std::string> names{kManifestFile};
  json detector_files = json::array(), thresholds = json::array();
  for (const DetectorModel& d : b.detectors) {
    if (!names.insert(d.file).second)
      throw std::invalid_argument("write_bundle: file name " + d.file + " used twice");
    if (!(d.threshold > 0.0 && d.threshold < 1.0))
      throw std::invalid_argument("write_bundle: detector " + d.file + " threshold not in (0, 1)");
    if (!(b.alarm_average_weight >= 1.0 / 32768.0 && b.alarm_average_weight <= 1.0))
      throw std::invalid_argument("write_bundle: alarm_average_weight not in [1/32768, 1]");
    if (!valid_k_of_n(b.alarm_at_least, b.alarm_of_last))
      throw std::invalid_argument("write_bundle: alarm k of n not 1 <= k <= n <= " +
                                  std::to_string(kMaxAlarmFrames));
    if (d.graph.inputs.empty() || d.graph.inputs.front().shape.empty() ||
        d.graph.inputs.front().shape.front() != b.detector_steps())
      throw std::invalid_argument("write_bundle: detector " + d.file +
                                  " does not read the bundle's detector_steps() rows");
    detector_files.push_back(d.file);
    thresholds.push_back(d.threshold);
  }
  for (auto& a : b.agents) {
    if (a.background_file.empty()) a.background_file = background_file_name(a.index);
    for (const std::string* n : {&a.file, &a.background_file})
      if (!names.insert(*n).second)
        throw std::invalid_argument("write_bundle: file name " + *n + " used twice");
    put(a.file, to_onnx_bytes(a.graph));
    put(a.background_file, background_json(a.background).dump());
    json ensemble = json::array();
    for (const EnsembleMember& e : a.ensemble) {
      if (!names.insert(e.file).second)
        throw std::invalid_argument("write_bundle: file name " + e.file + " used twice");
      put(e.file, to_onnx_bytes(e.graph));
      ensemble.push_back(e.file);
    }
    agents.push_back({{"index", a.index},
                      {"file", a.file},
                      {"altitude_min_m", band_json(a.band.min_m)},
                      {"altitude_max_m", band_json(a.band.max_m)},
                      {"frame_gap_steps", a.frame_gap_steps},
                      {"inputs", {kFrameT, kFramePrev}},
                      {"outputs", {kFeatures, kActions}},
                      {"shap_background",
                       {{"file", a.background_file},
                        {"samples", a.background.size()},
                        {"summary", a.background.summary}}},
                      {"ensemble", ensemble}});
  }
  for (const DetectorModel& d : b.detectors) put(d.file, to_onnx_bytes(d.graph));
  b.format_version = kBundleFormatVersion;
  json m = {{"format", kBundleFormat},
            {"format_version", kBundleFormatVersion},
            {"arch", arch_json(b.arch)},
            {"input",
             {{"layout", "NCHW"},
              {"channels", "RGB"},
              {"height_px", b.arch.image_px},
              {"width_px", b.arch.image_px},
              {"scale", 1.0 / 255.0},
              {"offset", 0.0},
              {"meaning",
               "float = uint8 * scale + offset; frame_t = current, frame_prev = the frame "
               "agents[k].frame_gap_steps control periods earlier"}}},
            {"action_scaling",
             {{"thrust_xy_max_n", b.action_scaling.thrust_xy_max_n},
              {"thrust_z_max_n", b.action_scaling.thrust_z_max_n},
              {"mapping",
               "Fx = a0*thrust_xy_max_n, Fy = a1*thrust_xy_max_n, Fz = (a2+1)/2*thrust_z_max_n"}}},
            {"agents", agents},
            {"detector",
             {{"files", detector_files},
              {"per_agent", b.detector_per_agent()},
              {"input", kShapInput},
              {"output", kAttackProb},
              {"thresholds", thresholds},
              {"alarm_average_weight", b.alarm_average_weight},
              {"alarm_k_of_n", {b.alarm_at_least, b.alarm_of_last}},
              {"reads", b.detector_reads_change ? "shap_and_change" : "shap"}}},
            {"training",
             {{"command", b.training.command},
              {"seed", b.training.seed},
              {"wall_time_s", b.training.wall_time_s},
              {"evaluation", b.training.evaluation}}},
            {"scenario_sha256", b.scenario_sha256},
            {"files", b.file_sha256}};
  write_file_atomic(dir / kManifestFile, m.dump(2) + "\n");
}

Bundle read_bundle(const fs::path& dir) {
  const fs::path mpath = dir / kManifestFile;
  const std::string mfile = mpath.string();
  if (!fs::is_directory(dir))
    throw InputError(dir.string(), "", "not a folder (a model bundle is a folder)");
  const std::string text = read_all(mpath);
  json m;
  try {
    m = json::parse(text);
  } catch (const std::exception& e) {
    throw InputError(mfile, "", std::string("not valid JSON: ") + e.what());
  }
  Reader r(mfile);
  if (!m.is_object()) r.fail("", "expected a JSON object");
  if (r.get<std::string>(m, "format", "", "a string") != kBundleFormat)
    r.fail("format", std::string("expected \"") + kBundleFormat + "\"");
  Bundle b;
  b.format_version = r.get<int>(m, "format_version", "", "an integer");
  if (b.format_version < kBundleOldestFormatVersion || b.format_version > kBundleFormatVersion)
    r.fail("format_version", "version " + std::to_string(b.format_version) +
                                 ", this reader knows " +
                                 std::to_string(kBundleOldestFormatVersion) + " to " +
                                 std::to_string(kBundleFormatVersion));
  b.arch = arch_from(r, r.at(m, "arch", ""));
  const json& in = r.at(m, "input", "");
  if (r.get<std::string>(in, "layout", "input.", "a string") != "NCHW")
    r.fail("input.layout", "expected \"NCHW\"");
  if (r.get<std::string>(in, "channels", "input.", "a string") != "RGB")
    r.fail("input.channels", "expected \"RGB\"");
  if (r.get<int>(in, "height_px", "input.", "an integer") != b.arch.image_px ||
      r.get<int>(in, "width_px", "input.", "an integer") != b.arch.image_px)
    r.fail("input", "frame size differs from arch.image_px");
  if (std::abs(r.get<double>(in, "scale", "input.", "a number") - 1.0 / 255.0) > 1e-12 ||
      r.get<double>(in, "offset", "input.", "a number") != 0.0)
    r.fail("input.scale", "expected scale 1/255 and offset 0");
  const json& as = r.at(m, "action_scaling", "");
  b.action_scaling.thrust_xy_max_n =
      r.get<double>(as, "thrust_xy_max_n", "action_scaling.", "a number of newtons");
  b.action_scaling.thrust_z_max_n =
      r.get<double>(as, "thrust_z_max_n", "action_scaling.", "a number of newtons");
  if (!(b.action_scaling.thrust_xy_max_n >= 0.0) || !(b.action_scaling.thrust_z_max_n >= 0.0))
    r.fail("action_scaling", "thrust limits must be non-negative");
  const json& tr = r.at(m, "training", "");
  b.training.command = r.get<std::string>(tr, "command", "training.", "a string");
  b.training.seed = r.get<std::uint64_t>(tr, "seed", "training.", "an unsigned integer");
  b.training.wall_time_s = r.get<double>(tr, "wall_time_s", "training.", "a number of seconds");
  // A figure that is not defined (the fuel gap to the optimum when nothing
  // landed) is NaN, which JSON writes as null.
  const json& ev = r.at(tr, "evaluation", "training.");
  if (!ev.is_object()) r.fail("training.evaluation", "expected an object of numbers");
  for (const auto& [key, value] : ev.items()) {
    if (value.is_null()) {
      b.training.evaluation[key] = std::numeric_limits<double>::quiet_NaN();
    } else if (value.is_number()) {
      b.training.evaluation[key] = value.get<double>();
    } else {
      r.fail("training.evaluation." + key, "expected a number or null, found " + value.dump());
    }
  }
  b.scenario_sha256 = r.get<std::string>(m, "scenario_sha256", "", "a hex string");
  b.file_sha256 = r.get<std::map<std::string, std::string>>(m, "files", "",
                                                            "an object of file name to SHA-256");

  // Every file named anywhere must be hashed, inside the folder, and match.
  std::map<std::string, std::string> bytes;
  auto load = [&](const std::string& name, const std::string& field) -> const std::string& {
    if (name.empty() || name.find('/') != std::string::npos ||
        name.find('\\') != std::string::npos || name == "..")
      r.fail(field, "file name '" + name + "' must be a plain name inside the bundle folder");
    auto h = b.file_sha256.find(name);
    if (h == b.file_sha256.end()) r.fail("files", "no SHA-256 for " + name);
    if (!bytes.count(name)) {
      const fs::path p = dir / name;
      std::string data = read_all(p);
      const std::string got = sha256_hex(data);
      if (got != h->second)
        throw InputError(p.string(), "",
                         "SHA-256 is " + got + " but the manifest says " + h->second +
                             " (file changed or corrupt)");
      bytes[name] = std::move(data);
    }
    return bytes[name];
  };

  const std::int64_t px = b.arch.image_px, F = b.arch.features(), A = b.arch.actions;
  // An agent's flight network (or a draw of it in its ensemble): frame pair
  // in, features and actions out, an actor head DeepSHAP can read.
  auto actor_graph = [&](const std::string& name, const std::string& field) {
    const std::string f = (dir / name).string();
    Graph g = from_onnx_bytes(load(name, field), f);
    expect_io(g, f, true, kFrameT, {-1, 3, px, px});
    expect_io(g, f, true, kFramePrev, {-1, 3, px, px});
    expect_io(g, f, false, kFeatures, {-1, F});
    expect_io(g, f, false, kActions, {-1, A});
    Value<float> frame{{2, 3, px, px},
                       std::vector<float>(static_cast<std::size_t>(2 * 3 * px * px), 0.5f)};
    dry_run(g, f, {{kFrameT, frame}, {kFramePrev, frame}},
            {{kFeatures, {2, F}}, {kActions, {2, A}}});
    const Mlp<double> head = actor_head_from_graph(g, f);
    if (head.in() != F || head.out() != A)
      throw InputError(f, kActions, "actor head does not map F features to A actions");
    return g;
  };
  const json& agents = r.at(m, "agents", "");
  if (!agents.is_array() || agents.empty()) r.fail("agents", "expected a non-empty list");
  for (std::size_t i = 0; i < agents.size(); ++i) {
    const std::string p = "agents[" + std::to_string(i) + "].";
    AgentModel a;
    a.index = r.get<int>(agents[i], "index", p, "an integer");
    if (a.index != static_cast<int>(i) + 1)
      r.fail(p + "index", "agents must be listed 1, 2, 3, ... in order");
    a.file = r.get<std::string>(agents[i], "file", p, "a file name");
    a.band.min_m =
        r.number_or_inf(agents[i], "altitude_min_m", p, -std::numeric_limits<double>::infinity());
    a.band.max_m =
        r.number_or_inf(agents[i], "altitude_max_m", p, std::numeric_limits<double>::infinity());
    if (!(a.band.min_m < a.band.max_m)) r.fail(p + "altitude_min_m", "band is empty (min >= max)");
    if (b.format_version >= 3) {
      a.frame_gap_steps = r.get<int>(agents[i], "frame_gap_steps", p, "an integer");
      if (a.frame_gap_steps < 1 || a.frame_gap_steps > kMaxFrameGapSteps)
        r.fail(p + "frame_gap_steps",
               "expected 1.." + std::to_string(kMaxFrameGapSteps) + " control periods");
    }
    a.graph = actor_graph(a.file, p + "file");
    if (b.format_version >= 2) {
      const json& bg = r.at(agents[i], "shap_background", p);
      a.background_file = r.get<std::string>(bg, "file", p + "shap_background.", "a file name");
      a.background =
          background_from((dir / a.background_file).string(),
                          load(a.background_file, p + "shap_background.file"), static_cast<int>(F));
    }
    if (b.format_version >= 8) {
      const json& ens = r.at(agents[i], "ensemble", p);
      if (!ens.is_array()) r.fail(p + "ensemble", "expected a list of file names (empty: none)");
      for (std::size_t j = 0; j < ens.size(); ++j) {
        const std::string field = p + "ensemble[" + std::to_string(j) + "]";
        if (!ens[j].is_string()) r.fail(field, "expected a file name");
        EnsembleMember e;
        e.file = ens[j].get<std::string>();
        if (e.file == a.file) r.fail(field, "names the agent's own file " + a.file);
        for (const EnsembleMember& other : a.ensemble)
          if (other.file == e.file) r.fail(field, "names " + e.file + " twice");
        e.graph = actor_graph(e.file, field);
        a.ensemble.push_back(std::move(e));
      }
    }
    b.agents.push_back(std::move(a));
  }
  const json& det = r.at(m, "detector", "");
  std::vector<std::pair<std::string, std::string>> det_files;  // name, field
  if (b.format_version >= 4) {
    const json& files = r.at(det, "files", "detector.");
    if (!files.is_array() || (files.size() != 1 && files.size() != b.agents.size()))
      r.fail("detector.files", "expected a list of 1 file name (one detector for every agent) or " +
                                   std::to_string(b.agents.size()) + " (one per agent)");
    for (std::size_t i = 0; i < files.size(); ++i) {
      const std::string field = "detector.files[" + std::to_string(i) + "]";
      if (!files[i].is_string()) r.fail(field, "expected a file name");
      det_files.emplace_back(files[i].get<std::string>(), field);
    }
  } else {
    det_files.emplace_back(r.get<std::string>(det, "file", "detector.", "a file name"),
                           "detector.file");
  }
  // Format 5: one threshold per detector, in the order of the files;
  // before, one for all.
  std::vector<double> thresholds;
  if (b.format_version >= 5) {
    const json& t = r.at(det, "thresholds", "detector.");
    if (!t.is_array() || t.size() != det_files.size())
      r.fail("detector.thresholds", "expected a list of " + std::to_string(det_files.size()) +
                                        " numbers in (0, 1), one per detector file");
    for (std::size_t i = 0; i < t.size(); ++i) {
      const std::string field = "detector.thresholds[" + std::to_string(i) + "]";
      if (!t[i].is_number()) r.fail(field, "expected a number in (0, 1)");
      thresholds.push_back(t[i].get<double>());
    }
  } else {
    thresholds.assign(det_files.size(),
                      r.get<double>(det, "threshold", "detector.", "a number in (0, 1)"));
  }
  if (b.format_version >= 6) {
    b.alarm_average_weight =
        r.get<double>(det, "alarm_average_weight", "detector.", "a number in [1/32768, 1]");
    // The flight code holds it at Q15: at least one LSB.
    if (!(b.alarm_average_weight >= 1.0 / 32768.0 && b.alarm_average_weight <= 1.0))
      r.fail("detector.alarm_average_weight", "expected a number in [1/32768, 1]");
  }
  if (b.format_version >= 7) {
    const std::string reads =
        r.get<std::string>(det, "reads", "detector.", "\"shap\" or \"shap_and_change\"");
    if (reads != "shap" && reads != "shap_and_change")
      r.fail("detector.reads", "expected \"shap\" or \"shap_and_change\", got \"" + reads + "\"");
    b.detector_reads_change = reads == "shap_and_change";
  }
  if (b.format_version >= 9) {
    const std::string expected =
        "[k, n]: integers with 1 <= k <= n <= " + std::to_string(kMaxAlarmFrames);
    const json& kn = r.at(det, "alarm_k_of_n", "detector.");
    if (!kn.is_array() || kn.size() != 2 || !kn[0].is_number_integer() ||
        !kn[1].is_number_integer())
      r.fail("detector.alarm_k_of_n", "expected " + expected);
    b.alarm_at_least = kn[0].get<int>();
    b.alarm_of_last = kn[1].get<int>();
    if (!valid_k_of_n(b.alarm_at_least, b.alarm_of_last))
      r.fail("detector.alarm_k_of_n", "expected " + expected + ", got [" +
                                          std::to_string(b.alarm_at_least) + ", " +
                                          std::to_string(b.alarm_of_last) + "]");
  }
  for (std::size_t i = 0; i < thresholds.size(); ++i)
    if (!(thresholds[i] > 0.0 && thresholds[i] < 1.0))
      r.fail(b.format_version >= 5 ? "detector.thresholds[" + std::to_string(i) + "]"
                                   : std::string("detector.threshold"),
             "expected a number in (0, 1)");
  b.detectors.clear();
  for (std::size_t k = 0; k < det_files.size(); ++k) {
    const auto& [name, field] = det_files[k];
    const std::string f = (dir / name).string();
    DetectorModel d;
    d.file = name;
    d.threshold = thresholds[k];
    d.graph = from_onnx_bytes(load(name, field), f);
    const std::int64_t steps = b.detector_steps();
    expect_io(d.graph, f, true, kShapInput, {steps, -1, F});
    expect_io(d.graph, f, false, kAttackProb, {-1, 1});
    Value<float> s{{steps, 2, F},
                   std::vector<float>(static_cast<std::size_t>(2 * steps * F), 0.1f)};
    dry_run(d.graph, f, {{kShapInput, s}}, {{kAttackProb, {2, 1}}});
    b.detectors.push_back(std::move(d));
  }
  if (b.format_version == 1) {
    // Format 1 held one background (agent 1's features) for every agent:
    // read it as each agent's, so older bundles still load, and say so.
    const json& bg = r.at(m, "shap_background", "");
    const std::string name = r.get<std::string>(bg, "file", "shap_background.", "a file name");
    const Background shared = background_from(
        (dir / name).string(), load(name, "shap_background.file"), static_cast<int>(F));
    for (AgentModel& a : b.agents) {
      a.background_file = background_file_name(a.index);  // the name write_bundle gives it
      a.background = shared;
    }
    spdlog::warn(
        "{}: bundle format 1 has one DeepSHAP background (agent 1's features) for all agents; "
        "agents 2.. are explained against it too. Rewrite the bundle as format 2 with a "
        "background per agent.",
        mfile);
  }
  for (const auto& [name, hash] : b.file_sha256)
    if (!bytes.count(name)) r.fail("files", name + " is hashed but not used by any network");
  return b;
}

Bundle make_random_bundle(const ArchSpec& arch, std::uint64_t seed, int agents,
                          int background_samples, const std::vector<int>& frame_gap_steps,
                          bool per_agent_detectors, bool detectors_read_change) {
  arch.validate();
  Rng rng(seed);
  Bundle b;
  b.arch = arch;
  b.detector_reads_change = detectors_read_change;
  const auto bands = default_bands(400.0, 30.0, agents);
  std::vector<Actor<float>> actors;
  for (int k = 1; k <= agents; ++k) {
    Actor<float> actor(arch);
    actor.init(rng);
    actors.push_back(actor);
    AgentModel a;
    a.index = k;
    a.band = bands[static_cast<std::size_t>(k - 1)];
    if (static_cast<std::size_t>(k) <= frame_gap_steps.size())
      a.frame_gap_steps = frame_gap_steps[static_cast<std::size_t>(k - 1)];
    a.file = "agent" + std::to_string(k) + ".onnx";
    a.graph = agent_graph(actor, arch, "agent" + std::to_string(k));
    b.agents.push_back(std::move(a));
  }
  // Detector 1 draws where the single detector always drew, so a bundle
  // with per-agent detectors has the same agents and backgrounds.
  const std::size_t count = per_agent_detectors ? static_cast<std::size_t>(agents) : 1;
  const auto add_detector = [&](std::size_t k) {
    Detector<float> det(arch);
    det.init(rng);
    const std::string name = detector_name(k, count);
    b.detectors.push_back({name + ".onnx", detector_graph(det, name, b.detector_steps())});
  };
  b.detectors.clear();
  add_detector(0);
  Mat<float> ft(arch.frame_size(), background_samples), fp(arch.frame_size(), background_samples);
  for (Eigen::Index i = 0; i < ft.size(); ++i) {
    ft.data()[i] = static_cast<float>(rng.uniform());
    fp.data()[i] = static_cast<float>(rng.uniform());
  }
  for (std::size_t k = 0; k < actors.size(); ++k) {
    typename Actor<float>::Pass p;
    actors[k].forward(ft, fp, p);
    b.agents[k].background_file = background_file_name(b.agents[k].index);
    b.agents[k].background = uniform_background(p.features.cast<double>());
  }
  for (std::size_t k = 1; k < count; ++k) add_detector(k);
  b.action_scaling = {4000.0, 13258.0};
  b.training.command = "random initialisation (make_random_bundle), seed " + std::to_string(seed);
  b.training.seed = seed;
  b.scenario_sha256 = "";
  return b;
}

}  // namespace jezero::nn
