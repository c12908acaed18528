#pragma once
// The stored ids of one band segment's frames, so that every observation
// (I_t, I_(t-k)) of the segment refers to frames stored once, whatever the
// band's frame gap k ([episode] frame_gap_steps). Entering a segment stores
// the frames back to the environment's previous one; each step adds one.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "sim/landing_env.hpp"

namespace jezero::trainer {

template <class Id>
class FrameChain {
 public:
  // `add(bytes)` stores one HWC frame and returns its id.
  template <class Add>
  void enter(const sim::LandingEnv& env, Add&& add) {
    ids_.clear();
    const int back = env.previous_steps_back();
    // The oldest is the observation's own previous frame (what a tamper left).
    if (back > 0) ids_.push_back(add(env.observation().previous.ptr<std::uint8_t>()));
    for (int j = back - 1; j >= 1; --j)
      ids_.push_back(add(env.recent_frame(j).ptr<std::uint8_t>()));
    ids_.push_back(add(env.observation().current.ptr<std::uint8_t>()));
    back_ = back;
  }
  // The frame the environment has just taken, stored as `id`. A step that
  // leaves the band may ask for more history than the segment holds: its
  // observation is only the transition's last, so the oldest kept stands in.
  void push(Id id, const sim::LandingEnv& env) {
    ids_.push_back(id);
    back_ = std::min(env.previous_steps_back(), static_cast<int>(ids_.size()) - 1);
  }
  // Before push: the id the frame the environment has just taken will have
  // as its previous one (-1: itself, after a reset).
  Id previous_after(const sim::LandingEnv& env) const {
    const auto back = std::min(static_cast<std::size_t>(env.previous_steps_back()), ids_.size());
    return back == 0 ? Id{-1} : ids_[ids_.size() - back];
  }
  Id current() const { return ids_.back(); }
  Id previous() const { return ids_[ids_.size() - 1 - static_cast<std::size_t>(back_)]; }

 private:
  std::vector<Id> ids_;
  int back_ = 0;
};

}  // namespace jezero::trainer
