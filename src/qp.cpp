#include "supercav/qp.hpp"

#include <Eigen/Cholesky>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace supercav {

namespace {

constexpr double infinity = std::numeric_limits<double>::infinity();

// Rotates (a, b) to (h, 0) with h >= 0; returns false when both are zero. The
// rotation is applied to pairs (x, y) as x' = c x + s y, y' = nu (x + x') - y,
// Goldfarb and Idnani's form, which saves a multiplication per pair.
struct Givens {
  double c = 1.0, s = 0.0, nu = 0.0;
  bool make(double& a, double& b) {
    const double h = std::hypot(a, b);
    if (h == 0.0) return false;
    c = a / h;
    s = b / h;
    if (c < 0.0) {
      c = -c;
      s = -s;
      a = -h;
    } else {
      a = h;
    }
    b = 0.0;
    nu = s / (1.0 + c);
    return true;
  }
  void apply(double& x, double& y) const {
    const double rotated = c * x + s * y;
    y = nu * (x + rotated) - y;
    x = rotated;
  }
};

}  // namespace

QpProblem::QpProblem(int variables, int rows)
    : H(Eigen::MatrixXd::Identity(variables, variables)),
      f(Eigen::VectorXd::Zero(variables)),
      lower(Eigen::VectorXd::Constant(variables, -infinity)),
      upper(Eigen::VectorXd::Constant(variables, infinity)),
      G(Eigen::MatrixXd::Zero(rows, variables)),
      row_lower(Eigen::VectorXd::Constant(rows, -infinity)),
      row_upper(Eigen::VectorXd::Constant(rows, infinity)) {}

std::string_view to_string(QpStatus status) {
  switch (status) {
    case QpStatus::optimal: return "optimal";
    case QpStatus::infeasible: return "infeasible";
    case QpStatus::not_convex: return "not_convex";
    case QpStatus::iteration_limit: return "iteration_limit";
  }
  return "unknown";
}

QpSolver::QpSolver(int variables, int rows, QpOptions options)
    : n_(variables),
      m_(rows),
      options_(options),
      cholesky_(variables),
      J_(variables, variables),
      R_(variables, variables),
      d_(variables),
      step_(variables),
      dual_step_(variables),
      normal_(variables),
      dual_(variables + 1),
      active_(static_cast<std::size_t>(variables) + 1),
      is_active_(static_cast<std::size_t>(2 * (variables + rows))) {
  if (variables <= 0 || rows < 0) throw std::invalid_argument("QpSolver: needs at least one variable");
  solution_.x.resize(variables);
  solution_.box_multipliers.resize(variables);
  solution_.row_multipliers.resize(rows);
}

double QpSolver::normal_dot(const QpProblem& p, int id, const Eigen::VectorXd& v) const {
  if (id < n_) return v[id];
  if (id < 2 * n_) return -v[id - n_];
  if (id < 2 * n_ + m_) return p.G.row(id - 2 * n_).dot(v);
  return -p.G.row(id - 2 * n_ - m_).dot(v);
}

void QpSolver::normal_times(const QpProblem& p, int id, Eigen::VectorXd& out) const {
  if (id < n_) {
    out = J_.row(id).transpose();
  } else if (id < 2 * n_) {
    out = -J_.row(id - n_).transpose();
  } else if (id < 2 * n_ + m_) {
    out.noalias() = J_.transpose() * p.G.row(id - 2 * n_).transpose();
  } else {
    out.noalias() = -(J_.transpose() * p.G.row(id - 2 * n_ - m_).transpose());
  }
}

double QpSolver::slack(const QpProblem& p, int id) const {
  const Eigen::VectorXd& x = solution_.x;
  if (id < n_) return x[id] - p.lower[id];
  if (id < 2 * n_) return p.upper[id - n_] - x[id - n_];
  const int row = id < 2 * n_ + m_ ? id - 2 * n_ : id - 2 * n_ - m_;
  const double gx = p.G.row(row).dot(x);
  return id < 2 * n_ + m_ ? gx - p.row_lower[row] : p.row_upper[row] - gx;
}

// d_ = J^T N_p. Rotations zero d_[q+1..n) into d_[q], applied to J's columns,
// so that J^T N_p lies in the first q+1 coordinates; d_[0..q] is R's new column.
void QpSolver::add_active(int id) {
  const int q = active_count_;
  Givens rotation;
  for (int j = n_ - 1; j > q; --j) {
    if (!rotation.make(d_[j - 1], d_[j])) continue;
    for (int k = 0; k < n_; ++k) rotation.apply(J_(k, j - 1), J_(k, j));
  }
  R_.col(q).head(q + 1) = d_.head(q + 1);
  active_[static_cast<std::size_t>(q)] = id;
  is_active_[static_cast<std::size_t>(id)] = 1;
  ++active_count_;
}

// Removes the active constraint at `position` (its multiplier with it), then
// restores R's upper triangle with rotations that J follows.
void QpSolver::drop_active(int position) {
  const int q = active_count_;
  is_active_[static_cast<std::size_t>(active_[static_cast<std::size_t>(position)])] = 0;
  for (int i = position; i < q - 1; ++i) {
    active_[static_cast<std::size_t>(i)] = active_[static_cast<std::size_t>(i + 1)];
    R_.col(i).head(i + 2) = R_.col(i + 1).head(i + 2);
  }
  // The multiplier of the constraint being added sits at index q; it moves down too.
  for (int i = position; i < q; ++i) dual_[i] = dual_[i + 1];
  --active_count_;
  Givens rotation;
  for (int j = position; j < active_count_; ++j) {
    if (!rotation.make(R_(j, j), R_(j + 1, j))) continue;
    for (int k = j + 1; k < active_count_; ++k) rotation.apply(R_(j, k), R_(j + 1, k));
    for (int k = 0; k < n_; ++k) rotation.apply(J_(k, j), J_(k, j + 1));
  }
}

void QpSolver::write_multipliers() {
  solution_.box_multipliers.setZero();
  solution_.row_multipliers.setZero();
  for (int i = 0; i < active_count_; ++i) {
    const int id = active_[static_cast<std::size_t>(i)];
    const double u = dual_[i];
    if (id < n_) solution_.box_multipliers[id] += u;
    else if (id < 2 * n_) solution_.box_multipliers[id - n_] -= u;
    else if (id < 2 * n_ + m_) solution_.row_multipliers[id - 2 * n_] += u;
    else solution_.row_multipliers[id - 2 * n_ - m_] -= u;
  }
}

const QpSolution& QpSolver::solve(const QpProblem& p) {
  if (p.H.rows() != n_ || p.H.cols() != n_ || p.f.size() != n_ || p.lower.size() != n_ ||
      p.upper.size() != n_ || p.G.rows() != m_ || p.G.cols() != n_ || p.row_lower.size() != m_ ||
      p.row_upper.size() != m_) {
    throw std::invalid_argument("QpSolver::solve: the problem's sizes differ from the solver's");
  }
  QpSolution& sol = solution_;
  sol.iterations = 0;
  active_count_ = 0;
  std::fill(is_active_.begin(), is_active_.end(), 0);

  cholesky_.compute(p.H);
  if (cholesky_.info() != Eigen::Success) {
    sol.status = QpStatus::not_convex;
    return sol;
  }
  // J = L^-T, so that J J^T = H^-1.
  J_.setIdentity();
  cholesky_.matrixU().solveInPlace(J_);
  sol.x = cholesky_.solve(-p.f);

  const int constraints = 2 * (n_ + m_);
  const auto bound_of = [&](int id) {
    if (id < n_) return p.lower[id];
    if (id < 2 * n_) return -p.upper[id - n_];
    if (id < 2 * n_ + m_) return p.row_lower[id - 2 * n_];
    return -p.row_upper[id - 2 * n_ - m_];
  };
  const double tol = options_.feasibility_tolerance;

  while (true) {
    // Step 1: the most violated constraint, scaled by its bound so rows of
    // different magnitudes compete fairly.
    int violated = -1;
    double worst = 0.0;
    for (int id = 0; id < constraints; ++id) {
      if (is_active_[static_cast<std::size_t>(id)] || std::isinf(bound_of(id))) continue;
      const double s = slack(p, id);
      if (s < -tol * (1.0 + std::abs(bound_of(id))) && s < worst) {
        worst = s;
        violated = id;
      }
    }
    if (violated < 0) break;
    dual_[active_count_] = 0.0;

    // Step 2: move towards satisfying `violated` until it is satisfied (then add
    // it) or an active multiplier reaches zero (then drop that constraint).
    while (true) {
      if (++sol.iterations > options_.max_iterations) {
        sol.status = QpStatus::iteration_limit;
        write_multipliers();
        return sol;
      }
      const int q = active_count_;
      normal_times(p, violated, d_);
      step_.noalias() = J_.rightCols(n_ - q) * d_.tail(n_ - q);
      for (int i = q - 1; i >= 0; --i) {
        dual_step_[i] = (d_[i] - R_.row(i).segment(i + 1, q - 1 - i).dot(dual_step_.segment(i + 1, q - 1 - i))) /
                        R_(i, i);
      }
      // Partial step: the first active multiplier to reach zero.
      double partial = infinity;
      int blocking = -1;
      for (int i = 0; i < q; ++i) {
        if (dual_step_[i] > 0.0 && dual_[i] / dual_step_[i] < partial) {
          partial = dual_[i] / dual_step_[i];
          blocking = i;
        }
      }
      const double curvature = normal_dot(p, violated, step_);
      const double full = std::abs(curvature) > 1e-14 * (1.0 + d_.squaredNorm()) ? -slack(p, violated) / curvature
                                                                                  : infinity;
      const double t = std::min(partial, full);
      if (std::isinf(t)) {
        sol.status = QpStatus::infeasible;
        write_multipliers();
        return sol;
      }
      if (std::isfinite(full)) sol.x += t * step_;
      dual_.head(q) -= t * dual_step_.head(q);
      dual_[q] += t;
      if (t == full) {
        add_active(violated);
        break;
      }
      drop_active(blocking);
    }
  }
  sol.status = QpStatus::optimal;
  step_.noalias() = p.H * sol.x;  // the step's workspace, free now, so that H x needs no heap temporary
  sol.objective = 0.5 * sol.x.dot(step_) + p.f.dot(sol.x);
  write_multipliers();
  return sol;
}

namespace {

nlohmann::json vector_json(const Eigen::VectorXd& v) {
  nlohmann::json a = nlohmann::json::array();
  for (double x : v) a.push_back(std::isinf(x) ? nlohmann::json(nullptr) : nlohmann::json(x));
  return a;
}

nlohmann::json matrix_json(const Eigen::MatrixXd& M) {
  nlohmann::json a = nlohmann::json::array();
  for (Eigen::Index i = 0; i < M.rows(); ++i) a.push_back(vector_json(M.row(i).transpose()));
  return a;
}

// null reads as -infinity for a lower bound and +infinity otherwise.
Eigen::VectorXd vector_from(const nlohmann::json& a, double null_value) {
  Eigen::VectorXd v(static_cast<Eigen::Index>(a.size()));
  for (std::size_t i = 0; i < a.size(); ++i) v[static_cast<Eigen::Index>(i)] = a[i].is_null() ? null_value : a[i].get<double>();
  return v;
}

Eigen::MatrixXd matrix_from(const nlohmann::json& a, Eigen::Index cols) {
  Eigen::MatrixXd M(static_cast<Eigen::Index>(a.size()), cols);
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (static_cast<Eigen::Index>(a[i].size()) != cols) throw std::invalid_argument("QP JSON: ragged matrix");
    M.row(static_cast<Eigen::Index>(i)) = vector_from(a[i], 0.0).transpose();
  }
  return M;
}

}  // namespace

nlohmann::json qp_problem_json(const QpProblem& p) {
  return {{"H", matrix_json(p.H)},         {"f", vector_json(p.f)},
          {"lower", vector_json(p.lower)}, {"upper", vector_json(p.upper)},
          {"G", matrix_json(p.G)},         {"row_lower", vector_json(p.row_lower)},
          {"row_upper", vector_json(p.row_upper)}};
}

QpProblem qp_problem_from_json(const nlohmann::json& json) {
  QpProblem p;
  p.f = vector_from(json.at("f"), 0.0);
  const Eigen::Index n = p.f.size();
  p.H = matrix_from(json.at("H"), n);
  p.lower = vector_from(json.at("lower"), -infinity);
  p.upper = vector_from(json.at("upper"), infinity);
  p.G = matrix_from(json.at("G"), n);
  p.row_lower = vector_from(json.at("row_lower"), -infinity);
  p.row_upper = vector_from(json.at("row_upper"), infinity);
  const Eigen::Index m = p.G.rows();
  if (p.H.rows() != n || p.lower.size() != n || p.upper.size() != n || p.row_lower.size() != m ||
      p.row_upper.size() != m) {
    throw std::invalid_argument("QP JSON: the sizes of H, f, the bounds and G do not agree");
  }
  return p;
}

}  // namespace supercav
