#pragma once
/// Vehicle parameters, the cavity at the transom, and the linear part of the
/// longitudinal equations of motion (docs/model.md, sections 1-3).
///
/// Forces and masses are per unit rho*pi*R^2*L, so the equations are independent
/// of water density; `rho` only converts forces to newtons.

#include "supercav/field_problem.hpp"

#include <Eigen/Core>
#include <optional>

namespace supercav {

using Vector2 = Eigen::Vector2d;
using Vector4 = Eigen::Vector4d;
using Matrix2 = Eigen::Matrix2d;
using Matrix4 = Eigen::Matrix4d;
using Matrix42 = Eigen::Matrix<double, 4, 2>;

/// Plant state x = [z, theta, w, q]: nose depth (m, down), pitch (rad, nose up),
/// body-axis vertical velocity (m/s, down), pitch rate (rad/s).
using PlantState = Vector4;
/// Deflections u = [delta_f, delta_c] of fin and cavitator (rad).
using Deflection = Vector2;

/// Dzielski-Kurdila benchmark vehicle; defaults are the benchmark values.
struct VehicleParams {
  double g = 9.81;       ///< gravity, m/s^2
  double m = 2.0;        ///< vehicle density / water density
  double n = 0.5;        ///< fin effectiveness relative to the cavitator
  double Cx0 = 0.82;     ///< cavitator lift coefficient at sigma = 0
  double sigma = 0.03;   ///< cavitation number
  double Rn = 0.0191;    ///< cavitator radius, m
  double R = 0.0508;     ///< body radius, m
  double L = 1.8;        ///< body length, m
  double V = 75.0;       ///< forward speed, m/s
  double rho = 1000.0;   ///< water density, kg/m^3 (newton conversion only)

  /// The first parameter out of range (all but g must be > 0, g >= 0), by its
  /// scenario key "vehicle.*". The cavity profile is checked with the scenario.
  std::optional<FieldProblem> validate() const;
};

/// C = 1/2 Cx0 (1 + sigma) (Rn/R)^2: cavitator force coefficient scaled to the body.
double force_coefficient(const VehicleParams& p);

/// Cavity memory delay tau = L / V, s: the cavity section at the transom was shed
/// by the cavitator tau seconds ago.
double cavity_delay(const VehicleParams& p);

/// rho*pi*R^2*L, kg: converts the normalised forces to newtons.
double force_scale(const VehicleParams& p);

/// Steady cavity at the transom (Logvinovich profile), lengths in m.
struct CavityGeometry {
  double half_length;    ///< Lk = Rn (1.92/sigma - 3)
  double max_radius;     ///< Rk = Rn sqrt(Cx0 (1 + sigma) / sigma)
  double transom_radius; ///< Rc = Rk sqrt(1 - K |1 - L/Lk|^(40/17)), or the override
  double nominal_gap;    ///< Delta0 = Rc - R
};

/// Cavity geometry for `p`; `transom_radius_override` replaces the profile's Rc.
/// Does not check Rc > R: scenario validation does, naming the key.
CavityGeometry cavity_geometry(const VehicleParams& p,
                               std::optional<double> transom_radius_override = std::nullopt);

/// Linear part of the equations of motion and the quantities the controller and
/// the analysis derive from it. Built once from the parameters, then const.
///
///   z' = w - V theta,  theta' = q,
///   M [w', q']^T = A_wq [w, q]^T + B_wq u + F_g + F_p [1, L]^T.
struct LinearModel {
  Matrix2 M;     ///< mass matrix about the nose
  Matrix2 A_wq;  ///< velocity coupling (cavitator and fin lift)
  Matrix2 B_wq;  ///< input matrix of [delta_f, delta_c]
  Vector2 F_g;   ///< gravity force and moment
  Matrix2 a;     ///< M^-1 A_wq
  Matrix2 b;     ///< M^-1 B_wq, the decoupling matrix CAB
  Vector2 gv;    ///< M^-1 F_g (= [g, 0])
  Vector2 pv;    ///< M^-1 [1, L]^T: response to a unit planing force at the transom
  Matrix4 A;     ///< 4-state system matrix for x = [z, theta, w, q]
  Matrix42 B;    ///< 4-state input matrix
  double V;      ///< forward speed, m/s (appears in z')
};

/// Builds M, A_wq, B_wq, F_g and the derived matrices (docs/model.md section 3).
LinearModel linear_model(const VehicleParams& p);

/// The const vehicle model: parameters and everything derived from them once.
struct Vehicle {
  VehicleParams params;
  CavityGeometry cavity;
  LinearModel linear;
  double delay;  ///< tau = L / V, s
};

/// Builds the vehicle model; `transom_radius_override` as in cavity_geometry.
Vehicle make_vehicle(const VehicleParams& p, std::optional<double> transom_radius_override = std::nullopt);

/// Whether the system and input matrices and the gravity and planing terms are
/// all finite: a parameter far out of range can overflow them.
bool is_finite_model(const LinearModel& model);

/// Whether the decoupling matrix b = M^-1 B_wq can be inverted: |det b| must not
/// be negligible against b's entries (it is singular when the fins have no
/// effect, n = 0). The inversion controller and the trim need it.
bool has_invertible_decoupling(const LinearModel& model);
/// b^-1 for a model with has_invertible_decoupling.
Matrix2 decoupling_inverse(const LinearModel& model);

/// Level-flight trim u = -(M^-1 B_wq)^-1 M^-1 F_g, rad: the deflections that hold
/// x = 0 against gravity.
Deflection trim_deflection(const LinearModel& model);

}  // namespace supercav
