#pragma once
// The batch engine's entry for a caller that has grouped its runs itself (the
// sweep pool's claims), which simulate_batch would otherwise check again at one
// scenario text (to_toml) per run.

#include "supercav/batch_simulator.hpp"

#include <span>
#include <vector>

namespace supercav::detail {

/// simulate_batch without its checks: `scenarios` must be batchable and of one
/// batch shape (one_batch_shape), and this processor must have `set`.
std::vector<SimulationResult> simulate_one_shape(std::span<const Scenario> scenarios, InstructionSet set);

}  // namespace supercav::detail
