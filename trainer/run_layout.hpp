#pragma once
// Where a training run keeps its files (runs/NAME/...).
#include <filesystem>
#include <string>

namespace jezero::trainer {

struct RunLayout {
  std::filesystem::path root;
  std::filesystem::path checkpoints() const { return root / "checkpoints"; }
  std::filesystem::path demos() const { return checkpoints() / "demonstrations.bin"; }
  std::filesystem::path estimator(int k) const {
    return checkpoints() / ("agent" + std::to_string(k) + "_estimator.bin");
  }
  std::filesystem::path dagger(int k) const {  // the last finished DAgger round
    return checkpoints() / ("agent" + std::to_string(k) + "_dagger.bin");
  }
  std::filesystem::path sac(int k) const {
    return checkpoints() / ("agent" + std::to_string(k) + "_sac.bin");
  }
  std::filesystem::path actor_done(int k) const {
    return checkpoints() / ("agent" + std::to_string(k) + "_actor.bin");
  }
  std::filesystem::path handover(int k) const {  // start states of agent k
    return checkpoints() / ("agent" + std::to_string(k) + "_start_states.bin");
  }
  std::filesystem::path curve(int k) const {
    return checkpoints() / ("agent" + std::to_string(k) + "_curve.bin");
  }
  std::filesystem::path curve_csv(int k) const {
    return root / ("learning_curve_agent" + std::to_string(k) + ".csv");
  }
  std::filesystem::path bundle() const { return root / "bundle"; }
  std::filesystem::path eval() const { return root / "eval"; }
};

}  // namespace jezero::trainer
