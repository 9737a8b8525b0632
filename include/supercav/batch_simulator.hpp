#pragma once
/// Several runs of one shape in lock-step, one per lane of a Batch
/// (docs/speed.md): the same physics templates as a single run, instantiated
/// for Batch, so each run's metrics and trajectory equal its single run's bit for bit.

#include "supercav/scenario.hpp"
#include "supercav/simulator.hpp"

#include <span>
#include <string>
#include <vector>

namespace supercav {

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

/// Simulates `scenarios`, which must all be batchable and of one batch shape
/// (std::invalid_argument otherwise), Batch::size runs at a time; returns the
/// results in order, each equal to simulate(scenario) bit for bit. Throws
/// InputError as simulate() does.
std::vector<SimulationResult> simulate_batch(std::span<const Scenario> scenarios);

}  // namespace supercav
