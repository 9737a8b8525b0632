"""Checks the QP solver against cvxopt on recorded problems.

Usage: qp_cvxopt_check.py QP_SOLVE DATA_DIR. Every DATA_DIR/*.json problem (the
format of supercav::qp_problem_json) is solved by QP_SOLVE (the C++ solver) and
by cvxopt.solvers.qp, an interior-point method that shares no code with it; the
solutions must agree to 1e-6 in every component, and the recorded set must
include problems with active constraints.

An interior-point method stops a little inside the feasible set, and along the
Hessian's weak directions (condition numbers near 1e6 here) its point can sit
1e-5 away from the optimum while the objective agrees to 1e-14. So cvxopt's
point is polished the standard way: the constraints it finds active (slack below
1e-6) are imposed as equalities and the KKT system is solved with numpy; the
polished point must then be feasible with non-negative multipliers, which makes
it the unique optimum of the strictly convex problem.
"""
import json
import subprocess
import sys
from pathlib import Path

import cvxopt
import cvxopt.solvers
import numpy as np

TOLERANCE = 1e-6


def as_array(values, null_value):
    return np.array([null_value if v is None else v for v in values], dtype=float)


def cvxopt_solution(problem):
    """x of min x'Hx/2 + f'x s.t. lower <= x <= upper, row_lower <= G x <= row_upper."""
    H = np.array(problem["H"], dtype=float)
    f = np.array(problem["f"], dtype=float)
    n = len(f)
    G = np.array(problem["G"], dtype=float).reshape(-1, n)
    rows, bounds = [], []
    # Each finite bound becomes one row of cvxopt's form A x <= b.
    for normals, lo, hi in ((np.eye(n), problem["lower"], problem["upper"]),
                            (G, problem["row_lower"], problem["row_upper"])):
        lo = as_array(lo, -np.inf)
        hi = as_array(hi, np.inf)
        for normal, a, b in zip(normals, lo, hi):
            if np.isfinite(b):
                rows.append(normal)
                bounds.append(b)
            if np.isfinite(a):
                rows.append(-normal)
                bounds.append(-a)
    cvxopt.solvers.options.update({"show_progress": False, "abstol": 1e-13, "reltol": 1e-13,
                                   "feastol": 1e-13, "maxiters": 200})
    result = cvxopt.solvers.qp(cvxopt.matrix(H), cvxopt.matrix(f), cvxopt.matrix(np.array(rows)),
                               cvxopt.matrix(np.array(bounds)))
    if result["status"] != "optimal":
        sys.exit(f"cvxopt ended {result['status']}")
    A, b = np.array(rows).reshape(-1, n), np.array(bounds)
    return polished(H, f, A, b, np.array(result["x"]).ravel()), A, b


def polished(H, f, A, b, x):
    """The KKT point with cvxopt's active constraints as equalities; checked."""
    active = b - A @ x <= 1e-6 * (1.0 + np.abs(b))
    Aa = A[active]
    kkt = np.block([[H, Aa.T], [Aa, np.zeros((len(Aa), len(Aa)))]])
    solution = np.linalg.lstsq(kkt, np.concatenate([-f, b[active]]), rcond=None)[0]
    x, multipliers = solution[: len(f)], solution[len(f):]  # H x + f + Aa^T multipliers = 0
    scale = 1.0 + np.abs(b)
    if np.any(A @ x - b > 1e-9 * scale) or np.any(multipliers < -1e-9 * (1.0 + np.abs(multipliers).max(initial=0.0))):
        sys.exit("the polished cvxopt point is not a KKT point")
    return x


def main():
    solver, data = sys.argv[1], Path(sys.argv[2])
    files = sorted(data.glob("*.json"))
    if not files:
        sys.exit(f"{data}: no recorded problems")
    ours = subprocess.run([solver, *map(str, files)], check=True, capture_output=True, text=True).stdout
    failures, with_active = [], 0
    for line in ours.splitlines():
        solved = json.loads(line)
        name = Path(solved["file"]).name
        problem = json.loads(Path(solved["file"]).read_text())
        reference, rows, bounds = cvxopt_solution(problem)
        x = np.array(solved["x"])
        active = int(np.sum(bounds - rows @ x <= 1e-9 * (1.0 + np.abs(bounds))))
        with_active += active > 0
        error = np.max(np.abs(x - reference))
        print(f"{name}: {solved['status']}, {solved['iterations']} iterations, {active} active, "
              f"max |x - x_cvxopt| = {error:.2e}")
        if solved["status"] != "optimal" or not error <= TOLERANCE:
            failures.append(name)
    if with_active == 0:
        failures.append("no recorded problem has an active constraint")
    if failures:
        sys.exit("failed: " + ", ".join(failures))


if __name__ == "__main__":
    main()
