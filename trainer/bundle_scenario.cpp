#include "trainer/bundle_scenario.hpp"

#include <fmt/format.h>

#include <filesystem>

#include "common/input_error.hpp"

namespace jezero::trainer {

static_assert(nn::kMaxFrameGapSteps == sim::kMaxFrameGapSteps);

void check_frame_gaps(const nn::Bundle& b, const std::string& bundle_dir, const sim::Scenario& sc) {
  const auto& want = sc.episode.frame_gap_steps;
  for (const nn::AgentModel& a : b.agents) {
    if (a.index < 1 || a.index > static_cast<int>(want.size())) continue;
    const int scenario_gap = want[static_cast<std::size_t>(a.index - 1)];
    if (a.frame_gap_steps == scenario_gap) continue;
    throw InputError(
        (std::filesystem::path(bundle_dir) / nn::kManifestFile).string(),
        fmt::format("agents[{}].frame_gap_steps", a.index - 1),
        fmt::format("agent {} takes frame pairs {} control periods apart, but scenario {} makes "
                    "them {} apart ([episode] frame_gap_steps); fly it on the scenario it was "
                    "trained on",
                    a.index, a.frame_gap_steps, sc.file.string(), scenario_gap));
  }
}

}  // namespace jezero::trainer
