#include "supercav/vehicle.hpp"

#include <Eigen/LU>
#include <cmath>
#include <numbers>

namespace supercav {

std::optional<FieldProblem> VehicleParams::validate() const {
  if (auto problem = first_not_positive({{"vehicle.m", m}, {"vehicle.n", n}, {"vehicle.Cx0", Cx0},
                                         {"vehicle.sigma", sigma}, {"vehicle.Rn", Rn}, {"vehicle.R", R},
                                         {"vehicle.L", L}, {"vehicle.V", V}, {"vehicle.rho", rho}})) {
    return problem;
  }
  return first_negative({{"vehicle.g", g}});
}

double force_coefficient(const VehicleParams& p) {
  const double ratio = p.Rn / p.R;
  return 0.5 * p.Cx0 * (1.0 + p.sigma) * ratio * ratio;
}

double cavity_delay(const VehicleParams& p) { return p.L / p.V; }

double force_scale(const VehicleParams& p) { return p.rho * std::numbers::pi * p.R * p.R * p.L; }

CavityGeometry cavity_geometry(const VehicleParams& p, std::optional<double> transom_radius_override) {
  CavityGeometry c{};
  c.half_length = p.Rn * (1.92 / p.sigma - 3.0);
  c.max_radius = p.Rn * std::sqrt(p.Cx0 * (1.0 + p.sigma) / p.sigma);
  const double K = 1.0 - 4.5 * p.sigma / (1.0 + p.sigma);
  const double shape = std::pow(std::abs(1.0 - p.L / c.half_length), 40.0 / 17.0);
  c.transom_radius = transom_radius_override.value_or(c.max_radius * std::sqrt(1.0 - K * shape));
  c.nominal_gap = c.transom_radius - p.R;
  return c;
}

LinearModel linear_model(const VehicleParams& p) {
  const double C = force_coefficient(p);
  const double V = p.V, L = p.L, m = p.m, n = p.n;
  LinearModel lm{};
  // Cone over the first third, cylinder behind, uniform density: mass 7/9 m,
  // first moment 17/36 m L, inertia about the nose m (11/60 R^2 + 133/405 L^2).
  lm.M << 7.0 / 9.0 * m, 17.0 / 36.0 * m * L,
          17.0 / 36.0 * m * L, m * (11.0 / 60.0 * p.R * p.R + 133.0 / 405.0 * L * L);
  // Cavitator lift at the nose, fin lift at the transom (arm L), both opposing w.
  lm.A_wq << -(1.0 + n) * C * V / L, 7.0 / 9.0 * m * V - n * C * V,
             -n * C * V,             17.0 / 36.0 * m * L * V - n * C * V * L;
  lm.B_wq << -n * C * V * V / L, -C * V * V / L,
             -n * C * V * V,     0.0;
  lm.F_g << 7.0 / 9.0 * m * p.g, 17.0 / 36.0 * m * p.g * L;

  const Matrix2 M_inv = lm.M.inverse();
  lm.a = M_inv * lm.A_wq;
  lm.b = M_inv * lm.B_wq;
  lm.gv = M_inv * lm.F_g;
  lm.pv = M_inv * Vector2(1.0, L);
  lm.V = V;

  lm.A.setZero();
  lm.A(0, 1) = -V;
  lm.A(0, 2) = 1.0;
  lm.A(1, 3) = 1.0;
  lm.A.bottomRightCorner<2, 2>() = lm.a;
  lm.B.setZero();
  lm.B.bottomRows<2>() = lm.b;
  return lm;
}

Vehicle make_vehicle(const VehicleParams& p, std::optional<double> transom_radius_override) {
  return Vehicle{p, cavity_geometry(p, transom_radius_override), linear_model(p), cavity_delay(p)};
}

bool is_finite_model(const LinearModel& model) {
  return model.A.allFinite() && model.B.allFinite() && model.gv.allFinite() && model.pv.allFinite();
}

bool has_invertible_decoupling(const LinearModel& model) {
  return std::abs(model.b.determinant()) > 1e-12 * model.b.squaredNorm();
}

Matrix2 decoupling_inverse(const LinearModel& model) { return model.b.inverse(); }

Deflection trim_deflection(const LinearModel& model) { return -decoupling_inverse(model) * model.gv; }

}  // namespace supercav
