// The SHAP explainer, the data set file, the detector's training, metrics
// and export (trainer/shap_*.hpp, trainer/detector_training.hpp), and the
// bundle's agents as the attacked flights load them (trainer/attack_flight.hpp).
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <memory>
#include <vector>

#include "common/input_error.hpp"
#include "common/rng.hpp"
#include "nn/bundle.hpp"
#include "nn/deepshap.hpp"
#include "nn/export.hpp"
#include "sim/landing_env.hpp"
#include "sim/scenario.hpp"
#include "sim/terrain.hpp"
#include "trainer/attack_flight.hpp"
#include "trainer/attack_tamper.hpp"
#include "trainer/detector_training.hpp"
#include "trainer/shap_dataset.hpp"
#include "trainer/shap_explainer.hpp"

namespace jezero::trainer {
namespace {

std::filesystem::path temp_dir(const std::string& name) {
  const auto d = std::filesystem::temp_directory_path() /
                 ("jezero_tests_" + std::to_string(::getpid())) / name;
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

TEST(ShapExplainer, MatchesTheDeepShapReference) {
  nn::Mlp<double> head({6, 9, 7, 3}, {nn::Act::LeakyRelu, nn::Act::LeakyRelu, nn::Act::Tanh});
  Rng rng(4);
  head.init(rng);
  nn::Mat<double> samples(6, 50);
  for (Eigen::Index i = 0; i < samples.size(); ++i) samples.data()[i] = rng.uniform(-2, 2);
  const nn::Background bg = nn::uniform_background(samples);
  ShapExplainer fast(head, bg);
  for (int k = 0; k < 5; ++k) {
    nn::Vec<double> x(6);
    for (Eigen::Index i = 0; i < 6; ++i) x(i) = rng.uniform(-2, 2);
    const nn::Vec<float> xf = x.cast<float>();
    const nn::Mat<double> ref = nn::deep_shap(head, xf.cast<double>(), bg);
    const nn::Mat<float>& phi = fast.explain(xf.data());
    ASSERT_EQ(phi.rows(), 3);
    ASSERT_EQ(phi.cols(), 6);
    for (Eigen::Index i = 0; i < phi.size(); ++i)
      EXPECT_NEAR(phi.data()[i], ref.data()[i], 1e-4 * (1 + std::abs(ref.data()[i])));
    // Efficiency: each action's values sum to f(x) - E[f(b)].
    const nn::Vec<double> gap =
        nn::head_output(head, xf.cast<double>()) - nn::expected_output(head, bg);
    for (int a = 0; a < 3; ++a) EXPECT_NEAR(phi.row(a).sum(), gap(a), 1e-4);
  }
}

TEST(BinaryMetrics, HandComputed) {
  // Positives score 0.9 and 0.3, negatives 0.8 and 0.1: 3 of 4 pairs ordered.
  const BinaryMetrics m = binary_metrics({0.9f, 0.8f, 0.3f, 0.1f}, {1, 0, 1, 0}, 0.5);
  EXPECT_DOUBLE_EQ(m.auroc, 0.75);
  EXPECT_DOUBLE_EQ(m.accuracy, 0.5);
  EXPECT_DOUBLE_EQ(m.tpr, 0.5);
  EXPECT_DOUBLE_EQ(m.fpr, 0.5);
  EXPECT_DOUBLE_EQ(m.tpr_at_1pct_fpr, 0.5);  // above 0.8 only the 0.9 positive
  const BinaryMetrics perfect = binary_metrics({0.9f, 0.7f, 0.2f}, {1, 1, 0}, 0.5);
  // Each frame at its own detector's threshold: only the ROC stays.
  const BinaryMetrics own =
      binary_metrics({0.9f, 0.8f, 0.3f, 0.1f}, {1, 0, 1, 0}, {0.5, 0.85, 0.2, 0.5});
  EXPECT_DOUBLE_EQ(own.accuracy, 1.0);
  EXPECT_DOUBLE_EQ(own.auroc, m.auroc);
  EXPECT_THROW(binary_metrics({0.9f}, {1}, std::vector<double>{0.5, 0.5}), std::invalid_argument);
  EXPECT_DOUBLE_EQ(perfect.auroc, 1.0);
  EXPECT_DOUBLE_EQ(perfect.tpr_at_1pct_fpr, 1.0);
  EXPECT_DOUBLE_EQ(perfect.accuracy, 1.0);
}

// Clean matrices around 0, attacked ones shifted on a few features.
ShapDataset synthetic(int n, std::uint64_t seed) {
  ShapDataset d;
  d.features = 4;
  d.actions = 3;
  Rng rng(seed);
  for (int i = 0; i < n; ++i) {
    const bool attack = i % 2 == 1;
    for (int k = 0; k < d.width(); ++k)
      d.shap.push_back(
          static_cast<float>(5.0 * rng.normal() + 100.0 + (attack && k % 4 == 1 ? 12.0 : 0.0)));
    for (int k = 0; k < d.features; ++k) d.raw.push_back(static_cast<float>(rng.normal()));
    // The previous frame: the record before in the same flight, else itself.
    const bool chained = i % 10 != 0;
    const std::size_t from = static_cast<std::size_t>(chained ? i - 1 : i);
    for (int k = 0; k < d.width(); ++k)
      d.shap_prev.push_back(
          d.shap[from * static_cast<std::size_t>(d.width()) + static_cast<std::size_t>(k)]);
    for (int k = 0; k < d.features; ++k)
      d.raw_prev.push_back(
          d.raw[from * static_cast<std::size_t>(d.features) + static_cast<std::size_t>(k)]);
    d.flight.push_back(i / 10);
    d.step.push_back(i % 10);
    d.agent.push_back(1 + i % 3);
    d.attacked.push_back(attack ? 1 : 0);
    d.split.push_back((i / 10) % 5 == 0 ? kSplitTest : kSplitTrain);
    d.benign.push_back(attack       ? kCleanFlight
                       : i % 4 == 0 ? kBenignPerturbation
                       : i % 8 == 2 ? kAfterAttack
                                    : kCleanFlight);
    d.eps_255.push_back(attack ? 5.0f : 0.0f);
  }
  return d;
}

TEST(ShapDatasetFile, RoundTripAndRefusals) {
  const ShapDataset d = synthetic(30, 1);
  const auto dir = temp_dir("shapfile");
  write_shap_file(dir / "d.bin", d);
  const ShapDataset r = read_shap_file(dir / "d.bin");
  EXPECT_EQ(r.shap, d.shap);
  EXPECT_EQ(r.raw, d.raw);
  EXPECT_EQ(r.flight, d.flight);
  EXPECT_EQ(r.split, d.split);
  EXPECT_EQ(r.eps_255, d.eps_255);
  EXPECT_EQ(r.benign, d.benign);
  EXPECT_GT(std::count(r.benign.begin(), r.benign.end(), kBenignPerturbation), 0);
  EXPECT_GT(std::count(r.benign.begin(), r.benign.end(), kAfterAttack), 0);
  std::string bytes;
  {
    std::ifstream in(dir / "d.bin", std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  std::ofstream(dir / "short.bin", std::ios::binary) << bytes.substr(0, bytes.size() - 3);
  EXPECT_THROW(read_shap_file(dir / "short.bin"), InputError);
  std::ofstream(dir / "long.bin", std::ios::binary) << bytes << "x";
  EXPECT_THROW(read_shap_file(dir / "long.bin"), InputError);
  EXPECT_TRUE(r.has_previous());
  EXPECT_EQ(r.shap_prev, d.shap_prev);
  EXPECT_EQ(r.raw_prev, d.raw_prev);
  std::ofstream(dir / "magic.bin", std::ios::binary) << "JZSHAP09" << bytes.substr(8);
  EXPECT_THROW(read_shap_file(dir / "magic.bin"), InputError);
  // Writing needs every record's previous frame.
  ShapDataset no_prev = d;
  no_prev.shap_prev.pop_back();
  EXPECT_THROW(write_shap_file(dir / "x.bin", no_prev), std::invalid_argument);

  // Versions 1 (no benign flag, no previous frame) and 2 (no previous frame):
  // the same records read as benign 0 and without previous frames.
  const std::size_t w = static_cast<std::size_t>(d.width() + d.features);
  const std::size_t record = 28 + 8 * w;
  std::string v1 = "JZSHAP01" + bytes.substr(8, 12), v2 = "JZSHAP02" + bytes.substr(8, 12);
  for (std::size_t i = 0; i < d.size(); ++i) {
    const std::size_t at = 20 + i * record;
    v1 += bytes.substr(at, 20) + bytes.substr(at + 24, 4 + 4 * w);  // drop the flag
    v2 += bytes.substr(at, 28 + 4 * w);
  }
  std::ofstream(dir / "v1.bin", std::ios::binary) << v1;
  std::ofstream(dir / "v2.bin", std::ios::binary) << v2;
  const ShapDataset old = read_shap_file(dir / "v1.bin");
  EXPECT_EQ(old.shap, d.shap);
  EXPECT_EQ(old.split, d.split);
  EXPECT_EQ(old.benign, std::vector<std::int32_t>(d.size(), 0));
  EXPECT_FALSE(old.has_previous());
  const ShapDataset old2 = read_shap_file(dir / "v2.bin");
  EXPECT_EQ(old2.raw, d.raw);
  EXPECT_EQ(old2.benign, d.benign);
  EXPECT_FALSE(old2.has_previous());
  EXPECT_TRUE(old2.shap_prev.empty());
  EXPECT_THROW(detector_inputs(old2, {0, 1}, DetectorInput::kShap, true), std::invalid_argument);

  // An invalid clean kind is refused, naming the record.
  const auto expect_refused = [&](std::size_t at, std::int32_t kind) {
    ShapDataset bad = d;
    bad.benign[at] = kind;
    write_shap_file(dir / "bad.bin", bad);
    try {
      read_shap_file(dir / "bad.bin");
      ADD_FAILURE() << "no error for kind " << kind << " on record " << at;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("record " + std::to_string(at)), std::string::npos)
          << e.what();
    }
  };
  expect_refused(1, kBenignPerturbation);  // frame 1 is attacked
  expect_refused(0, 3);                    // frame 0 is clean: a kind the format does not have
}

// A small detector on the synthetic set, its test split as validation.
struct SmallFit {
  nn::ArchSpec arch;
  DetectorTrainOptions o;
  nn::Mat<float> xf, xv;
  std::vector<float> yf, yv;
  SmallFit() {
    const ShapDataset d = synthetic(1200, 2);
    std::vector<std::size_t> fit, val;
    for (std::size_t i = 0; i < d.size(); ++i) (d.split[i] == kSplitTest ? val : fit).push_back(i);
    arch.extractor_dense = {8, 8, 4};
    arch.detector_lstm = 8;
    arch.detector_dense = 4;
    o.batch = 64;
    o.learning_rate = 1.0;  // Adadelta's own scale, so a few epochs suffice
    o.max_epochs = 15;
    o.patience_epochs = 5;
    xf = detector_inputs(d, fit, DetectorInput::kShap);
    xv = detector_inputs(d, val, DetectorInput::kShap);
    yf = detector_labels(d, fit);
    yv = detector_labels(d, val);
  }
  DetectorFit run(const DetectorTrainOptions& with) const {
    return fit_detector(arch, 3, xf, yf, xv, yv, with);
  }
};

TEST(DetectorTraining, LearnsASeparableSetAndFoldsTheStandardisation) {
  const SmallFit s;
  const DetectorFit f = s.run(s.o);
  EXPECT_GE(f.epochs, 1);
  EXPECT_LT(f.best_val_loss, f.val_loss.front() + 1e-12);
  EXPECT_LT(f.best_val_loss, 0.3);
  nn::Detector<float> net = f.net;
  // The folded network reads raw values (around 100) and still separates them.
  const BinaryMetrics m = binary_metrics(predict(net, s.xv), s.yv, 0.5);
  EXPECT_GT(m.accuracy, 0.95);
  EXPECT_GT(m.auroc, 0.98);
}

// Weight decay pulls the weights the standardisation does not touch (the
// recurrent ones) towards zero; input noise regularises without stopping
// the detector from learning; both at zero leave the fit as it was.
TEST(DetectorTraining, WeightDecayShrinksAndInputNoiseStillLearns) {
  const SmallFit s;
  DetectorTrainOptions o = s.o;
  o.patience_epochs = 15;
  const DetectorFit plain = s.run(o);
  const DetectorFit again = s.run(o);
  EXPECT_EQ(plain.val_loss, again.val_loss);

  DetectorTrainOptions wd = o;
  wd.weight_decay = 0.05;
  const DetectorFit decayed = s.run(wd);
  EXPECT_LT(decayed.net.lstm.R.norm(), 0.8 * plain.net.lstm.R.norm());

  DetectorTrainOptions nz = o;
  nz.input_noise = 0.3;
  const DetectorFit noisy = s.run(nz);
  EXPECT_NE(noisy.val_loss, plain.val_loss);
  nn::Detector<float> net = noisy.net;
  EXPECT_GT(binary_metrics(predict(net, s.xv), s.yv, 0.5).accuracy, 0.95);
}

// With few positives in the fit set, balanced class weights give each class
// half of the loss: the detector then scores the held-out positives higher
// than the unweighted one does, and still separates the classes.
TEST(DetectorTraining, BalancedClassWeightsRaiseTheRareClass) {
  SmallFit s;
  // Keep one positive in six of the fit and validation sets.
  auto thin = [](nn::Mat<float>& x, std::vector<float>& y) {
    std::vector<Eigen::Index> keep;
    int positives = 0;
    for (Eigen::Index c = 0; c < x.cols(); ++c)
      if (y[static_cast<std::size_t>(c)] < 0.5f || positives++ % 6 == 0) keep.push_back(c);
    nn::Mat<float> xk(x.rows(), static_cast<Eigen::Index>(keep.size()));
    std::vector<float> yk;
    for (std::size_t k = 0; k < keep.size(); ++k) {
      xk.col(static_cast<Eigen::Index>(k)) = x.col(keep[k]);
      yk.push_back(y[static_cast<std::size_t>(keep[k])]);
    }
    x = xk;
    y = yk;
  };
  thin(s.xf, s.yf);
  thin(s.xv, s.yv);
  DetectorTrainOptions o = s.o;
  const DetectorFit plain = s.run(o);
  o.balance_classes = true;
  const DetectorFit balanced = s.run(o);
  auto mean_p_of_positives = [&](const DetectorFit& f) {
    nn::Detector<float> net = f.net;
    const std::vector<float> p = predict(net, s.xv);
    double sum = 0;
    int n = 0;
    for (std::size_t i = 0; i < p.size(); ++i)
      if (s.yv[i] > 0.5f) {
        sum += p[i];
        ++n;
      }
    return sum / n;
  };
  EXPECT_GT(mean_p_of_positives(balanced), mean_p_of_positives(plain) + 0.02);
  nn::Detector<float> net = balanced.net;
  EXPECT_GT(binary_metrics(predict(net, s.xv), s.yv, 0.5).accuracy, 0.9);
}

// The exported threshold lets through at most the budget of the negatives
// (alarms are p > threshold), ties included, and stays a Q15 probability.
TEST(DetectorThreshold, FalseAlarmBudgetOnTheNegatives) {
  std::vector<float> neg;
  for (int i = 0; i < 100; ++i) neg.push_back(static_cast<float>(i) / 100.0f);
  const double t = threshold_for_false_alarms(neg, 0.05);
  EXPECT_EQ(std::count_if(neg.begin(), neg.end(), [&](float p) { return p > t; }), 5);
  EXPECT_FLOAT_EQ(static_cast<float>(t), 0.94f);
  EXPECT_EQ(threshold_for_false_alarms(neg, 0.0), 0.5);
  EXPECT_EQ(threshold_for_false_alarms({}, 0.05), 0.5);
  EXPECT_EQ(threshold_for_false_alarms(std::vector<float>(10, 0.7f), 0.1), 0.7f);
  EXPECT_EQ(threshold_for_false_alarms(std::vector<float>(10, 1.0f), 0.01), 0.999);
  EXPECT_EQ(threshold_for_false_alarms(std::vector<float>(10, 0.0f), 0.01), 0.001);
}

// Widths small enough that a random bundle is written in milliseconds.
nn::ArchSpec bundle_arch() {
  nn::ArchSpec arch;
  arch.image_px = 6;
  arch.conv_channels = {1, 1, 1};
  arch.extractor_dense = {4, 4, 4};
  arch.actor_hidden = {4, 4, 4};
  arch.critic_hidden = {4, 4};
  arch.detector_lstm = 3;
  arch.detector_dense = 2;
  return arch;
}

TEST(DetectorExport, ReplacesTheBundlesDetectorWhole) {
  const nn::ArchSpec arch = bundle_arch();
  const auto dir = temp_dir("export") / "bundle";
  nn::Bundle b = nn::make_random_bundle(arch, 7, 3, 8);
  nn::write_bundle(dir, b);
  nn::Detector<float> det(arch);
  Rng rng(99);
  det.init(rng);
  export_detectors(dir, {det}, {{"detector_test_accuracy", 0.5}});
  const nn::Bundle r = nn::read_bundle(dir);
  ASSERT_EQ(r.detectors.size(), 1u);
  nn::Detector<float> back =
      nn::detector_from_graph(r.detectors[0].graph, r.arch, r.detectors[0].file);
  EXPECT_EQ(back.lstm.W, det.lstm.W);
  EXPECT_EQ(back.head.layers.back().W, det.head.layers.back().W);
  EXPECT_DOUBLE_EQ(r.training.evaluation.at("detector_test_accuracy"), 0.5);
  EXPECT_FALSE(std::filesystem::exists(dir.string() + ".new"));
  EXPECT_FALSE(std::filesystem::exists(dir.string() + ".old"));
}

// An ensemble bundle loads for the attacked flights (experiment,
// train-detector): each agent's draws beside its own network, DeepSHAP on the
// own network's head; the band flies and is attacked as their mean, in the
// loop with the detector.
TEST(BundleAgents, LoadsAnEnsembleAndFliesItAttacked) {
  const sim::Scenario sc =
      sim::load_scenario(std::string(JEZERO_SOURCE_DIR) + "/configs/jezero.toml");
  nn::ArchSpec arch = bundle_arch();
  arch.image_px = sc.camera.image_px;
  const auto dir = temp_dir("bundle_agents_ensemble") / "bundle";
  const std::vector<int> gaps(sc.episode.frame_gap_steps.begin(), sc.episode.frame_gap_steps.end());
  nn::Bundle b = nn::make_random_bundle(arch, 7, 3, 8, gaps);
  const nn::Bundle other = nn::make_random_bundle(arch, 8, 3, 8, gaps);
  b.agents[0].ensemble = {{"agent1_draw2.onnx", other.agents[0].graph}};
  b.agents[1].ensemble = {{"agent2_draw2.onnx", other.agents[1].graph}};
  nn::write_bundle(dir, b);
  BundleAgents a = BundleAgents::load(dir, sc);
  ASSERT_EQ(a.band.actors.size(), 3u);
  ASSERT_EQ(a.band.ensembles.size(), 3u);
  EXPECT_EQ(a.band.ensembles[0].size(), 1u);
  EXPECT_EQ(a.band.ensembles[1].size(), 1u);
  EXPECT_TRUE(a.band.ensembles[2].empty());
  // The draw is the other bundle's network, the actor and the explainer the
  // bundle's own.
  const std::size_t n = static_cast<std::size_t>(3 * arch.image_px * arch.image_px);
  std::vector<float> t(n), prev(n);
  Rng rng(3);
  for (std::size_t i = 0; i < n; ++i) {
    t[i] = static_cast<float>(rng.uniform());
    prev[i] = static_cast<float>(rng.uniform());
  }
  const auto act = [&](nn::Actor<float>& actor, std::vector<float>* features = nullptr) {
    std::vector<float> f(static_cast<std::size_t>(arch.extractor_dense.back())), out(3);
    actor.act(t.data(), prev.data(), f.data(), out.data());
    if (features != nullptr) *features = f;
    return out;
  };
  nn::Actor<float> own = nn::actor_from_graph(b.agents[1].graph, arch, "own");
  nn::Actor<float> draw = nn::actor_from_graph(other.agents[1].graph, arch, "draw");
  std::vector<float> features;
  EXPECT_EQ(act(a.band.actors[1]), act(own, &features));
  EXPECT_EQ(act(a.band.ensembles[1][0]), act(draw));
  EXPECT_NE(act(a.band.ensembles[1][0]), act(own));
  ShapExplainer expected(nn::actor_head_from_graph(b.agents[1].graph, "own"),
                         b.agents[1].background);
  const nn::Mat<float> want = expected.explain(features.data());
  EXPECT_EQ(a.explainers[1].explain(features.data()), want);

  // Attacked from the first step, with the detector judging every frame.
  sim::LandingEnv env(sc, std::make_shared<const sim::Terrain>(sim::Terrain::from_scenario(sc)));
  VisionPolicy policy(a.band, sc.camera.image_px);
  DetectorMonitor monitor(a.bundle);
  AttackOptions ao;
  ao.eps = 10.0 / 255.0;
  AttackTamper tamper(a.band, sc.camera.image_px, ao, {0, 3}, 5);
  tamper.measure_controls(true);
  LoopOptions lo;
  lo.tamper = &tamper;
  lo.window = {0, 3};
  lo.monitor = &monitor;
  lo.stop_at_step = 4;
  const LoopResult r = fly_in_loop(env, 11, a, policy, lo);
  ASSERT_EQ(r.frames.size(), 4u);
  EXPECT_EQ(r.frames[0].agent, 1);  // the first band, an ensemble here
  for (std::size_t i = 0; i < r.frames.size(); ++i) {
    EXPECT_EQ(r.frames[i].attacked, i < 3) << i;
    EXPECT_GE(r.frames[i].p_attack, 0.0) << i;
    EXPECT_LE(r.frames[i].p_attack, 1.0) << i;
  }
  EXPECT_EQ(tamper.attacked_frames(), 3);
  EXPECT_GT(tamper.mean_action_shift(), 0.0);
}

// In the loop, a frame is suspect when its average of P is above the
// agent's threshold, and the executive's verdict is the bundle's k of the
// last n suspect frames, from the descent's first monitored frame.
TEST(DetectorMonitor, VerdictIsKOfTheLastNSuspectFrames) {
  const sim::Scenario sc =
      sim::load_scenario(std::string(JEZERO_SOURCE_DIR) + "/configs/jezero.toml");
  nn::ArchSpec arch = bundle_arch();
  arch.image_px = sc.camera.image_px;
  const std::vector<int> gaps(sc.episode.frame_gap_steps.begin(), sc.episode.frame_gap_steps.end());
  sim::LandingEnv env(sc, std::make_shared<const sim::Terrain>(sim::Terrain::from_scenario(sc)));
  for (const double threshold : {1e-6, 1.0 - 1e-6}) {
    nn::Bundle b = nn::make_random_bundle(arch, 7, 3, 8, gaps);
    for (nn::DetectorModel& d : b.detectors) d.threshold = threshold;
    b.alarm_at_least = 2;
    b.alarm_of_last = 3;
    const auto dir = temp_dir("verdict_k_of_n") / "bundle";
    nn::write_bundle(dir, b);
    BundleAgents a = BundleAgents::load(dir, sc);
    VisionPolicy policy(a.band, sc.camera.image_px);
    DetectorMonitor monitor(a.bundle);
    EXPECT_EQ(monitor.alarm_at_least(), 2);
    EXPECT_EQ(monitor.alarm_of_last(), 3);
    LoopOptions lo;
    lo.monitor = &monitor;
    lo.stop_at_step = 5;
    const LoopResult r = fly_in_loop(env, 11, a, policy, lo);
    ASSERT_EQ(r.frames.size(), 5u);
    const bool above = threshold < 0.5;  // a random detector's P is neither 0 nor 1
    for (std::size_t i = 0; i < r.frames.size(); ++i) {
      EXPECT_EQ(r.frames[i].above, above) << i;
      EXPECT_EQ(r.frames[i].alarm, above && i >= 1) << i;  // 2 of the last 3 from frame 1
    }
  }
}

// The in-loop monitor asks the agent's own detector, or the one shared.
TEST(DetectorMonitor, AsksTheDetectorOfTheFlyingAgent) {
  const nn::ArchSpec arch = bundle_arch();
  const nn::Bundle per = nn::make_random_bundle(arch, 7, 3, 8, {}, true);
  const nn::Bundle one = nn::make_random_bundle(arch, 7, 3, 8, {}, false);
  DetectorMonitor m_per(per), m_one(one);
  nn::Mat<float> shap(3, 4), column(12, 1);
  for (Eigen::Index i = 0; i < shap.size(); ++i)
    shap.data()[i] = 0.05f * static_cast<float>(i) - 0.2f;
  for (Eigen::Index a = 0; a < 3; ++a)
    for (Eigen::Index f = 0; f < 4; ++f) column(a * 4 + f) = shap(a, f);
  std::vector<double> p;
  for (int k = 1; k <= 3; ++k) {
    const nn::DetectorModel& d = per.detector_of(k);
    nn::Detector<float> det = nn::detector_from_graph(d.graph, arch, d.file);
    nn::Detector<float>::Pass pass;
    const double want = det.forward(column, pass)(0, 0);
    EXPECT_DOUBLE_EQ(m_per.p_attack(k, shap), want) << "agent " << k;
    p.push_back(want);
    EXPECT_DOUBLE_EQ(m_one.p_attack(k, shap), m_one.p_attack(1, shap));
  }
  EXPECT_NE(p[0], p[1]);
  EXPECT_THROW(m_per.p_attack(4, shap), std::out_of_range);
}

TEST(DetectorExport, OnePerAgentAndBackToOneForAll) {
  const nn::ArchSpec arch = bundle_arch();
  const auto dir = temp_dir("export_agents") / "bundle";
  nn::Bundle b = nn::make_random_bundle(arch, 7, 3, 8);
  nn::write_bundle(dir, b);
  std::vector<nn::Detector<float>> nets;
  Rng rng(99);
  for (int k = 0; k < 3; ++k) {
    nets.emplace_back(arch);
    nets.back().init(rng);
  }
  EXPECT_THROW(export_detectors(dir, nets, {}, {0.6, 0.7}), std::invalid_argument);
  export_detectors(dir, nets, {}, {0.6, 0.7, 0.8});
  nn::Bundle r = nn::read_bundle(dir);
  ASSERT_TRUE(r.detector_per_agent());
  for (int k = 1; k <= 3; ++k) {
    const nn::DetectorModel& d = r.detector_of(k);
    EXPECT_EQ(d.file, "detector" + std::to_string(k) + ".onnx");
    EXPECT_DOUBLE_EQ(d.threshold, 0.5 + 0.1 * k);
    EXPECT_EQ(nn::detector_from_graph(d.graph, r.arch, d.file).lstm.W,
              nets[static_cast<std::size_t>(k - 1)].lstm.W);
  }
  EXPECT_FALSE(std::filesystem::exists(dir / "detector.onnx"));
  // Back to one: the per-agent files go with the old folder.
  export_detectors(dir, {nets[1]}, {});
  r = nn::read_bundle(dir);
  EXPECT_FALSE(r.detector_per_agent());
  EXPECT_EQ(nn::detector_from_graph(r.detector_of(3).graph, r.arch, "x").lstm.W, nets[1].lstm.W);
  EXPECT_EQ(r.detector_threshold(3), 0.5);  // none given: the sigmoid's midpoint
  EXPECT_FALSE(std::filesystem::exists(dir / "detector2.onnx"));
  EXPECT_TRUE(std::filesystem::exists(dir / "detector.onnx"));
}

// With the change, each column holds the frame's values and then their
// change since the frame before: 2 A rows for the SHAP input, 2 for the raw.
TEST(DetectorInputs, TheFrameThenItsChange) {
  const ShapDataset d = synthetic(20, 3);
  const std::vector<std::size_t> rows = {0, 5, 13};
  const nn::Mat<float> plain = detector_inputs(d, rows, DetectorInput::kShap);
  const nn::Mat<float> x = detector_inputs(d, rows, DetectorInput::kShap, true);
  const nn::Mat<float> raw = detector_inputs(d, rows, DetectorInput::kRaw, true);
  const auto W = static_cast<Eigen::Index>(d.width()), F = static_cast<Eigen::Index>(d.features);
  ASSERT_EQ(x.rows(), 2 * W);
  ASSERT_EQ(raw.rows(), 2 * F);
  for (std::size_t c = 0; c < rows.size(); ++c) {
    const auto col = static_cast<Eigen::Index>(c);
    EXPECT_EQ(x.col(col).head(W), plain.col(col));
    for (Eigen::Index r = 0; r < W; ++r) {
      const std::size_t at = rows[c] * static_cast<std::size_t>(W) + static_cast<std::size_t>(r);
      EXPECT_EQ(x(W + r, col), d.shap[at] - d.shap_prev[at]);
    }
    for (Eigen::Index r = 0; r < F; ++r) {
      const std::size_t at = rows[c] * static_cast<std::size_t>(F) + static_cast<std::size_t>(r);
      EXPECT_EQ(raw(F + r, col), d.raw[at] - d.raw_prev[at]);
    }
  }
  // Record 0 opens its flight: no step before, a change of zero.
  EXPECT_TRUE((x.col(0).tail(W).array() == 0.0f).all());
  EXPECT_FALSE((x.col(1).tail(W).array() == 0.0f).all());
}

// A monitor whose bundle reads the change feeds the detector the frame and
// its change since the same agent's frame one step before: zero at a
// descent's first step, after a gap and at a hand-over.
TEST(DetectorMonitor, ReadsTheChangeSinceTheStepBefore) {
  const nn::ArchSpec arch = bundle_arch();
  nn::Bundle b = nn::make_random_bundle(arch, 7, 3, 8, {}, true);
  b.detector_reads_change = true;
  Rng rng(5);
  for (std::size_t k = 0; k < b.detectors.size(); ++k) {
    nn::Detector<float> det(arch);
    det.init(rng);
    b.detectors[k].graph = nn::detector_graph(det, "detector" + std::to_string(k + 1), 6);
  }
  DetectorMonitor m(b);
  ASSERT_TRUE(m.reads_change());
  nn::Mat<float> s1(3, 4), s2(3, 4);
  for (Eigen::Index i = 0; i < s1.size(); ++i) {
    s1.data()[i] = 0.05f * static_cast<float>(i) - 0.2f;
    s2.data()[i] = 0.5f - 0.03f * static_cast<float>(i);
  }
  const double p2_after_1 = m.p_attack(2, s2, s1), p2_alone = m.p_attack(2, s2);
  EXPECT_NE(p2_after_1, p2_alone);
  // The detector's own forward on the column [rows; their change].
  const nn::DetectorModel& d = b.detector_of(2);
  nn::Detector<float> det = nn::detector_from_graph(d.graph, arch, d.file);
  nn::Mat<float> column(24, 1);
  for (Eigen::Index a = 0; a < 3; ++a)
    for (Eigen::Index f = 0; f < 4; ++f) {
      column(a * 4 + f) = s2(a, f);
      column(12 + a * 4 + f) = s2(a, f) - s1(a, f);
    }
  nn::Detector<float>::Pass pass;
  EXPECT_DOUBLE_EQ(p2_after_1, det.forward(column, pass)(0, 0));
  // The stream: chained only to the same agent's frame one step before.
  EXPECT_DOUBLE_EQ(m.next(0, 2, s1), m.p_attack(2, s1));
  EXPECT_DOUBLE_EQ(m.next(1, 2, s2), p2_after_1);
  EXPECT_DOUBLE_EQ(m.next(3, 2, s2), p2_alone);  // a step missing
  m.observe(7, 1, s1);
  EXPECT_DOUBLE_EQ(m.next(8, 2, s2), p2_alone);  // another agent's frame
  m.observe(10, 2, s1);
  EXPECT_DOUBLE_EQ(m.next(11, 2, s2), p2_after_1);  // observed, not judged
}

}  // namespace
}  // namespace jezero::trainer
