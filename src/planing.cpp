#include "supercav/planing.hpp"

namespace supercav {

double transom_offset(double L, const PlantState& x, const PlantState& x_delayed) {
  return x[0] + L * x[1] - x_delayed[0];
}

double cavity_axis_angle(double V, const PlantState& x, const PlantState& x_delayed) {
  return x[1] - x_delayed[1] + x_delayed[2] / V;
}

PlaningContact planing_contact(const VehicleParams& p, const PlantState& x,
                               const PlantState& x_delayed, double gap) {
  PlaningContact c;
  c.offset = transom_offset(p.L, x, x_delayed);
  if (c.offset > gap) {
    c.mode = PlaningMode::bottom_planing;
  } else if (c.offset < -gap) {
    c.mode = PlaningMode::top_planing;
  } else {
    return c;
  }
  const double s = c.mode == PlaningMode::bottom_planing ? 1.0 : -1.0;
  c.immersion = s * c.offset - gap;
  c.angle = s * cavity_axis_angle(p.V, x, x_delayed);
  // With h' = h/R and R' = gap/R: R'/(h'+R') = gap/(s e) and
  // (1+h')/(1+2h') = (R+h)/(R+2h), which saves two divisions in the hot path.
  const double ratio = gap / (s * c.offset);
  const double depth_factor = (p.R + c.immersion) / (p.R + 2.0 * c.immersion);
  c.force = -s * (p.V * p.V / p.L) * (1.0 - ratio * ratio) * depth_factor * c.angle;
  return c;
}

}  // namespace supercav
