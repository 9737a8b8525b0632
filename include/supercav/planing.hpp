#pragma once
/// Planing of the afterbody on the cavity wall: the switched, delayed part of the
/// model (docs/model.md section 4; paper eqs. 1-4).

#include "supercav/lanes.hpp"
#include "supercav/vehicle.hpp"

#include <type_traits>

namespace supercav {

/// Flight mode, numbered as in the trajectory file.
enum class PlaningMode : int {
  free_flight = 0,     ///< |e| <= gap: the transom is inside the cavity
  bottom_planing = 1,  ///< e > gap: the transom touches the lower wall
  top_planing = 2,     ///< e < -gap: the transom touches the upper wall
};

/// Transom offset from the cavity centre, m: e = z + L theta - z(t - tau).
/// The cavity centre at the transom lies on the nose's path tau seconds ago.
template <class T>
T transom_offset(double L, const Vec4<T>& x, const Vec4<T>& x_delayed) {
  return x[0] + L * x[1] - x_delayed[0];
}

/// Angle between body axis and cavity axis at the transom, rad:
/// alpha_g = theta - theta(t - tau) + w(t - tau) / V.
template <class T>
T cavity_axis_angle(double V, const Vec4<T>& x, const Vec4<T>& x_delayed) {
  return x[1] - x_delayed[1] + x_delayed[2] / V;
}

/// The flight mode as T holds it: the enum for one run, the mode numbers per lane
/// for a Batch.
template <class T>
using ModeOf = std::conditional_t<std::is_same_v<T, double>, PlaningMode, T>;

/// Contact of the transom with the wall for one instant (per lane for a Batch).
template <class T>
struct BasicPlaningContact {
  ModeOf<T> mode = ModeOf<T>(0);  ///< PlaningMode::free_flight
  T offset = T(0.0);     ///< e, m
  T immersion = T(0.0);  ///< h = s e - gap, m (0 in free flight)
  T angle = T(0.0);      ///< alpha = s alpha_g, rad (0 in free flight)
  T force = T(0.0);      ///< F_p per unit rho pi R^2 L, m/s^2, positive down
};
using PlaningContact = BasicPlaningContact<double>;

/// Mode, immersion and planing force for a gap `gap` (m, > 0):
///
///   s = +1 (bottom) or -1 (top),  h' = h/R,  R' = gap/R,
///   F_p = -s (V^2/L) [1 - (R'/(h'+R'))^2] (1+h')/(1+2h') alpha.
///
/// The bracket vanishes at h = 0, so the force is continuous across the switch.
/// A steady cavity is assumed (dRc/dt = 0). Lanes in free flight keep zeros; the
/// formula is skipped when no lane planes.
template <class T>
[[gnu::always_inline]] inline BasicPlaningContact<T> planing_contact(const VehicleParams& p, const Vec4<T>& x, const Vec4<T>& x_delayed,
                                       const T& gap) {
  BasicPlaningContact<T> c;
  c.offset = transom_offset(p.L, x, x_delayed);
  const auto bottom = c.offset > gap;
  const auto top = c.offset < -gap;
  const auto planing = bottom || top;
  if (!any(planing)) return c;
  const T s = select(bottom, T(1.0), T(-1.0));
  const T immersion = s * c.offset - gap;
  const T angle = s * cavity_axis_angle(p.V, x, x_delayed);
  // With h' = h/R and R' = gap/R: R'/(h'+R') = gap/(s e) and
  // (1+h')/(1+2h') = (R+h)/(R+2h), which saves two divisions in the hot path.
  const T ratio = gap / (s * c.offset);
  const T depth_factor = (p.R + immersion) / (p.R + 2.0 * immersion);
  const T force = -s * (p.V * p.V / p.L) * (1.0 - ratio * ratio) * depth_factor * angle;
  if constexpr (std::is_same_v<T, double>) {
    c.mode = bottom ? PlaningMode::bottom_planing : PlaningMode::top_planing;
  } else {
    c.mode = select(bottom, T(1.0), select(top, T(2.0), T(0.0)));
  }
  c.immersion = select(planing, immersion, T(0.0));
  c.angle = select(planing, angle, T(0.0));
  c.force = select(planing, force, T(0.0));
  return c;
}

/// The planing force linearised about a contact, for predictions and for the
/// loop analysis: dF_p = d_offset de + d_angle dalpha_g = d_state dx + d_delayed dx(t - tau).
struct PlaningForceGradient {
  double d_offset = 0.0;                        ///< dF_p/de, 1/s^2
  double d_angle = 0.0;                         ///< dF_p/dalpha_g, m/s^2 per rad
  PlantState d_state = PlantState::Zero();      ///< dF_p/dx, per unit of [z, theta, w, q]
  PlantState d_delayed = PlantState::Zero();    ///< dF_p/dx(t - tau)
};

/// The gradient about a contact of immersion h (m) and angle alpha (rad, the
/// contact's sign: positive presses into the wall) at the gap (m). With
/// F_p = -s (V^2/L) B(h) D(h) alpha, B = 1 - (gap/(h + gap))^2, D = (R + h)/(R + 2h),
/// h = s e - gap and alpha = s alpha_g (s^2 = 1, so the wall enters only through alpha):
///
///   dF/de = -(V^2/L) alpha (B' D + B D'),  B' = 2 gap^2/(h + gap)^3,  D' = -R/(R + 2h)^2,
///   dF/dalpha_g = -(V^2/L) B D,
///
/// chained through e = z + L theta - z_d and alpha_g = theta - theta_d + w_d/V.
/// Zero for h <= 0 (free flight); one-sided at the switch, where the force has a kink.
PlaningForceGradient planing_force_gradient(const VehicleParams& p, double gap, double immersion, double angle);

}  // namespace supercav
