// jezero bench infer: generated fixed point beside the float peers.
#include "app/bench_infer.hpp"

#include <fmt/core.h>
#include <sched.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/dnn.hpp>
#include <thread>

#include "app/flight_inputs.hpp"
#include "codegen/codegen.hpp"
#include "common/atomic_file.hpp"
#include "common/input_error.hpp"
#include "nn/bundle.hpp"
#include "nn/deepshap.hpp"
#include "nn/export.hpp"
#include "nn/frame_input.hpp"
#include "nn/onnx_io.hpp"
#include "target/host/process.hpp"
#include "target/host/run.hpp"
#include "trainer/attack_flight.hpp"
#include "trainer/shap_dataset.hpp"

#if defined(__x86_64__)
#include <x86intrin.h>
#endif

namespace jezero::app {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

struct InferOptions {
  std::string bundle;
  std::string out;
  std::string generated;
  FlightInputOptions inputs;
  int repeat = 5;
  int core = 0;
  int shap_inputs = 30;  // explained inputs per agent and background
  std::vector<int> summaries = {256, 64, 16};
  int background = 1000;
  std::vector<std::string> mcu = {"cortex-m4", "cortex-m7"};
  std::uint64_t kmeans_seed = 5;
  std::string data;             // a SHAP data set folder: the detector's accuracy per background
  int accuracy_samples = 1000;  // test frames per agent scored against each background
};

// The detector's test accuracy on `agent`'s test frames of the data set when
// their SHAP matrices are recomputed against `bg` (the data set keeps each
// frame's raw features): what a smaller background costs the detector.
class AccuracyProbe {
 public:
  AccuracyProbe() = default;
  // Picks each agent's test frames once, evenly over them, at most `samples`.
  AccuracyProbe(const trainer::ShapDataset& data, trainer::DetectorMonitor& monitor, int samples)
      : data_(&data), monitor_(&monitor) {
    std::map<int, std::vector<std::size_t>> test;
    for (std::size_t i = 0; i < data.size(); ++i)
      if (data.split[i] == trainer::kSplitTest) test[data.agent[i]].push_back(i);
    for (const auto& [agent, all] : test) {
      const std::size_t n = std::min<std::size_t>(all.size(), static_cast<std::size_t>(samples));
      std::vector<std::size_t>& picked = frames_[agent];
      for (std::size_t j = 0; j < n; ++j) picked.push_back(all[j * all.size() / n]);
    }
  }
  bool active() const { return data_ != nullptr; }
  nlohmann::json operator()(int agent, const nn::Mlp<double>& head,
                            const nn::Background& bg) const {
    const auto it = frames_.find(agent);
    if (it == frames_.end()) return nullptr;
    const auto F = static_cast<Eigen::Index>(data_->features);
    int correct = 0;
    for (const std::size_t i : it->second) {
      nn::Vec<double> x(F);
      for (Eigen::Index f = 0; f < F; ++f)
        x(f) = data_->raw[i * static_cast<std::size_t>(F) + static_cast<std::size_t>(f)];
      const nn::Mat<float> shap = nn::deep_shap(head, x, bg).cast<float>();
      nn::Mat<float> previous = shap;
      if (monitor_->reads_change() && data_->has_previous()) {
        for (Eigen::Index f = 0; f < F; ++f)
          x(f) = data_->raw_prev[i * static_cast<std::size_t>(F) + static_cast<std::size_t>(f)];
        previous = nn::deep_shap(head, x, bg).cast<float>();
      }
      const bool flagged = monitor_->p_attack(agent, shap, previous) > monitor_->threshold(agent);
      correct += flagged == (data_->attacked[i] != 0);
    }
    const std::size_t n = it->second.size();
    return {{"accuracy", static_cast<double>(correct) / static_cast<double>(n)},
            {"accuracy_frames", n}};
  }

 private:
  const trainer::ShapDataset* data_ = nullptr;
  trainer::DetectorMonitor* monitor_ = nullptr;
  std::map<int, std::vector<std::size_t>> frames_;  // per agent: the test frames scored
};

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v[v.size() / 2];
}

template <class F>
double time_ns(F&& f) {
  const auto t0 = Clock::now();
  f();
  return std::chrono::duration<double, std::nano>(Clock::now() - t0).count();
}

// TSC ticks per ns against the steady clock (x86-64); 0 elsewhere.
double tsc_ghz() {
#if defined(__x86_64__)
  const auto t0 = Clock::now();
  const unsigned long long c0 = __rdtsc();
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  const unsigned long long c1 = __rdtsc();
  const double ns = std::chrono::duration<double, std::nano>(Clock::now() - t0).count();
  return static_cast<double>(c1 - c0) / ns;
#else
  return 0.0;
#endif
}

// k-means summary of a background (cv::kmeans), weights = cluster shares.
nn::Background kmeans_summary(const nn::Mat<double>& samples, int k, std::uint64_t seed) {
  const int n = static_cast<int>(samples.cols()), f = static_cast<int>(samples.rows());
  cv::Mat data(n, f, CV_32F);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < f; ++j) data.at<float>(i, j) = static_cast<float>(samples(j, i));
  cv::Mat labels, centres;
  cv::theRNG().state = seed;
  cv::kmeans(data, k, labels,
             cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 100, 1e-6), 3,
             cv::KMEANS_PP_CENTERS, centres);
  nn::Background bg;
  bg.features.resize(f, k);
  bg.weights.assign(static_cast<std::size_t>(k), 0.0);
  for (int c = 0; c < k; ++c)
    for (int j = 0; j < f; ++j) bg.features(j, c) = centres.at<float>(c, j);
  for (int i = 0; i < n; ++i) bg.weights[static_cast<std::size_t>(labels.at<int>(i))] += 1.0 / n;
  bg.summary = true;
  return bg;
}

void run_infer(const InferOptions& o) {
  if (o.core >= 0) {
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(o.core, &set);
    if (sched_setaffinity(0, sizeof set, &set) != 0)
      spdlog::warn("could not pin to core {}", o.core);
  }
  cv::setNumThreads(1);
  const nn::Bundle b = nn::read_bundle(o.bundle);
  const FlightInputs fi = flight_inputs(o.inputs, b, o.bundle);
  const fs::path out = fs::absolute(o.out);
  fs::path gen = o.generated;
  if (gen.empty()) {
    gen = out / "generated";
    const auto cal =
        verify::calibration_from(fi.flown, b, static_cast<int>(fi.clean.size()), fi.flown_source);
    codegen::write_generated(codegen::generate(fs::path(o.bundle), cal.frames, cal.note), gen);
  }
  wcet::WcetOptions w;
  w.root = fs::absolute(JEZERO_SOURCE_DIR);
  w.generated_dir = fs::absolute(gen);
  w.out_dir = out;
  w.mcu_inputs = fi.mcu_records;
  const fs::path host = wcet::build_host_harness(w);
  const fs::path inputs = out / "work" / "bench_inputs.bin";
  const auto frame_bytes = static_cast<std::uint32_t>(fi.records.front().frame_t.size());
  write_file_atomic(inputs, wcet::inputs_bytes(fi.records, frame_bytes));

  // 1. The generated code (its own process, same core): as the flight flags
  // build it, and for this machine's vector units.
  const fs::path host_native = wcet::build_host_harness(w, true);
  const auto time_fixed = [&](const fs::path& dir) {
    return nlohmann::json::parse(
        wcet::run_checked({(dir / "wcet_bench").string(), inputs.string(), std::to_string(o.repeat),
                           std::to_string(o.core)},
                          "wcet_bench"));
  };
  spdlog::info("timing the generated code");
  const nlohmann::json fixed = time_fixed(host);
  const nlohmann::json fixed_native = time_fixed(host_native);

  // 2. Eigen float and 3. OpenCV DNN, on the same records.
  const int px = b.arch.image_px, fs_ = b.arch.frame_size(), F = b.arch.features(),
            A = b.arch.actions;
  nlohmann::json nets = nlohmann::json::array();
  std::vector<nn::Mat<double>> feature_pool(b.agents.size());
  for (const auto& agent : b.agents) {
    // The band's networks: the agent's own and an ensemble's draws, all
    // timed on each frame, as gnc_step runs them.
    std::vector<nn::Actor<float>> actors;
    std::vector<cv::dnn::Net> cv_nets;
    std::int64_t macs = 0;
    const auto add = [&](const nn::Graph& g, const std::string& name) {
      const std::string file = (fs::path(o.bundle) / name).string();
      actors.push_back(nn::actor_from_graph(g, b.arch, file));
      cv_nets.push_back(cv::dnn::readNetFromONNX(file));
      macs += actors.back().flight_macs();
    };
    add(agent.graph, agent.file);
    for (const nn::EnsembleMember& d : agent.ensemble) add(d.graph, d.file);
    std::vector<float> ft(static_cast<std::size_t>(fs_)), fp(static_cast<std::size_t>(fs_));
    std::vector<float> feat(static_cast<std::size_t>(F)), act(static_cast<std::size_t>(A));
    std::vector<double> eigen_ns, cv_ns;
    const int dims[4] = {1, 3, px, px};
    cv::Mat bt(4, dims, CV_32F), bp(4, dims, CV_32F);
    std::vector<std::vector<double>> pool;
    for (int rep = 0; rep < o.repeat; ++rep) {
      for (const auto& r : fi.records) {
        nn::frame_hwc_to_chw(r.frame_t.data(), px, ft.data());
        nn::frame_hwc_to_chw(r.frame_prev.data(), px, fp.data());
        double e = time_ns([&] { actors[0].act(ft.data(), fp.data(), feat.data(), act.data()); });
        if (rep == 0)
          pool.emplace_back(feat.begin(), feat.end());  // agent k's features on every frame
        if (r.agent != agent.index) continue;
        std::vector<float> draw_feat(feat.size()), draw_act(act.size());
        for (std::size_t d = 1; d < actors.size(); ++d)
          e += time_ns(
              [&] { actors[d].act(ft.data(), fp.data(), draw_feat.data(), draw_act.data()); });
        eigen_ns.push_back(e);
        std::copy(ft.begin(), ft.end(), bt.ptr<float>());
        std::copy(fp.begin(), fp.end(), bp.ptr<float>());
        double c = 0.0;
        for (cv::dnn::Net& net : cv_nets)
          c += time_ns([&] {
            net.setInput(bt, nn::kFrameT);
            net.setInput(bp, nn::kFramePrev);
            std::vector<cv::Mat> outs;
            net.forward(outs, std::vector<cv::String>{nn::kFeatures, nn::kActions});
          });
        cv_ns.push_back(c);
      }
    }
    nn::Mat<double>& P = feature_pool[static_cast<std::size_t>(agent.index - 1)];
    P.resize(F, static_cast<int>(pool.size()));
    for (int i = 0; i < P.cols(); ++i)
      for (int j = 0; j < F; ++j)
        P(j, i) = pool[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)];
    const std::string k = std::to_string(agent.index);
    nets.push_back(
        {{"network",
          actors.size() == 1
              ? "agent" + k + " (extractor + actor head)"
              : fmt::format("agent{} (ensemble of {} extractors + actor heads)", k, actors.size())},
         {"macs", macs},
         {"fixed_ns", fixed["gnc"][k]["median_ns"]},
         {"fixed_native_ns", fixed_native["gnc"][k]["median_ns"]},
         {"eigen_ns", median(eigen_ns)},
         {"opencv_ns", median(cv_ns)},
         {"agent", agent.index}});
  }
  {
    // Every detector of a bundle has the same shape, so one times them all.
    const nn::DetectorModel& dm = b.detectors.front();
    const std::string file = (fs::path(o.bundle) / dm.file).string();
    nn::Detector<float> det = nn::detector_from_graph(dm.graph, b.arch, file);
    // OpenCV 4.6 needs the batch fixed (tests/nn/test_opencv_dnn.cpp).
    nn::Graph fixed_batch = dm.graph;
    fixed_batch.inputs[0].shape = {3, 1, F};
    const std::string bytes = nn::to_onnx_bytes(fixed_batch);
    cv::dnn::Net net = cv::dnn::readNetFromONNX(bytes.data(), bytes.size());
    typename nn::Detector<float>::Pass pass;
    nn::Mat<float> s = nn::Mat<float>::Constant(3 * F, 1, 0.01f);
    const int dims[3] = {3, 1, F};
    cv::Mat blob(3, dims, CV_32F, cv::Scalar(0.01));
    std::vector<double> eigen_ns, cv_ns;
    for (int i = 0; i < o.repeat * static_cast<int>(fi.records.size()); ++i) {
      eigen_ns.push_back(time_ns([&] { det.forward(s, pass); }));
      cv_ns.push_back(time_ns([&] {
        net.setInput(blob, nn::kShapInput);
        net.forward(nn::kAttackProb);
      }));
    }
    nets.push_back({{"network", "detector (LSTM + dense)"},
                    {"macs", det.macs()},
                    {"fixed_ns", fixed["detector"]["median_ns"]},
                    {"fixed_native_ns", fixed_native["detector"]["median_ns"]},
                    {"eigen_ns", median(eigen_ns)},
                    {"opencv_ns", median(cv_ns)},
                    {"agent", 0}});
  }

  // 4. Cortex-M instruction counts of the GNC step, per agent.
  std::map<std::string, std::map<int, double>> mcu_insns;
  for (const auto& m : o.mcu) {
    const nlohmann::json r = wcet::measure_mcu(w, {m, m});
    for (const auto& rec : r["records"])
      mcu_insns[m][rec["agent"].get<int>()] =
          std::max(mcu_insns[m][rec["agent"].get<int>()], rec["gnc_instructions"].get<double>());
  }
  const double ghz = tsc_ghz();
  for (auto& n : nets) {
    const double macs = n["macs"].get<double>(), fx = n["fixed_ns"].get<double>();
    n["eigen_over_fixed"] = n["eigen_ns"].get<double>() / fx;
    n["opencv_over_fixed"] = n["opencv_ns"].get<double>() / fx;
    n["opencv_over_fixed_native"] =
        n["opencv_ns"].get<double>() / n["fixed_native_ns"].get<double>();
    n["host_cycles_per_mac"] = ghz > 0 ? fx * ghz / macs : 0.0;
    for (const auto& [m, per_agent] : mcu_insns)
      if (per_agent.count(n["agent"].get<int>()))
        n[m + "_instructions_per_mac"] = per_agent.at(n["agent"].get<int>()) / macs;
  }

  // 5. DeepSHAP against the background size (float, nn::deep_shap) beside
  // the generated shap_step at the bundle's background.
  nlohmann::json shap = nlohmann::json::array();
  trainer::ShapDataset data;
  std::unique_ptr<trainer::DetectorMonitor> monitor;
  AccuracyProbe accuracy;
  if (!o.data.empty()) {
    data = trainer::read_shap_file(fs::path(o.data) / "dataset.bin");
    if (data.features != b.arch.features() || data.actions != b.arch.actions)
      throw InputError((fs::path(o.data) / "dataset.bin").string(), "",
                       fmt::format("holds {} x {} SHAP matrices, the bundle's are {} x {}",
                                   data.actions, data.features, b.arch.actions, b.arch.features()));
    monitor = std::make_unique<trainer::DetectorMonitor>(b);
    accuracy = AccuracyProbe(data, *monitor, o.accuracy_samples);
  }
  // kBackground of the generated code: one count per agent (an int before).
  auto fixed_bg = [&fixed](int agent) {
    const nlohmann::json& n = fixed["background"];
    return n.is_array() ? n.at(static_cast<std::size_t>(agent - 1)).get<int>() : n.get<int>();
  };
  for (const auto& agent : b.agents) {
    const std::string file = (fs::path(o.bundle) / agent.file).string();
    const nn::Mlp<double> head = nn::actor_head_from_graph(agent.graph, file);
    // Explained inputs: the agent's features on the records; backgrounds:
    // the bundle's own (the states the agent was explained against).
    const nn::Mat<double>& P = feature_pool[static_cast<std::size_t>(agent.index - 1)];
    const nn::Mat<double>& pool = agent.background.size() >= 2 ? agent.background.features : P;
    const int n_full = std::min<int>(o.background, static_cast<int>(pool.cols()));
    const nn::Mat<double> full = pool.leftCols(n_full);
    std::vector<std::pair<std::string, nn::Background>> bgs = {
        {fmt::format("{} samples", n_full), nn::uniform_background(full)}};
    for (int k : o.summaries)
      if (k < n_full)
        bgs.emplace_back(fmt::format("k-means {}", k), kmeans_summary(full, k, o.kmeans_seed));
    const std::string k = std::to_string(agent.index);
    for (const auto& [name, bg] : bgs) {
      std::vector<double> ns;
      for (int i = 0; i < o.shap_inputs; ++i) {
        const nn::Vec<double> x = P.col((i * 7919) % P.cols());
        ns.push_back(time_ns([&] { (void)nn::deep_shap(head, x, bg); }));
      }
      nlohmann::json row = {{"agent", agent.index},
                            {"background", name},
                            {"size", bg.size()},
                            {"float_deepshap_ns", median(ns)},
                            {"accuracy", nullptr}};
      if (accuracy.active()) {
        const nlohmann::json a = accuracy(agent.index, head, bg);
        if (!a.is_null()) row.update(a);
      }
      shap.push_back(row);
    }
    shap.push_back({{"agent", agent.index},
                    {"background", fmt::format("generated shap_step ({})", fixed_bg(agent.index))},
                    {"size", fixed_bg(agent.index)},
                    {"fixed_shap_ns", fixed["shap"][k]["median_ns"]},
                    {"accuracy", nullptr}});
  }

  nlohmann::json j = {
      {"bundle", o.bundle},
      {"core", o.core},
      {"inputs", fi.note},
      {"records", fi.records.size()},
      {"repeat", o.repeat},
      {"tsc_ghz", ghz},
      {"networks", nets},
      {"deepshap", shap},
      {"anchor",
       "X-CUBE-AI on Cortex-M7: about 1.2 cycles per MAC end to end on MLPerf Tiny ResNet-8"},
      {"accuracy_note",
       o.data.empty()
           ? "no --data: detector accuracy per background not measured"
           : fmt::format("the bundle's detector on up to {} test frames per agent of {}, "
                         "their SHAP recomputed from the stored features against each "
                         "background",
                         o.accuracy_samples, o.data)}};
  std::string md = "# jezero bench infer\n\n";
  md +=
      fmt::format("Bundle `{}`; {} records ({}), {} passes, pinned to core {}; TSC {:.3f} GHz.\n\n",
                  o.bundle, fi.records.size(), fi.note, o.repeat, o.core, ghz);
  md +=
      "| network | MACs | generated fixed (us) | generated fixed, -O3 -march=native (us) | Eigen "
      "float (us) | OpenCV DNN (us) | Eigen / fixed | OpenCV / fixed | OpenCV / fixed native | "
      "host cycles/MAC |";
  for (const auto& m : o.mcu) md += " " + m + " instructions/MAC |";
  md += "\n|---|---|---|---|---|---|---|---|---|---|";
  for (std::size_t i = 0; i < o.mcu.size(); ++i) md += "---|";
  md += "\n";
  for (const auto& n : nets) {
    md += fmt::format(
        "| {} | {} | {:.1f} | {:.1f} | {:.1f} | {:.1f} | {:.2f} | {:.2f} | {:.2f} | {:.2f} |",
        n["network"].get<std::string>(), n["macs"].get<long>(), n["fixed_ns"].get<double>() / 1e3,
        n["fixed_native_ns"].get<double>() / 1e3, n["eigen_ns"].get<double>() / 1e3,
        n["opencv_ns"].get<double>() / 1e3, n["eigen_over_fixed"].get<double>(),
        n["opencv_over_fixed"].get<double>(), n["opencv_over_fixed_native"].get<double>(),
        n["host_cycles_per_mac"].get<double>());
    for (const auto& m : o.mcu)
      md += n.contains(m + "_instructions_per_mac")
                ? fmt::format(" {:.2f} |", n[m + "_instructions_per_mac"].get<double>())
                : " - |";
    md += "\n";
  }
  md +=
      "\nGenerated fixed: the flight flags (-O2, generic x86-64: SSE2), as WCET builds it; the "
      "native column is the same code at -O3 -march=native, the vector units OpenCV and Eigen "
      "use on this machine, and so the comparison with them. Every network is timed in a loop "
      "of its own (medians per call, batch 1), the peers as the generated code; the flight "
      "pattern with cold caches is `jezero wcet`'s. Host cycles/MAC: the flight-flag build. "
      "Anchor: X-CUBE-AI on Cortex-M7, about 1.2 cycles per MAC end to end (MLPerf Tiny "
      "ResNet-8). QEMU counts instructions, not cycles.\n\n";
  md +=
      "## DeepSHAP cost against background size\n\n| agent | background | size | float DeepSHAP "
      "(us) | generated shap_step (us) | detector accuracy |\n|---|---|---|---|---|---|\n";
  for (const auto& s : shap)
    md += fmt::format("| {} | {} | {} | {} | {} | {} |\n", s["agent"].get<int>(),
                      s["background"].get<std::string>(), s["size"].get<int>(),
                      s.contains("float_deepshap_ns")
                          ? fmt::format("{:.1f}", s["float_deepshap_ns"].get<double>() / 1e3)
                          : "-",
                      s.contains("fixed_shap_ns")
                          ? fmt::format("{:.1f}", s["fixed_shap_ns"].get<double>() / 1e3)
                          : "-",
                      s["accuracy"].is_null()
                          ? std::string("-")
                          : fmt::format("{:.2f} % ({} frames)", 100 * s["accuracy"].get<double>(),
                                        s["accuracy_frames"].get<int>()));
  md +=
      "\nBackgrounds are the bundle's own (its first `--background` samples and their k-means "
      "summaries). Detector accuracy (with `--data`): " +
      j["accuracy_note"].get<std::string>() + ".\n";
  write_file_atomic(out / "bench_infer.json", j.dump(1) + "\n");
  write_file_atomic(out / "bench_infer.md", md);
  for (const auto& n : nets)
    spdlog::info(
        "{}: fixed {:.1f} us, Eigen {:.1f} us ({:.2f}x), OpenCV {:.1f} us ({:.2f}x), {:.2f} host "
        "cycles/MAC",
        n["network"].get<std::string>(), n["fixed_ns"].get<double>() / 1e3,
        n["eigen_ns"].get<double>() / 1e3, n["eigen_over_fixed"].get<double>(),
        n["opencv_ns"].get<double>() / 1e3, n["opencv_over_fixed"].get<double>(),
        n["host_cycles_per_mac"].get<double>());
  spdlog::info("wrote {}/bench_infer.md and bench_infer.json", o.out);
}

}  // namespace

void register_bench_infer(CLI::App& bench) {
  auto o = std::make_shared<InferOptions>();
  o->inputs.per_agent = 20;
  CLI::App* c = bench.add_subcommand(
      "infer", "batch-1 latency: generated fixed point vs Eigen float vs OpenCV DNN");
  c->add_option("bundle", o->bundle, "model bundle folder")->required();
  c->add_option("--out", o->out, "output folder (bench_infer.md, bench_infer.json)")->required();
  c->add_option("--generated", o->generated, "use this codegen output instead of generating");
  add_flight_input_options(*c, o->inputs);
  c->add_option("--repeat", o->repeat, "passes over the records")
      ->check(CLI::Range(1, 10000))
      ->capture_default_str();
  c->add_option("--core", o->core, "core to pin to (-1: no pinning)")->capture_default_str();
  c->add_option("--background", o->background, "DeepSHAP background samples (the paper's 1000)")
      ->check(CLI::Range(2, 100000))
      ->capture_default_str();
  c->add_option("--summaries", o->summaries, "k-means summary sizes")->capture_default_str();
  c->add_option("--shap-inputs", o->shap_inputs, "explained inputs per agent and background")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  c->add_option("--data", o->data,
                "SHAP data set folder (jezero train-detector --data): the detector's accuracy "
                "with each background");
  c->add_option("--accuracy-frames", o->accuracy_samples, "test frames per agent for it")
      ->check(CLI::Range(1, 1000000))
      ->capture_default_str();
  c->add_option("--mcu", o->mcu, "Cortex-M images for instructions per MAC (none: --mcu '')")
      ->capture_default_str();
  c->callback([o] {
    o->mcu.erase(std::remove(o->mcu.begin(), o->mcu.end(), std::string()), o->mcu.end());
    run_infer(*o);
  });
}

}  // namespace jezero::app
