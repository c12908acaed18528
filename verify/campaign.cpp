#include "verify/campaign.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <fstream>
#include <stdexcept>

#include "common/atomic_file.hpp"
#include "common/progress.hpp"

namespace jezero::verify {
namespace {

std::filesystem::path resume_file(const std::filesystem::path& dir, std::int64_t index) {
  return dir / fmt::format("run_{:06d}.json", index);
}

bool try_resume(const std::filesystem::path& dir, const PlannedRun& r, EpisodeResult& out) {
  if (dir.empty()) return false;
  std::ifstream in(resume_file(dir, r.index));
  if (!in) return false;
  try {
    out = EpisodeResult::from_json(nlohmann::json::parse(in));
  } catch (const std::exception&) {
    return false;
  }
  return out.run == r.index && out.seed == r.seed && out.pilot == r.pilot &&
         out.attack.kind == r.attack.kind && out.attack.eps_255 == r.attack.eps_255;
}

}  // namespace

nlohmann::json CampaignPlan::to_json() const {
  return {{"first_seed", first_seed},
          {"episodes", episodes},
          {"attacked_episodes", attacked_episodes},
          {"attack", to_string(attack)},
          {"eps_255", eps_255},
          {"detector_every", detector_every}};
}

std::vector<PlannedRun> plan_runs(const CampaignPlan& p) {
  const std::uint64_t last =
      p.first_seed + static_cast<std::uint64_t>(std::max(p.episodes, p.attacked_episodes));
  if (p.first_seed >= (1ULL << 63) || last >= (1ULL << 63) || last < p.first_seed)
    throw std::invalid_argument("seeds must stay below 2^63 (training seeds have bit 63 set)");
  if (p.attacked_episodes > 0 && (p.attack == AttackKind::kNone || p.eps_255.empty()))
    throw std::invalid_argument("attacked episodes need an attack kind and eps strengths");
  std::vector<PlannedRun> runs;
  std::int64_t index = 0;
  for (int i = 0; i < p.episodes; ++i)
    for (Pilot pilot : {Pilot::kFloat, Pilot::kFixed})
      runs.push_back({index++, p.first_seed + static_cast<std::uint64_t>(i), pilot, Attack{}});
  for (int j = 0; j < p.attacked_episodes; ++j) {
    const Attack a{p.attack, p.eps_255[static_cast<std::size_t>(j) % p.eps_255.size()]};
    for (Pilot pilot : {Pilot::kFloat, Pilot::kFixed})
      runs.push_back({index++, p.first_seed + static_cast<std::uint64_t>(j), pilot, a});
  }
  return runs;
}

std::vector<EpisodeResult> run_campaign(const std::vector<PlannedRun>& runs, ClosedLoop& loop,
                                        const MpiWorld& world,
                                        const std::filesystem::path& resume_dir) {
  nlohmann::json mine{{"rank", world.rank()}, {"ok", true}, {"results", nlohmann::json::array()}};
  try {
    if (!resume_dir.empty()) std::filesystem::create_directories(resume_dir);
    std::int64_t share = 0;
    for (const auto& r : runs) share += r.index % world.size() == world.rank() ? 1 : 0;
    Progress progress(world.active() ? fmt::format("verify rank {}", world.rank()) : "verify",
                      share, "flights");
    std::int64_t done = 0, resumed = 0, landed = 0;
    for (const auto& r : runs) {
      if (r.index % world.size() != world.rank()) continue;
      EpisodeResult res;
      if (try_resume(resume_dir, r, res)) {
        ++resumed;
      } else {
        res = loop.fly(r.index, r.seed, r.pilot, r.attack);
        if (!resume_dir.empty())
          write_file_atomic(resume_file(resume_dir, r.index), res.to_json().dump() + "\n");
      }
      landed += res.landed ? 1 : 0;
      mine["results"].push_back(res.to_json());
      progress.update(++done, fmt::format("landed {}/{}", landed, done));
    }
    progress.finish(fmt::format("landed {}/{}, {} resumed", landed, done, resumed));
  } catch (const std::exception& e) {
    mine["ok"] = false;
    mine["error"] = e.what();
    mine["results"] = nlohmann::json::array();
  }
  const std::vector<std::string> parts = world.gather(mine.dump());
  if (!world.root()) return {};
  std::vector<EpisodeResult> all;
  for (const std::string& s : parts) {
    const nlohmann::json j = nlohmann::json::parse(s);
    if (!j.at("ok").get<bool>())
      throw std::runtime_error(
          fmt::format("rank {}: {}", j.at("rank").get<int>(), j.at("error").get<std::string>()));
    for (const auto& r : j.at("results")) all.push_back(EpisodeResult::from_json(r));
  }
  std::sort(all.begin(), all.end(),
            [](const EpisodeResult& a, const EpisodeResult& b) { return a.run < b.run; });
  if (all.size() != runs.size())
    throw std::runtime_error(
        fmt::format("campaign gathered {} of {} flights", all.size(), runs.size()));
  return all;
}

}  // namespace jezero::verify
