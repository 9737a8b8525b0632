#include "supercav/planing.hpp"

namespace supercav {

PlaningForceGradient planing_force_gradient(const VehicleParams& p, const PlantState& x,
                                            const PlantState& x_delayed, double gap) {
  PlaningForceGradient g;
  g.d_state.setZero();
  g.d_delayed.setZero();
  const PlaningContact c = planing_contact(p, x, x_delayed, gap);
  g.force = c.force;
  if (c.mode == PlaningMode::free_flight) return g;
  const double s = c.mode == PlaningMode::bottom_planing ? 1.0 : -1.0;
  const double h = c.immersion, k = p.V * p.V / p.L;
  const double alpha_g = cavity_axis_angle(p.V, x, x_delayed);
  const double ratio = gap / (h + gap);
  const double bracket = 1.0 - ratio * ratio;
  const double depth_factor = (p.R + h) / (p.R + 2.0 * h);
  const double d_bracket = 2.0 * ratio * ratio / (h + gap);
  const double d_depth_factor = -p.R / ((p.R + 2.0 * h) * (p.R + 2.0 * h));
  const double d_offset = -s * k * alpha_g * (d_bracket * depth_factor + bracket * d_depth_factor);
  const double d_angle = -k * bracket * depth_factor;
  g.d_state << d_offset, p.L * d_offset + d_angle, 0.0, 0.0;
  g.d_delayed << -d_offset, -d_angle, d_angle / p.V, 0.0;
  return g;
}

}  // namespace supercav
