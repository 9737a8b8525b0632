#pragma once
/// Planing of the afterbody on the cavity wall: the switched, delayed part of the
/// model (docs/model.md section 4; paper eqs. 1-4).

#include "supercav/vehicle.hpp"

namespace supercav {

/// Flight mode, numbered as in the trajectory file.
enum class PlaningMode : int {
  free_flight = 0,     ///< |e| <= gap: the transom is inside the cavity
  bottom_planing = 1,  ///< e > gap: the transom touches the lower wall
  top_planing = 2,     ///< e < -gap: the transom touches the upper wall
};

/// Transom offset from the cavity centre, m: e = z + L theta - z(t - tau).
/// The cavity centre at the transom lies on the nose's path tau seconds ago.
double transom_offset(double L, const PlantState& x, const PlantState& x_delayed);

/// Angle between body axis and cavity axis at the transom, rad:
/// alpha_g = theta - theta(t - tau) + w(t - tau) / V.
double cavity_axis_angle(double V, const PlantState& x, const PlantState& x_delayed);

/// Contact of the transom with the wall for one instant.
struct PlaningContact {
  PlaningMode mode = PlaningMode::free_flight;
  double offset = 0.0;     ///< e, m
  double immersion = 0.0;  ///< h = s e - gap, m (0 in free flight)
  double angle = 0.0;      ///< alpha = s alpha_g, rad (0 in free flight)
  double force = 0.0;      ///< F_p per unit rho pi R^2 L, m/s^2, positive down
};

/// Mode, immersion and planing force for a gap `gap` (m, > 0):
///
///   s = +1 (bottom) or -1 (top),  h' = h/R,  R' = gap/R,
///   F_p = -s (V^2/L) [1 - (R'/(h'+R'))^2] (1+h')/(1+2h') alpha.
///
/// The bracket vanishes at h = 0, so the force is continuous across the switch.
/// A steady cavity is assumed (dRc/dt = 0).
PlaningContact planing_contact(const VehicleParams& p, const PlantState& x,
                               const PlantState& x_delayed, double gap);

}  // namespace supercav
