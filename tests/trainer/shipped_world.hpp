#pragma once
// The shipped scenario's world (configs/jezero.toml, its terrain and one
// landing environment), built once per test binary: the terrain is the slow
// part. Every test that flies the environment resets it first.
#include <memory>
#include <string>

#include "sim/landing_env.hpp"
#include "sim/scenario.hpp"
#include "sim/terrain.hpp"

namespace jezero::trainer::test {

struct ShippedWorld {
  sim::Scenario sc = sim::load_scenario(std::string(JEZERO_SOURCE_DIR) + "/configs/jezero.toml");
  std::shared_ptr<const sim::Terrain> terrain =
      std::make_shared<const sim::Terrain>(sim::Terrain::from_scenario(sc));
  sim::LandingEnv env{sc, terrain};
};

inline ShippedWorld& shipped_world() {
  static ShippedWorld w;
  return w;
}

}  // namespace jezero::trainer::test
