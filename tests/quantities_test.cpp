// The quantity tables describe exactly the keys, metrics and columns the engine
// has, in the same order, each with a unit and a meaning.

#include "supercav/quantities.hpp"

#include "supercav/scenario.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace supercav {
namespace {

std::vector<std::string> names_of(std::span<const Quantity> table) {
  std::vector<std::string> names;
  for (const Quantity& q : table) names.emplace_back(q.name);
  return names;
}

void expect_described(std::span<const Quantity> table) {
  for (const Quantity& q : table) {
    EXPECT_FALSE(q.unit.empty()) << q.name << " has no unit";
    EXPECT_FALSE(q.meaning.empty()) << q.name << " has no meaning";
    EXPECT_FALSE(q.label.empty()) << q.name << " has no label";
  }
}

TEST(Quantities, EveryScenarioKeyInOrder) {
  EXPECT_EQ(names_of(scenario_key_quantities), scenario_keys());
  expect_described(scenario_key_quantities);
}

TEST(Quantities, EveryMetricInOrder) {
  std::vector<std::string> metrics;
  for_each_metric(Metrics{}, [&](std::string_view name, auto) { metrics.emplace_back(name); });
  EXPECT_EQ(names_of(metric_quantities), metrics);
  expect_described(metric_quantities);
}

TEST(Quantities, EveryTrajectoryColumnInOrder) {
  EXPECT_EQ(names_of(trajectory_quantities), std::vector<std::string>(trajectory_columns.begin(), trajectory_columns.end()));
  expect_described(trajectory_quantities);
}

TEST(Quantities, FindByName) {
  ASSERT_NE(find_quantity(scenario_key_quantities, "actuator.bandwidth"), nullptr);
  EXPECT_EQ(find_quantity(scenario_key_quantities, "actuator.bandwidth")->unit, "rad/s");
  EXPECT_EQ(find_quantity(metric_quantities, "actuator.bandwidth"), nullptr);
}

}  // namespace
}  // namespace supercav
