#pragma once
/// Several runs of one shape in lock-step, one per lane of a Batch
/// (docs/speed.md): the same physics templates as a single run, instantiated
/// for Batch, so each run's metrics and trajectory equal its single run's bit for bit.

#include "supercav/scenario.hpp"
#include "supercav/simulator.hpp"

#include <cstddef>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace supercav {

/// The vector instruction sets the batch engine is compiled for: the build's
/// own (`baseline`: SSE2 on x86-64, 2 lanes) and, in optimised x86-64 builds,
/// AVX2 (4 lanes) and AVX-512F (8 lanes), each used only where the processor
/// has it (docs/speed.md).
enum class InstructionSet { baseline, avx2, avx512 };

/// The sets this build has and this processor can run, narrowest first (always
/// `baseline`).
std::vector<InstructionSet> batch_instruction_sets();
/// The last of batch_instruction_sets(): what simulate_batch uses by default.
InstructionSet widest_batch_instruction_set();
/// Runs one batch of `set` carries; std::invalid_argument for a set this build
/// does not have (the wide sets exist on x86-64 only).
std::size_t batch_lanes(InstructionSet set);
/// "baseline", "avx2" or "avx512"; std::invalid_argument as batch_lanes.
std::string_view instruction_set_name(InstructionSet set);

/// Whether `scenario` can run in a batch: its controller is the paper's
/// (controller.type = "feedback_linearizing"), whose law is written for Batch.
bool batchable(const Scenario& scenario);

/// The batch shape of a batchable scenario: its whole scenario text (to_toml)
/// with the keys a lane may vary blanked: cavity.noise.seed, cavity.noise.amplitude,
/// cavity.noise.bandwidth, cavity.Rc and simulation.max_depth_error. Runs of equal
/// shape share the time grid (dt, duration, sample time, decimation), the
/// vehicle but for its gap, the actuators, the manoeuvre and the controller
/// settings, and can advance in the lanes of one batch.
std::string batch_shape(const Scenario& scenario);

/// Whether all `scenarios` are batchable and of one batch shape (true for none).
bool one_batch_shape(std::span<const Scenario> scenarios);

/// Simulates `scenarios`, which must all be batchable and of one batch shape
/// (std::invalid_argument otherwise), batch_lanes(set) runs at a time; returns
/// the results in order, each equal to simulate(scenario) bit for bit whatever
/// the set. std::invalid_argument for a set this build or this processor does
/// not have; InputError as simulate() throws it.
std::vector<SimulationResult> simulate_batch(std::span<const Scenario> scenarios, InstructionSet set);
/// simulate_batch with the widest set.
std::vector<SimulationResult> simulate_batch(std::span<const Scenario> scenarios);

}  // namespace supercav
