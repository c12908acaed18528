#pragma once
// What a bundle's agents need from the scenario they fly in.
#include <string>

#include "nn/bundle.hpp"
#include "sim/scenario.hpp"

namespace jezero::trainer {

// Throws InputError (naming the manifest's field) when an agent was trained
// on frame pairs a different number of control periods apart than the
// scenario's simulator makes ([episode] frame_gap_steps): flown so, its
// velocity features would be off by that ratio.
void check_frame_gaps(const nn::Bundle& b, const std::string& bundle_dir, const sim::Scenario& sc);

}  // namespace jezero::trainer
