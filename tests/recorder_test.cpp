#include "supercav/recorder.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace {

using namespace supercav;

PlaningContact planing(double immersion, double force) {
  PlaningContact c;
  c.mode = PlaningMode::bottom_planing;
  c.immersion = immersion;
  c.force = force;
  return c;
}

TEST(Recorder, MetricsCoverEveryStepAndTheTrajectoryEveryDecimatedOne) {
  const VehicleParams vehicle;
  ValidityEnvelope envelope;
  envelope.max_angle_of_attack = 0.4;
  Recorder recorder(vehicle, envelope, 2, 4);  // steps 0..4, rows at 0, 2, 4
  const ReferencePose ref{};
  Plant::State y = Plant::State::Zero(), rates = Plant::State::Zero();
  const PlaningContact contacts[] = {PlaningContact{}, planing(0.01, 1.0), planing(0.03, -2.0), PlaningContact{},
                                     planing(0.02, 0.5)};
  for (std::size_t k = 0; k < 5; ++k) {
    y[0] = 0.1 * static_cast<double>(k);  // z error 0, 0.1, ..., 0.4
    y[4] = -0.2 * static_cast<double>(k);
    rates[5] = 3.0 * static_cast<double>(k);
    recorder.record_step(k, 1e-4 * static_cast<double>(k), y, rates, Deflection::Zero(), ref, contacts[k], 0.04);
  }
  recorder.record_sample(false);
  recorder.record_sample(true);
  recorder.record_sample(false);
  recorder.record_sample(true);
  recorder.finish(4e-4);
  const Metrics& m = recorder.metrics();
  EXPECT_FALSE(m.diverged);
  EXPECT_TRUE(m.stop_reason.empty());
  EXPECT_DOUBLE_EQ(m.max_abs_z_error, 0.4);
  EXPECT_DOUBLE_EQ(m.rms_z_error, std::sqrt((0.01 + 0.04 + 0.09 + 0.16) / 5.0));
  EXPECT_DOUBLE_EQ(m.max_immersion, 0.03);
  EXPECT_DOUBLE_EQ(m.max_abs_planing_force, 2.0 * force_scale(vehicle));
  EXPECT_DOUBLE_EQ(m.planing_fraction, 3.0 / 5.0);
  EXPECT_EQ(m.planing_episodes, 2);
  EXPECT_DOUBLE_EQ(m.max_abs_delta_f, 0.8);
  EXPECT_DOUBLE_EQ(m.max_abs_delta_c_rate, 12.0);
  EXPECT_DOUBLE_EQ(m.max_abs_delta_f_rate, 0.0);
  EXPECT_DOUBLE_EQ(m.clamped_fraction, 0.5);
  const Trajectory tr = recorder.take_trajectory();
  ASSERT_EQ(tr.rows(), 3u);
  EXPECT_DOUBLE_EQ(tr.columns[1][1], 0.2);
  EXPECT_DOUBLE_EQ(tr.columns[15][1], -2.0 * force_scale(vehicle));  // newtons, the row of step 2
  // The fin deflection -0.2 k at rest is its angle of attack: -0.6 at step 3 leaves 0.4 rad.
  EXPECT_FALSE(m.valid);
  EXPECT_DOUBLE_EQ(m.invalid_at, 3e-4);
  EXPECT_EQ(m.invalid_reason, "fin angle of attack -0.6 rad exceeds validity.max_angle_of_attack = 0.4 rad");
}

TEST(Recorder, AStopReasonMarksTheRunDiverged) {
  Recorder recorder(VehicleParams{}, ValidityEnvelope{}, 1, 10);
  recorder.record_step(0, 0.0, Plant::State::Zero(), Plant::State::Zero(), Deflection::Zero(), ReferencePose{},
                       PlaningContact{}, 0.04);
  recorder.finish(0.5, "controller: infeasible");
  EXPECT_TRUE(recorder.metrics().diverged);
  EXPECT_DOUBLE_EQ(recorder.metrics().diverged_at, 0.5);
  EXPECT_EQ(recorder.metrics().stop_reason, "controller: infeasible");
  EXPECT_TRUE(recorder.metrics().valid);
  recorder.reset();
  EXPECT_FALSE(recorder.metrics().diverged);
  EXPECT_TRUE(recorder.metrics().stop_reason.empty());
}

TEST(Recorder, ReservesEveryDecimatedRowAndTheLast) {
  // Steps 0..1000 every 10th: rows 0, 10, ..., 1000 and room for the final row.
  EXPECT_EQ(Recorder::reserved_bytes(10, 1000), 102u * trajectory_columns.size() * sizeof(double));
  EXPECT_EQ(Recorder::reserved_bytes(1, 4), 6u * trajectory_columns.size() * sizeof(double));
}

}  // namespace

namespace {

PlaningContact in_mode(PlaningMode mode) {
  PlaningContact c;
  c.mode = mode;
  return c;
}

using namespace supercav;

// Modes step by step (t = 0.1 k), each episode by hand: [start, end) of its steps.
TEST(Recorder, PlaningEpisodesComeFromEveryStepNotFromTheDecimatedRows) {
  using enum PlaningMode;
  const PlaningMode modes[] = {free_flight,    bottom_planing, free_flight, free_flight, top_planing,
                               bottom_planing, free_flight,    top_planing};
  constexpr std::size_t last = std::size(modes) - 1;
  Recorder recorder(VehicleParams{}, ValidityEnvelope{}, 1000, last);  // rows only at steps 0 and 7
  for (std::size_t k = 0; k <= last; ++k) {
    recorder.record_step(k, 0.1 * static_cast<double>(k), Plant::State::Zero(), Plant::State::Zero(),
                         Deflection::Zero(), ReferencePose{}, in_mode(modes[k]), 0.04);
  }
  recorder.finish(0.75);  // ends in contact: the last episode closes at the end of the run
  const std::vector<PlaningEpisode> episodes = recorder.take_planing_episodes();
  ASSERT_EQ(episodes.size(), 3u);
  EXPECT_EQ(static_cast<int>(episodes.size()), recorder.metrics().planing_episodes);
  EXPECT_DOUBLE_EQ(episodes[0].start, 0.1);
  EXPECT_DOUBLE_EQ(episodes[0].end, 0.2);
  EXPECT_EQ(episodes[0].mode, bottom_planing);
  EXPECT_DOUBLE_EQ(episodes[1].start, 0.4);  // top, then bottom without free flight: one episode
  EXPECT_DOUBLE_EQ(episodes[1].end, 0.6);
  EXPECT_EQ(episodes[1].mode, top_planing);
  EXPECT_DOUBLE_EQ(episodes[2].start, 0.7);
  EXPECT_DOUBLE_EQ(episodes[2].end, 0.75);
  EXPECT_EQ(episodes[2].mode, top_planing);
  EXPECT_EQ(recorder.take_trajectory().rows(), 2u);
}

TEST(Recorder, ResetForgetsTheEpisodesOfTheLastRun) {
  Recorder recorder(VehicleParams{}, ValidityEnvelope{}, 1, 1);
  recorder.record_step(0, 0.0, Plant::State::Zero(), Plant::State::Zero(), Deflection::Zero(), ReferencePose{},
                       in_mode(PlaningMode::bottom_planing), 0.04);
  recorder.reset();
  recorder.finish(0.0);
  EXPECT_TRUE(recorder.take_planing_episodes().empty());
}

}  // namespace
