#include "supercav/planing.hpp"

namespace supercav {

PlaningForceGradient planing_force_gradient(const VehicleParams& p, double gap, double immersion, double angle) {
  PlaningForceGradient g;
  if (!(immersion > 0.0)) return g;
  const double h = immersion, k = p.V * p.V / p.L;
  const double ratio = gap / (h + gap);
  const double bracket = 1.0 - ratio * ratio;
  const double depth_factor = (p.R + h) / (p.R + 2.0 * h);
  const double d_bracket = 2.0 * ratio * ratio / (h + gap);
  const double d_depth_factor = -p.R / ((p.R + 2.0 * h) * (p.R + 2.0 * h));
  g.d_offset = -k * angle * (d_bracket * depth_factor + bracket * d_depth_factor);
  g.d_angle = -k * bracket * depth_factor;
  g.d_state << g.d_offset, p.L * g.d_offset + g.d_angle, 0.0, 0.0;
  g.d_delayed << -g.d_offset, -g.d_angle, g.d_angle / p.V, 0.0;
  return g;
}

}  // namespace supercav
