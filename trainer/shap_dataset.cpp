#include "trainer/shap_dataset.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cstring>
#include <fstream>
#include <map>
#include <numeric>
#include <set>
#include <sstream>

#include "common/atomic_file.hpp"
#include "common/input_error.hpp"
#include "common/progress.hpp"
#include "common/rng.hpp"
#include "common/sha256.hpp"
#include "nn/tensor.hpp"
#include "sim/frame_attack.hpp"
#include "trainer/attack_flight.hpp"
#include "trainer/attack_tamper.hpp"

namespace jezero::trainer {

void ShapDataset::append(const ShapDataset& o, std::size_t i) {
  const auto w = static_cast<std::size_t>(o.width()), F = static_cast<std::size_t>(o.features);
  shap.insert(shap.end(), o.shap.begin() + static_cast<std::ptrdiff_t>(i * w),
              o.shap.begin() + static_cast<std::ptrdiff_t>((i + 1) * w));
  raw.insert(raw.end(), o.raw.begin() + static_cast<std::ptrdiff_t>(i * F),
             o.raw.begin() + static_cast<std::ptrdiff_t>((i + 1) * F));
  flight.push_back(o.flight[i]);
  step.push_back(o.step[i]);
  agent.push_back(o.agent[i]);
  attacked.push_back(o.attacked[i]);
  split.push_back(o.split[i]);
  benign.push_back(o.benign[i]);
  eps_255.push_back(o.eps_255[i]);
  if (o.has_previous()) {
    shap_prev.insert(shap_prev.end(), o.shap_prev.begin() + static_cast<std::ptrdiff_t>(i * w),
                     o.shap_prev.begin() + static_cast<std::ptrdiff_t>((i + 1) * w));
    raw_prev.insert(raw_prev.end(), o.raw_prev.begin() + static_cast<std::ptrdiff_t>(i * F),
                    o.raw_prev.begin() + static_cast<std::ptrdiff_t>((i + 1) * F));
  }
}

namespace {

template <class T>
void put(std::ostream& o, T v) {
  o.write(reinterpret_cast<const char*>(&v), sizeof(T));
}
template <class T>
T get(std::istream& in, const std::string& file) {
  T v{};
  if (!in.read(reinterpret_cast<char*>(&v), sizeof(T)))
    throw InputError(file, "", "truncated SHAP data file");
  return v;
}

}  // namespace

void write_shap_file(const std::filesystem::path& path, const ShapDataset& d) {
  if (!d.has_previous())
    throw std::invalid_argument("write_shap_file: every record needs its previous frame");
  write_file_atomic(path, [&](std::ostream& o) {
    o.write(kShapMagic, 8);
    put<std::uint32_t>(o, static_cast<std::uint32_t>(d.features));
    put<std::uint32_t>(o, static_cast<std::uint32_t>(d.actions));
    put<std::uint32_t>(o, static_cast<std::uint32_t>(d.size()));
    for (std::size_t i = 0; i < d.size(); ++i) {
      put<std::int32_t>(o, d.flight[i]);
      put<std::int32_t>(o, d.step[i]);
      put<std::int32_t>(o, d.agent[i]);
      put<std::int32_t>(o, d.attacked[i]);
      put<std::int32_t>(o, d.split[i]);
      put<std::int32_t>(o, d.benign[i]);
      put<float>(o, d.eps_255[i]);
      o.write(reinterpret_cast<const char*>(&d.shap[i * static_cast<std::size_t>(d.width())]),
              static_cast<std::streamsize>(sizeof(float)) * d.width());
      o.write(reinterpret_cast<const char*>(&d.raw[i * static_cast<std::size_t>(d.features)]),
              static_cast<std::streamsize>(sizeof(float)) * d.features);
      o.write(reinterpret_cast<const char*>(&d.shap_prev[i * static_cast<std::size_t>(d.width())]),
              static_cast<std::streamsize>(sizeof(float)) * d.width());
      o.write(reinterpret_cast<const char*>(&d.raw_prev[i * static_cast<std::size_t>(d.features)]),
              static_cast<std::streamsize>(sizeof(float)) * d.features);
    }
  });
}

ShapDataset read_shap_file(const std::filesystem::path& path) {
  const std::string file = path.string();
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(file, "", "cannot open SHAP data file");
  char magic[8];
  if (!in.read(magic, 8) ||
      (std::memcmp(magic, kShapMagic, 8) != 0 && std::memcmp(magic, kShapMagicV2, 8) != 0 &&
       std::memcmp(magic, kShapMagicV1, 8) != 0))
    throw InputError(file, "",
                     std::string("expected a ") + kShapMagic + " (or " + kShapMagicV2 + ", " +
                         kShapMagicV1 + ") file");
  const bool v1 = std::memcmp(magic, kShapMagicV1, 8) == 0;
  ShapDataset d;
  const bool v3 = std::memcmp(magic, kShapMagic, 8) == 0;
  d.features = static_cast<int>(get<std::uint32_t>(in, file));
  d.actions = static_cast<int>(get<std::uint32_t>(in, file));
  const std::uint32_t n = get<std::uint32_t>(in, file);
  if (d.features < 1 || d.features > 4096 || d.actions < 1 || d.actions > 64)
    throw InputError(file, "header", "features or actions out of range");
  d.shap.resize(static_cast<std::size_t>(n) * static_cast<std::size_t>(d.width()));
  d.raw.resize(static_cast<std::size_t>(n) * static_cast<std::size_t>(d.features));
  if (v3) {
    d.shap_prev.resize(d.shap.size());
    d.raw_prev.resize(d.raw.size());
  }
  for (std::uint32_t i = 0; i < n; ++i) {
    d.flight.push_back(get<std::int32_t>(in, file));
    d.step.push_back(get<std::int32_t>(in, file));
    d.agent.push_back(get<std::int32_t>(in, file));
    d.attacked.push_back(get<std::int32_t>(in, file));
    d.split.push_back(get<std::int32_t>(in, file));
    d.benign.push_back(v1 ? 0 : get<std::int32_t>(in, file));
    d.eps_255.push_back(get<float>(in, file));
    if (!in.read(reinterpret_cast<char*>(&d.shap[i * static_cast<std::size_t>(d.width())]),
                 static_cast<std::streamsize>(sizeof(float)) * d.width()) ||
        !in.read(reinterpret_cast<char*>(&d.raw[i * static_cast<std::size_t>(d.features)]),
                 static_cast<std::streamsize>(sizeof(float)) * d.features) ||
        (v3 &&
         (!in.read(reinterpret_cast<char*>(&d.shap_prev[i * static_cast<std::size_t>(d.width())]),
                   static_cast<std::streamsize>(sizeof(float)) * d.width()) ||
          !in.read(reinterpret_cast<char*>(&d.raw_prev[i * static_cast<std::size_t>(d.features)]),
                   static_cast<std::streamsize>(sizeof(float)) * d.features))))
      throw InputError(file, "record " + std::to_string(i), "truncated SHAP data file");
    if (d.agent.back() < 1 || d.agent.back() > 64 ||
        (d.attacked.back() != 0 && d.attacked.back() != 1) ||
        (d.split.back() != kSplitTrain && d.split.back() != kSplitTest) ||
        (d.benign.back() != kCleanFlight &&
         ((d.benign.back() != kBenignPerturbation && d.benign.back() != kAfterAttack) ||
          d.attacked.back() != 0)))
      throw InputError(file, "record " + std::to_string(i),
                       "agent, attack flag, split or clean-kind flag invalid (expected agent "
                       "1..64, attack and split flags 0 or 1, a clean kind 0..2 only on clean "
                       "frames)");
  }
  if (in.peek() != std::char_traits<char>::eof())
    throw InputError(file, "", "trailing bytes after the last record");
  return d;
}

const char* clean_kind_name(int kind) {
  return kind == kBenignPerturbation ? "benign" : kind == kAfterAttack ? "after_attack" : "clean";
}

const nn::Background& agent_background(const nn::Bundle& b, int agent) {
  return b.agents.at(static_cast<std::size_t>(agent - 1)).background;
}

namespace {

// Brightness changes of the benign negatives: uniform in +-15 % (table6
// tests +-10 %).
constexpr double kBenignBrightnessMax = 0.15;

// Everything a chunk depends on: a chunk made under another plan is refused.
std::string plan_hash(const sim::Scenario& sc, const std::string& bundle_manifest_sha,
                      int benign_samples, int after_attack_samples) {
  const sim::DetectorParams& p = sc.detector;
  std::ostringstream s;
  s << bundle_manifest_sha << ' ' << sc.sha256 << ' ' << p.seed << ' ' << p.attack_steps << ' '
    << p.flights_per_chunk << ' ' << p.clean_samples << ' ' << p.attacked_per_eps << ' '
    << p.train_fraction;
  for (double e : p.eps_255) s << ' ' << e;
  if (benign_samples > 0) s << " benign " << benign_samples;  // older plans stay valid
  // "after-flight": drawn from the whole flight after the window (until
  // 2026-12-13 "after": its first frames), so chunks of the older plan are refused
  if (after_attack_samples > 0) s << " after-flight " << after_attack_samples;
  // Version 3 records carry the previous frame: chunks of version 2 are refused.
  s << " previous";
  return sha256_hex(s.str());
}

// min(k, n) distinct indices of [0, n) in the order a partial Fisher-Yates
// shuffle with `rng` draws them.
std::vector<int> draw_without_replacement(int n, int k, Rng& rng) {
  std::vector<int> idx(static_cast<std::size_t>(std::max(n, 0)));
  std::iota(idx.begin(), idx.end(), 0);
  const int m = std::min(k, n);
  for (int i = 0; i < m; ++i) {
    const int j = i + static_cast<int>(rng.uniform() * (n - i));
    std::swap(idx[static_cast<std::size_t>(i)], idx[static_cast<std::size_t>(j)]);
  }
  idx.resize(static_cast<std::size_t>(std::max(m, 0)));
  return idx;
}

std::uint64_t flight_seed(std::uint64_t seed, int flight) {
  // Bit 62 set: disjoint from the training seeds (bit 63) and from every
  // evaluation seed a user types.
  Rng r(seed * 0x9E3779B97F4A7C15ULL + static_cast<std::uint64_t>(flight));
  return (r.next() >> 2) | (1ULL << 62);
}

// Flies one chunk of flights; returns its frames.
ShapDataset fly_chunk(const sim::Scenario& sc, sim::LandingEnv& env, BundleAgents& agents,
                      int chunk, double clean_per_attacked, double benign_per_attacked,
                      double after_per_attacked) {
  const sim::DetectorParams& p = sc.detector;
  ShapDataset d;
  d.features = agents.explainers.front().features();
  d.actions = agents.explainers.front().actions();
  VisionPolicy policy(agents.band, sc.camera.image_px);
  const int n_eps = static_cast<int>(p.eps_255.size());
  for (int k = 0; k < p.flights_per_chunk; ++k) {
    const int flight = chunk * p.flights_per_chunk + k;
    const std::uint64_t seed = flight_seed(p.seed, flight);
    Rng rng(seed ^ 0x5DEECE66DULL);
    const int split = rng.uniform() < p.train_fraction ? kSplitTrain : kSplitTest;
    const double eps_255 = p.eps_255[static_cast<std::size_t>(flight % n_eps)];

    // The clean flight gives the episode's length (the onset is a random step
    // of it) and the clean frames: the same flight up to the onset.
    LoopOptions clean;
    clean.keep_features = true;
    const LoopResult ref = fly_in_loop(env, seed, agents, policy, clean);
    const int length = static_cast<int>(ref.frames.size());
    if (length == 0) continue;
    const int onset = static_cast<int>(rng.uniform() * length);

    AttackOptions ao;
    ao.method = AttackMethod::kFgsm;
    ao.eps = eps_255 / 255.0;
    AttackTamper tamper(agents.band, sc.camera.image_px, ao, {onset, p.attack_steps},
                        seed ^ 0xA77AC4ULL);
    LoopOptions att;
    att.tamper = &tamper;
    att.window = {onset, p.attack_steps};
    // With after-attack negatives the flight is flown out, so that they
    // cover every state the attack leaves the lander in, to touchdown.
    const int want_after = static_cast<int>(after_per_attacked * p.attack_steps + 0.5);
    att.stop_at_step = want_after > 0 ? -1 : onset + p.attack_steps;
    att.keep_features = true;
    const LoopResult hit = fly_in_loop(env, seed, agents, policy, att);

    // The last frame explained and its matrix (row-major): an attack
    // window's frames are added in order, so each one's step before is the
    // frame added just before it, explained once.
    const FrameRecord* explained = nullptr;
    std::vector<float> explained_phi;
    auto matrix_of = [&](const FrameRecord& fr) {
      if (&fr == explained) return explained_phi;
      return nn::row_major<float>(
          agents.explainers.at(static_cast<std::size_t>(fr.agent - 1)).explain(fr.features.data()));
    };
    // frames[i] with its previous frame: the step before, if the same agent
    // flew it, else the frame itself.
    auto add = [&](const std::vector<FrameRecord>& frames, std::size_t i, bool attacked) {
      const FrameRecord& fr = frames[i];
      const bool chained =
          i > 0 && nn::is_step_after(frames[i - 1].agent, frames[i - 1].step, fr.agent, fr.step);
      const FrameRecord& prev = chained ? frames[i - 1] : fr;
      const std::vector<float> prev_phi = chained ? matrix_of(prev) : std::vector<float>{};
      std::vector<float> phi = matrix_of(fr);
      d.shap.insert(d.shap.end(), phi.begin(), phi.end());
      const std::vector<float>& before = chained ? prev_phi : phi;
      d.shap_prev.insert(d.shap_prev.end(), before.begin(), before.end());
      explained = &fr;
      explained_phi = std::move(phi);
      d.raw.insert(d.raw.end(), fr.features.begin(), fr.features.end());
      d.raw_prev.insert(d.raw_prev.end(), prev.features.begin(), prev.features.end());
      d.flight.push_back(flight);
      d.step.push_back(fr.step);
      d.agent.push_back(fr.agent);
      d.attacked.push_back(attacked ? 1 : 0);
      d.split.push_back(split);
      d.benign.push_back(0);
      d.eps_255.push_back(attacked ? static_cast<float>(eps_255) : 0.0f);
    };
    std::vector<std::size_t> after;
    for (std::size_t i = 0; i < hit.frames.size(); ++i) {
      if (hit.frames[i].attacked)
        add(hit.frames, i, true);
      else if (hit.frames[i].step >= onset + p.attack_steps)
        after.push_back(i);
    }
    // want_after of them at random (their own Rng: the draws below, and so
    // every other record, are those of a data set without them).
    Rng after_rng(seed ^ 0xAF7E2A77ULL);
    for (const int i :
         draw_without_replacement(static_cast<int>(after.size()), want_after, after_rng)) {
      add(hit.frames, after[static_cast<std::size_t>(i)], false);
      d.benign.back() = kAfterAttack;
    }
    // Clean frames: as many as the quotas' ratio asks per attacked frame of a
    // full window, drawn at random from the whole clean flight.
    const int want = static_cast<int>(clean_per_attacked * p.attack_steps + 0.5);
    for (const int i : draw_without_replacement(length, want, rng))
      add(ref.frames, static_cast<std::size_t>(i), false);
    // Benign negatives: the same flight through a benign perturbation from
    // its own random onset, as many frames per flight as the quotas' ratio
    // asks, alternating Gaussian noise and brightness by flight.
    const int want_benign = static_cast<int>(benign_per_attacked * p.attack_steps + 0.5);
    if (want_benign > 0) {
      const int onset_b = static_cast<int>(rng.uniform() * length);
      const double max_eps = *std::max_element(p.eps_255.begin(), p.eps_255.end());
      const bool noise = (flight / n_eps) % 2 == 0;
      const double magnitude = noise ? std::max(0.5, rng.uniform() * max_eps)
                                     : (rng.uniform() * 2.0 - 1.0) * kBenignBrightnessMax;
      sim::BenignTamper bt(noise ? sim::BenignKind::kGaussianNoise : sim::BenignKind::kBrightness,
                           magnitude, {onset_b, p.attack_steps}, seed ^ 0xBE9160ULL);
      LoopOptions ben;
      ben.tamper = &bt;
      ben.window = {onset_b, p.attack_steps};
      ben.stop_at_step = onset_b + p.attack_steps;
      ben.keep_features = true;
      int taken = 0;
      const LoopResult seen = fly_in_loop(env, seed, agents, policy, ben);
      for (std::size_t i = 0; i < seen.frames.size(); ++i) {
        // attacked: inside the window
        if (!seen.frames[i].attacked || taken++ >= want_benign) continue;
        add(seen.frames, i, false);
        d.benign.back() = kBenignPerturbation;
      }
    }
  }
  return d;
}

}  // namespace

nlohmann::json make_shap_dataset(const sim::Scenario& sc,
                                 std::shared_ptr<const sim::Terrain> terrain,
                                 const ShapDatasetOptions& opt) {
  const sim::DetectorParams& p = sc.detector;
  BundleAgents agents = BundleAgents::load(opt.bundle_dir, sc);
  // The data depend on the agents and their backgrounds, not on the
  // detectors (which train-detector replaces).
  std::set<std::string> detector_files;
  for (const nn::DetectorModel& d : agents.bundle.detectors) detector_files.insert(d.file);
  std::string bundle_sha;
  for (const auto& [file, sha] : agents.bundle.file_sha256)
    if (!detector_files.count(file)) bundle_sha += file + ":" + sha + " ";
  bundle_sha = sha256_hex(bundle_sha);
  const std::string plan = plan_hash(sc, bundle_sha, opt.benign_samples, opt.after_attack_samples);
  const std::filesystem::path chunks = opt.out_dir / "chunks";
  std::filesystem::create_directories(chunks);
  const std::filesystem::path plan_file = opt.out_dir / "plan.sha256";
  if (std::filesystem::exists(plan_file)) {
    std::ifstream in(plan_file);
    std::string have;
    in >> have;
    if (have != plan)
      throw InputError(plan_file.string(), "",
                       "the data set in this folder was made from another bundle, scenario or "
                       "[detector] keys; use another --data folder");
  } else {
    write_file_atomic(plan_file, plan + "\n");
  }

  sim::LandingEnv env(sc, std::move(terrain));
  const int n_eps = static_cast<int>(p.eps_255.size());
  const double clean_per_attacked =
      static_cast<double>(p.clean_samples) / (static_cast<double>(p.attacked_per_eps) * n_eps);
  const double benign_per_attacked =
      static_cast<double>(opt.benign_samples) / (static_cast<double>(p.attacked_per_eps) * n_eps);
  const double after_per_attacked = static_cast<double>(opt.after_attack_samples) /
                                    (static_cast<double>(p.attacked_per_eps) * n_eps);
  std::map<float, int> attacked_count;
  int clean_count = 0, benign_count = 0, after_count = 0;
  auto quotas_met = [&] {
    if (clean_count < p.clean_samples || benign_count < opt.benign_samples ||
        after_count < opt.after_attack_samples)
      return false;
    for (double e : p.eps_255)
      if (attacked_count[static_cast<float>(e)] < p.attacked_per_eps) return false;
    return true;
  };
  const std::int64_t total = static_cast<std::int64_t>(p.clean_samples) + opt.benign_samples +
                             opt.after_attack_samples +
                             static_cast<std::int64_t>(p.attacked_per_eps) * n_eps;
  Progress progress("SHAP data set", total, "frames");
  ShapDataset all;
  std::vector<ShapDataset> parts;
  int chunk = 0;
  for (; !quotas_met(); ++chunk) {
    if (chunk > 100000) throw std::runtime_error("SHAP data set: flights never fill the quotas");
    const std::filesystem::path f = chunks / fmt::format("chunk_{:05d}.bin", chunk);
    ShapDataset part;
    if (std::filesystem::exists(f)) {
      part = read_shap_file(f);
    } else {
      part = fly_chunk(sc, env, agents, chunk, clean_per_attacked, benign_per_attacked,
                       after_per_attacked);
      write_shap_file(f, part);
    }
    for (std::size_t i = 0; i < part.size(); ++i) {
      if (part.attacked[i] != 0) {
        ++attacked_count[part.eps_255[i]];
      } else if (part.benign[i] == kBenignPerturbation) {
        ++benign_count;
      } else if (part.benign[i] == kAfterAttack) {
        ++after_count;
      } else {
        ++clean_count;
      }
    }
    parts.push_back(std::move(part));
    std::int64_t done = std::min(clean_count, p.clean_samples) +
                        std::min(benign_count, opt.benign_samples) +
                        std::min(after_count, opt.after_attack_samples);
    for (double e : p.eps_255)
      done += std::min(attacked_count[static_cast<float>(e)], p.attacked_per_eps);
    progress.update(done, fmt::format("chunk {}", chunk));
  }
  progress.finish(fmt::format("{} chunks of {} flights", chunk, p.flights_per_chunk));

  // The quotas, in flight order.
  all.features = parts.front().features;
  all.actions = parts.front().actions;
  std::map<float, int> taken;
  int clean_taken = 0, benign_taken = 0, after_taken = 0;
  for (const ShapDataset& part : parts) {
    for (std::size_t i = 0; i < part.size(); ++i) {
      if (part.attacked[i] != 0) {
        if (taken[part.eps_255[i]]++ < p.attacked_per_eps) all.append(part, i);
      } else if (part.benign[i] == kBenignPerturbation) {
        if (benign_taken++ < opt.benign_samples) all.append(part, i);
      } else if (part.benign[i] == kAfterAttack) {
        if (after_taken++ < opt.after_attack_samples) all.append(part, i);
      } else if (clean_taken++ < p.clean_samples) {
        all.append(part, i);
      }
    }
  }
  write_shap_file(opt.out_dir / "dataset.bin", all);

  nlohmann::json counts = nlohmann::json::object();
  std::map<std::string, int> by;
  for (std::size_t i = 0; i < all.size(); ++i) {
    const std::string split = all.split[i] == kSplitTrain ? "train" : "test";
    ++by[split];
    ++by[fmt::format("agent{}", all.agent[i])];
    ++by[all.attacked[i] != 0 ? fmt::format("eps_{:g}", all.eps_255[i])
                              : std::string(clean_kind_name(all.benign[i]))];
  }
  for (const auto& [k, v] : by) counts[k] = v;
  nlohmann::json j = {{"format", "jezero-shap-dataset"},
                      {"format_version", 3},
                      {"file", "dataset.bin"},
                      {"file_sha256", sha256_file_hex(opt.out_dir / "dataset.bin")},
                      {"samples", all.size()},
                      {"features", all.features},
                      {"actions", all.actions},
                      {"counts", counts},
                      {"flights", chunk * p.flights_per_chunk},
                      {"attack", "fgsm, action-distance loss at a random start"},
                      {"attack_steps", p.attack_steps},
                      {"eps_255", p.eps_255},
                      {"benign_samples", opt.benign_samples},
                      {"after_attack_samples", opt.after_attack_samples},
                      {"seed", p.seed},
                      {"bundle", opt.bundle_dir.string()},
                      {"bundle_agents_sha256", bundle_sha},
                      {"scenario_sha256", sc.sha256},
                      {"command", opt.command_line},
                      {"wall_time_s", progress.elapsed_s()}};
  write_file_atomic(opt.out_dir / "dataset.json", j.dump(2) + "\n");
  spdlog::info("SHAP data set: {} frames ({} train, {} test) in {}", all.size(), by["train"],
               by["test"], (opt.out_dir / "dataset.bin").string());
  return j;
}

}  // namespace jezero::trainer
