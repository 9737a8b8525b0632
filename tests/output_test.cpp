#include "supercav/output.hpp"
#include "supercav/closed_loop.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdlib>
#include <random>
#include <fstream>
#include <unistd.h>
#include <sstream>

namespace {

using namespace supercav;
namespace fs = std::filesystem;

std::string read(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

class OutputTest : public ::testing::Test {
 protected:
  fs::path dir = fs::temp_directory_path() / ("supercav_output_test_" + std::to_string(::getpid()));
  void SetUp() override { fs::remove_all(dir); }
  void TearDown() override { fs::remove_all(dir); }
};

TEST_F(OutputTest, RunFolderHoldsItsFourFilesAndTheMarker) {
  Scenario s = paper_scenario();
  s.simulation.duration = 0.05;
  const SimulationResult r = simulate(s);
  write_run(dir / "run", s, r, ExportFormat::csv, false);
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  EXPECT_EQ(names, std::vector<std::string>{"run"});
  names.clear();
  for (const auto& e : fs::directory_iterator(dir / "run")) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  EXPECT_EQ(names, (std::vector<std::string>{".supercav", "metrics.json", "planing_episodes.csv", "scenario.toml", "trajectory.csv"}));
  const std::string csv = read(dir / "run/trajectory.csv");
  EXPECT_EQ(csv.substr(0, csv.find('\n')),
            "t,z,theta,w,q,delta_f,delta_c,delta_f_cmd,delta_c_cmd,z_ref,theta_ref,mode,immersion,offset,gap,"
            "planing_force");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), static_cast<long>(r.trajectory.rows() + 1));
  const auto metrics = nlohmann::json::parse(read(dir / "run/metrics.json"));
  EXPECT_EQ(metrics["diverged"], false);
  EXPECT_TRUE(metrics["diverged_at"].is_null());
  EXPECT_DOUBLE_EQ(metrics["max_abs_z_error"].get<double>(), r.metrics.max_abs_z_error);
  for (const char* key : {"rms_z_error", "max_abs_z_error", "max_immersion", "planing_fraction", "max_abs_delta_f",
                          "max_abs_delta_c", "max_abs_q"}) {
    EXPECT_TRUE(metrics.contains(key)) << key;
  }
  const Scenario again = parse_scenario(read(dir / "run/scenario.toml"), "scenario.toml");
  EXPECT_EQ(simulate(again).trajectory.columns, r.trajectory.columns);
}

TEST_F(OutputTest, CsvNumbersReadBackExactlyAndModeIsAnInteger) {
  Trajectory t;
  for (auto& c : t.columns) c = {0.1 + 1e-17, 1.0 / 3.0};
  t.columns[11] = {1.0, 2.0};
  const std::string csv = trajectory_csv(t);
  std::stringstream rows(csv.substr(csv.find('\n') + 1));
  std::string cell;
  std::getline(rows, cell, ',');
  EXPECT_EQ(std::stod(cell), 0.1 + 1e-17);
  for (int i = 0; i < 11; ++i) std::getline(rows, cell, ',');
  EXPECT_EQ(cell, "1");
}

// Every cell of a trajectory with awkward doubles (extremes, subnormals, -0,
// random bit patterns) parses back to the identical double (strtod, bit for bit).
TEST_F(OutputTest, TrajectoryCellsParseBackToTheSameDoubles) {
  std::vector<double> values = {0.0, -0.0, 1.0, -1.0, 0.1, 1.0 / 3.0, 1e-300, -4.9e-324, 2.2250738585072014e-308,
                                1.7976931348623157e308, 123456789012345678.0, 1e21, 1e-7, 5e-324};
  std::mt19937_64 bits(7);
  while (values.size() < 2000) {
    const double v = std::bit_cast<double>(bits());
    if (std::isfinite(v)) values.push_back(v);
  }
  Trajectory t;
  for (auto& c : t.columns) c = values;
  t.columns[11].assign(values.size(), 2.0);
  const std::string csv = trajectory_csv(t);
  std::stringstream text(csv.substr(csv.find('\n') + 1));
  std::string line;
  for (std::size_t r = 0; std::getline(text, line); ++r) {
    std::stringstream cells(line);
    std::string cell;
    for (std::size_t c = 0; std::getline(cells, cell, ','); ++c) {
      const double expected = c == 11 ? 2.0 : values[r];
      EXPECT_EQ(std::bit_cast<std::uint64_t>(std::strtod(cell.c_str(), nullptr)), std::bit_cast<std::uint64_t>(expected))
          << "row " << r << " column " << c << ": " << cell;
    }
  }
}

TEST_F(OutputTest, PaperTrajectoryCellsReadBackAsTheRecordedDoubles) {
  Scenario s = paper_scenario();
  s.simulation.duration = 0.5;
  const Trajectory t = simulate(s).trajectory;
  const std::string csv = trajectory_csv(t);
  std::stringstream text(csv.substr(csv.find('\n') + 1));
  std::string line;
  std::size_t rows = 0;
  for (; std::getline(text, line); ++rows) {
    std::stringstream cells(line);
    std::string cell;
    for (std::size_t c = 0; std::getline(cells, cell, ','); ++c) {
      ASSERT_EQ(std::strtod(cell.c_str(), nullptr), t.columns[c][rows]) << "row " << rows << " column " << c;
    }
  }
  EXPECT_EQ(rows, t.rows());
}

TEST_F(OutputTest, RowsInBlocksJoinToTheWholeCsv) {
  Trajectory t;
  for (auto& c : t.columns) c = {0.5, 0.25, 0.125};
  std::string blocks = trajectory_csv_header();
  append_trajectory_csv_rows(blocks, t, 0, 2);
  append_trajectory_csv_rows(blocks, t, 2, 2);  // an empty block adds nothing
  append_trajectory_csv_rows(blocks, t, 2, 3);
  EXPECT_EQ(trajectory_csv(t), blocks);
}

TEST_F(OutputTest, StreamedTrajectoryMatchesTheWholeCsv) {
  Scenario s = paper_scenario();
  s.simulation.duration = 3.0;
  s.simulation.decimate = 1;  // more rows than one block
  const SimulationResult r = simulate(s);
  ASSERT_GT(r.trajectory.rows(), 1000u);  // many blocks
  write_run(dir / "run", s, r, ExportFormat::csv, false);
  EXPECT_EQ(read(dir / "run/trajectory.csv"), trajectory_csv(r.trajectory));
}

TEST_F(OutputTest, AnEarlierRunIsReplacedOnlyWithReplace) {
  Scenario s = paper_scenario();
  s.simulation.duration = 0.01;
  const SimulationResult r = simulate(s);
  write_run(dir / "run", s, r, ExportFormat::csv, false);
  EXPECT_THROW(write_run(dir / "run", s, r, ExportFormat::csv, false), InputError);
  write_run(dir / "run", s, r, ExportFormat::csv, true);
  EXPECT_TRUE(fs::exists(dir / "run/metrics.json"));
}

}  // namespace
