// jezero explain BUNDLE --frame-t NOW.png --frame-prev BEFORE.png: the 3 x 16
// DeepSHAP matrix of an agent for one frame pair (paper Sec. 3.4.1), with
// the detector's verdict, as a table and optionally as JSON.
#include <fmt/core.h>
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>

#include "app/commands.hpp"
#include "common/atomic_file.hpp"
#include "common/input_error.hpp"
#include "nn/bundle.hpp"
#include "nn/deepshap.hpp"
#include "nn/export.hpp"
#include "nn/frame_input.hpp"
#include "nn/networks.hpp"
#include "nn/runner.hpp"
#include "nn/tensor.hpp"
#include "sim/camera.hpp"
#include "sim/episode.hpp"
#include "sim/scenario.hpp"
#include "sim/terrain.hpp"

namespace jezero::app {
namespace {

struct ExplainOptions {
  std::string bundle;
  std::string frame_t, frame_prev;
  int agent = 0;              // 0: by altitude with --state, else 1
  std::vector<double> state;  // x, y, z [, vx, vy, vz]: frames rendered by the simulator
  std::string scenario = "configs/jezero.toml";
  std::string json;
};

// A camera frame (HWC RGB uint8) -> [1, 3, px, px] in [0, 1].
nn::Value<double> frame_value(const cv::Mat& rgb, int px) {
  nn::Value<double> v{{1, 3, px, px}, std::vector<double>(static_cast<std::size_t>(3 * px * px))};
  nn::frame_hwc_to_chw(rgb.ptr<std::uint8_t>(), px, v.data.data());
  return v;
}

// PNG (any depth OpenCV reads as 8-bit) -> [1, 3, px, px] RGB in [0, 1].
nn::Value<double> load_frame(const std::string& path, int px) {
  cv::Mat bgr = cv::imread(path, cv::IMREAD_COLOR);
  if (bgr.empty()) throw InputError(path, "", "cannot read the image (missing or not an image)");
  if (bgr.rows != px || bgr.cols != px)
    throw InputError(
        path, "",
        fmt::format("image is {}x{}, the bundle expects {}x{}", bgr.cols, bgr.rows, px, px));
  cv::Mat rgb;
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  return frame_value(rgb, px);
}

void run_explain(ExplainOptions o) {
  const nn::Bundle b = nn::read_bundle(o.bundle);
  const int px = b.arch.image_px;
  nn::Value<double> ft, fp;
  if (!o.state.empty()) {
    // The simulator's camera at the state, and the agent's frame gap earlier
    // flown back along the velocity (a hovering lander when none is given).
    if (o.state.size() != 3 && o.state.size() != 6)
      throw InputError("--state", "", "expected X,Y,Z or X,Y,Z,VX,VY,VZ (m, m/s)");
    const sim::Scenario sc = sim::load_scenario(o.scenario);
    if (sc.camera.image_px != px)
      throw InputError(o.scenario, "camera.image_px",
                       fmt::format("the bundle expects {} px frames", px));
    const sim::Terrain terrain = sim::Terrain::from_scenario(sc);
    sim::Camera camera(sc.camera, terrain);
    const Eigen::Vector3d p(o.state[0], o.state[1], o.state[2]);
    const Eigen::Vector3d v = o.state.size() == 6
                                  ? Eigen::Vector3d(o.state[3], o.state[4], o.state[5])
                                  : Eigen::Vector3d::Zero();
    if (o.agent == 0) o.agent = sim::agent_for_altitude(sc.episode, p.z());
    if (o.agent < 1 || o.agent > static_cast<int>(b.agents.size()))
      throw InputError(
          "--agent", "",
          fmt::format("agent {} does not exist (bundle has 1..{})", o.agent, b.agents.size()));
    // The previous frame as the agent pairs it: its frame gap back.
    const double back_s = b.agents[static_cast<std::size_t>(o.agent - 1)].frame_gap_steps *
                          sc.lander.control_period_s;
    cv::Mat now, before;
    camera.render(p, now);
    camera.render(p - v * back_s, before);
    ft = frame_value(now, px);
    fp = frame_value(before, px);
  } else {
    if (o.frame_t.empty() || o.frame_prev.empty())
      throw InputError("--frame-t/--frame-prev", "", "give both frames, or --state");
    ft = load_frame(o.frame_t, px);
    fp = load_frame(o.frame_prev, px);
  }
  if (o.agent == 0) o.agent = 1;
  if (o.agent < 1 || o.agent > static_cast<int>(b.agents.size()))
    throw InputError(
        "--agent", "",
        fmt::format("agent {} does not exist (bundle has 1..{})", o.agent, b.agents.size()));
  const nn::AgentModel& agent = b.agents[static_cast<std::size_t>(o.agent - 1)];
  const auto out =
      nn::Runner<double>(agent.graph, agent.file).run({{nn::kFrameT, ft}, {nn::kFramePrev, fp}});
  const auto& fv = out.at(nn::kFeatures).data;
  const nn::Vec<double> x =
      Eigen::Map<const nn::Vec<double>>(fv.data(), static_cast<Eigen::Index>(fv.size()));
  const nn::Mlp<double> head = nn::actor_head_from_graph(agent.graph, agent.file);
  const nn::Mat<double> phi = nn::deep_shap(head, x, agent.background);
  const nn::Vec<double> fx = nn::head_output(head, x),
                        ef = nn::expected_output(head, agent.background);
  // Detector on the SHAP matrix: [3, 1, F], row k = action k; a detector
  // that reads the change too gets 3 more rows, zero: one frame pair has no
  // step before (as at a descent's first step).
  const int F = static_cast<int>(phi.cols());
  nn::Value<double> s{
      {b.detector_steps(), 1, F},
      nn::detector_input(nn::row_major<double>(phi), nullptr, b.detector_reads_change)};
  const nn::DetectorModel& det = b.detector_of(o.agent);
  const double p_attack = nn::Runner<double>(det.graph, det.file)
                              .run({{nn::kShapInput, s}})
                              .at(nn::kAttackProb)
                              .data[0];

  fmt::print("agent {} DeepSHAP ({} background samples{})\n", o.agent, agent.background.size(),
             agent.background.summary ? ", weighted" : "");
  fmt::print("{:>8}", "feature");
  for (int i = 0; i < F; ++i) fmt::print(" {:>10}", i);
  fmt::print(" | {:>10} {:>9} {:>9}\n", "sum", "f(x)", "E[f(b)]");
  const char* names[] = {"a0 (Fx)", "a1 (Fy)", "a2 (Fz)"};
  for (int k = 0; k < static_cast<int>(phi.rows()); ++k) {
    fmt::print("{:>8}", k < 3 ? names[k] : "a?");
    for (int i = 0; i < F; ++i) fmt::print(" {:>10.3e}", phi(k, i));
    fmt::print(" | {:>10.3e} {:>9.5f} {:>9.5f}\n", phi.row(k).sum(), fx(k), ef(k));
  }
  fmt::print("{:>8}", "x");
  for (int i = 0; i < F; ++i) fmt::print(" {:>10.3e}", x(i));
  fmt::print("\ndetector ({}): P(attack) = {:.4f} -> {}\n", det.file, p_attack,
             p_attack > det.threshold ? "ATTACK" : "clean");
  if (!o.json.empty()) {
    nlohmann::json j;
    j["bundle"] = o.bundle;
    j["agent"] = o.agent;
    if (o.state.empty()) {
      j["frame_t"] = o.frame_t;
      j["frame_prev"] = o.frame_prev;
    } else {
      j["state"] = o.state;
    }
    j["features"] = std::vector<double>(x.data(), x.data() + x.size());
    for (int k = 0; k < static_cast<int>(phi.rows()); ++k) {
      std::vector<double> row(static_cast<std::size_t>(F));
      for (int i = 0; i < F; ++i) row[static_cast<std::size_t>(i)] = phi(k, i);
      j["shap"].push_back(row);
    }
    j["actions"] = std::vector<double>(fx.data(), fx.data() + fx.size());
    j["expected_actions"] = std::vector<double>(ef.data(), ef.data() + ef.size());
    j["p_attack"] = p_attack;
    j["threshold"] = det.threshold;
    j["attack"] = p_attack > det.threshold;
    write_file_atomic(o.json, j.dump(2) + "\n");
    spdlog::info("wrote {}", o.json);
  }
}

}  // namespace

void register_explain(CLI::App& app) {
  auto o = std::make_shared<ExplainOptions>();
  CLI::App* cmd =
      app.add_subcommand("explain", "DeepSHAP matrix (3 actions x 16 features) of a frame pair");
  cmd->add_option("bundle", o->bundle, "model bundle folder")->required();
  cmd->add_option("--frame-t", o->frame_t, "current frame, PNG, RGB, image_px square");
  cmd->add_option("--frame-prev", o->frame_prev,
                  "the frame the agent pairs with it (its frame_gap_steps earlier), PNG");
  cmd->add_option("--state", o->state,
                  "instead of frames: X,Y,Z[,VX,VY,VZ] (m, m/s); the simulator renders both")
      ->delimiter(',');
  cmd->add_option("--scenario", o->scenario, "scenario for --state")->capture_default_str();
  cmd->add_option("--agent", o->agent,
                  "agent index (1 flies highest; default: by altitude with --state, else 1)");
  cmd->add_option("--json", o->json, "also write the matrix as JSON here");
  cmd->callback([o] { run_explain(*o); });
}

}  // namespace jezero::app
