#include "trainer/ensemble.hpp"

#include <map>

#include "common/input_error.hpp"

namespace jezero::trainer {
namespace fs = std::filesystem;

EnsembleDraw parse_ensemble_draw(const std::string& text, const std::string& option) {
  const auto colon = text.find(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 == text.size())
    throw InputError(option, "",
                     "expected AGENT:BUNDLE (e.g. 2:runs/d2/bundle), got '" + text + "'");
  EnsembleDraw d;
  const std::string k = text.substr(0, colon);
  if (k.find_first_not_of("0123456789") != std::string::npos || k.size() > 2)
    throw InputError(option, "", "expected an agent number before ':', got '" + k + "'");
  d.agent = std::stoi(k);
  d.bundle = text.substr(colon + 1);
  return d;
}

nn::Bundle assemble_ensemble(const fs::path& base, const std::vector<EnsembleDraw>& draws) {
  nn::Bundle b = nn::read_bundle(base);
  const std::string base_arch = b.arch.describe();
  // Per agent, the SHA-256 of each network already flying, and what it is.
  std::vector<std::map<std::string, std::string>> flying(b.agents.size());
  for (std::size_t i = 0; i < b.agents.size(); ++i) {
    const nn::AgentModel& a = b.agents[i];
    flying[i][b.file_sha256.at(a.file)] = "the base bundle's own agent " + std::to_string(a.index);
    for (const nn::EnsembleMember& e : a.ensemble)
      flying[i][b.file_sha256.at(e.file)] = "already in the ensemble (as " + e.file + ")";
  }
  for (const EnsembleDraw& d : draws) {
    const std::string manifest = (d.bundle / nn::kManifestFile).string();
    if (d.agent < 1 || d.agent > static_cast<int>(b.agents.size()))
      throw InputError(manifest, "agents",
                       "agent " + std::to_string(d.agent) + " is not in the base bundle " +
                           base.string() + " (it has " + std::to_string(b.agents.size()) + ")");
    const nn::Bundle other = nn::read_bundle(d.bundle);
    if (other.arch.describe() != base_arch)
      throw InputError(
          manifest, "arch",
          "expected the base bundle's networks (" + base_arch + "), got " + other.arch.describe());
    const auto i = static_cast<std::size_t>(d.agent - 1);
    if (other.agents.size() <= i)
      throw InputError(manifest, "agents", "has no agent " + std::to_string(d.agent));
    const nn::AgentModel& src = other.agents[i];
    nn::AgentModel& dst = b.agents[i];
    const std::string field = "agents[" + std::to_string(i) + "]";
    if (src.band.min_m != dst.band.min_m || src.band.max_m != dst.band.max_m)
      throw InputError(
          manifest, field + ".altitude_min_m",
          "the draw flies another altitude band than the base's agent " + std::to_string(d.agent));
    if (src.frame_gap_steps != dst.frame_gap_steps)
      throw InputError(manifest, field + ".frame_gap_steps",
                       "expected the base's " + std::to_string(dst.frame_gap_steps) +
                           " (an ensemble's networks read the same frame pair), got " +
                           std::to_string(src.frame_gap_steps));
    if (!src.ensemble.empty())
      throw InputError(manifest, field + ".ensemble",
                       "the draw is itself an ensemble (" + src.ensemble.front().file +
                           ", ...); add the bundles of its networks instead");
    // A network already in the ensemble would only weigh its errors twice.
    const std::string& hash = other.file_sha256.at(src.file);
    if (const auto f = flying[i].find(hash); f != flying[i].end())
      throw InputError(manifest, field + ".file", src.file + " is " + f->second);
    const std::string name =
        "agent" + std::to_string(d.agent) + "_draw" + std::to_string(dst.networks() + 1) + ".onnx";
    flying[i][hash] = "already in the ensemble (as " + name + ")";
    dst.ensemble.push_back({name, src.graph});
  }
  return b;
}

}  // namespace jezero::trainer
