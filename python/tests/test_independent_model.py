"""An independent second implementation of the model (docs/model.md), checked against the engine.

The reference below was written from the specification alone (sections 1–8), without
reading the engine's sources: plain Python floats, one RK4 step at a time. Both
implementations carry out the same discrete algorithm, so on noise-free runs they must
agree to rounding, not merely to the integrator's truncation error; the tolerances
below are set accordingly.

Readings taken where the specification leaves a choice (the most literal one each time):

* The mode and the planing force are functions of the state: they are re-evaluated at
  every RK stage from that stage's state and delayed state (no mode held over a step).
* The Hermite nodes are the step-start states x_k and the step-start derivatives
  f(t_k, x_k) (the RK4 k1 of step k).  Before t = 0 the past is the initial state with
  zero derivative ("the past equal to the initial state").
* The controller samples at t = j·sample_time (sample_time a multiple of dt here),
  measures the step-start plant state, computes its command with the reference at that
  instant and holds it until the next sample.  Its memory is the list of its samples
  (the current one included), read at t − τ̂ by linear interpolation; before t = 0 it
  reads the initial state.
* ż in the outer loop is the measured w − Vθ; the cavity is steady (Ṙc = 0).
* A trajectory row is the state at a step start together with the command then held,
  the mode / immersion / offset / gap / planing force at that state; immersion is h in
  a planing mode and 0 in free flight.  The last row is the state after the last step.
* Divergence is tested on the state after each step (|z − z_ref| > 5 m, |θ| > 1 rad or
  not finite); the run then stops, reporting that step's end time, and the failed state is
  not a row (§8 does not say whether it is; the engine does not record it either).

Wall noise (§6) is left out of the reference: the engine's random numbers cannot be
reproduced from the specification.  Instead the engine's noisy runs are replayed through
the reference with the engine's gap sequence, and the gap sequence itself is checked
against the clamped Ornstein–Uhlenbeck recursion statistically.
"""

import math

import numpy as np
import pytest

import supercav

# ----------------------------------------------------------------------------------
# The reference implementation
# ----------------------------------------------------------------------------------

DEFAULTS = {
    # §1 vehicle (Dzielski–Kurdila benchmark)
    "vehicle.g": 9.81, "vehicle.m": 2.0, "vehicle.n": 0.5, "vehicle.Cx0": 0.82,
    "vehicle.sigma": 0.03, "vehicle.Rn": 0.0191, "vehicle.R": 0.0508, "vehicle.L": 1.8,
    "vehicle.V": 75.0, "vehicle.rho": 1000.0,
    # §2 cavity: None means the Logvinovich radius
    "cavity.Rc": None,
    # §6 actuators
    "actuator.bandwidth": 200.0,
    # §5 controller
    "controller.delay_error": 0.0, "controller.sample_time": None,
    "controller.planing_compensation": True,
    "controller.gains.k110": 40000.0, "controller.gains.k111": 400.0,
    "controller.gains.k220": 90000.0, "controller.gains.k221": 600.0,
    # §7 reference (the paper scenario's κ = 0.9)
    "maneuver.amplitude": 17.5, "maneuver.start": 0.2, "maneuver.rise": 1.6,
    "maneuver.hold": 0.4, "maneuver.pitch_alignment": 0.9,
    # §8
    "simulation.duration": 4.0, "simulation.dt": 1e-4,
}


def solve2(M, r):
    """Solve the 2x2 system M y = r by Cramer's rule."""
    det = M[0][0] * M[1][1] - M[0][1] * M[1][0]
    return [(r[0] * M[1][1] - M[0][1] * r[1]) / det, (M[0][0] * r[1] - r[0] * M[1][0]) / det]


def inv2(M):
    c0 = solve2(M, [1.0, 0.0])
    c1 = solve2(M, [0.0, 1.0])
    return [[c0[0], c1[0]], [c0[1], c1[1]]]


def mat2(A, B):
    return [[A[i][0] * B[0][j] + A[i][1] * B[1][j] for j in range(2)] for i in range(2)]


def vehicle(p):
    """§1–3: the matrices of the linear part, per unit rho*pi*R^2*L."""
    g, m, n, V, L, R = (p["vehicle." + k] for k in ("g", "m", "n", "V", "L", "R"))
    Cx0, sigma, Rn = p["vehicle.Cx0"], p["vehicle.sigma"], p["vehicle.Rn"]
    Cx = Cx0 * (1.0 + sigma)
    C = 0.5 * Cx * (Rn / R) ** 2
    M = [[m * 7.0 / 9.0, m * 17.0 * L / 36.0],
         [m * 17.0 * L / 36.0, m * (11.0 * R * R / 60.0 + 133.0 * L * L / 405.0)]]
    A = [[-(1.0 + n) * C * V / L, 7.0 / 9.0 * m * V - n * C * V],
         [-n * C * V, 17.0 / 36.0 * m * L * V - n * C * V * L]]
    B = [[-n * C * V * V / L, -C * V * V / L],
         [-n * C * V * V, 0.0]]
    Fg = [7.0 / 9.0 * m * g, 17.0 / 36.0 * m * g * L]
    Mi = inv2(M)
    a, b = mat2(Mi, A), mat2(Mi, B)
    gv = solve2(M, Fg)
    pv = solve2(M, [1.0, L])
    # §2: cavity radius at the transom
    Rc = p["cavity.Rc"]
    if Rc is None:
        Lk = Rn * (1.92 / sigma - 3.0)
        Rk = Rn * math.sqrt(Cx0 * (1.0 + sigma) / sigma)
        K = 1.0 - 4.5 * sigma / (1.0 + sigma)
        Rc = Rk * math.sqrt(1.0 - K * abs(1.0 - L / Lk) ** (40.0 / 17.0))
    assert Rc > R
    utrim = solve2(b, gv)
    utrim = [-utrim[0], -utrim[1]]
    return dict(M=M, A=A, B=B, Fg=Fg, a=a, b=b, gv=gv, pv=pv, C=C, Rc=Rc, gap0=Rc - R,
                tau=L / V, utrim=utrim, newton=p["vehicle.rho"] * math.pi * R * R * L)


def planing(e, alpha_g, gap, V, L, R):
    """§4: mode, immersion and planing force (per unit rho*pi*R^2*L) for an offset e."""
    if e > gap:
        s = 1.0
        mode = 1
    elif e < -gap:
        s = -1.0
        mode = 2
    else:
        return 0, 0.0, 0.0
    h = s * e - gap
    hp, Rp = h / R, gap / R
    alpha = s * alpha_g  # - Rc_dot / V, with Rc_dot = 0 (steady cavity)
    Fp = -s * (V * V / L) * (1.0 - (Rp / (hp + Rp)) ** 2) * (1.0 + hp) / (1.0 + 2.0 * hp) * alpha
    return mode, h, Fp


def smooth_step(u):
    """s(u) and its first three derivatives (§7)."""
    if u <= 0.0:
        return 0.0, 0.0, 0.0, 0.0
    if u >= 1.0:
        return 1.0, 0.0, 0.0, 0.0
    u2, u3 = u * u, u * u * u
    u4 = u2 * u2
    return (35 * u4 - 84 * u4 * u + 70 * u3 * u3 - 20 * u3 * u4,
            140 * u3 - 420 * u4 + 420 * u4 * u - 140 * u3 * u3,
            420 * u2 - 1680 * u3 + 2100 * u4 - 840 * u4 * u,
            840 * u - 5040 * u2 + 8400 * u3 - 4200 * u4)


def reference(t, p):
    """§7: z_ref and its first three time derivatives."""
    A, t1, Tr = p["maneuver.amplitude"], p["maneuver.start"], p["maneuver.rise"]
    t3 = t1 + Tr + p["maneuver.hold"]
    if t < t3:
        s0, s1, s2, s3 = smooth_step((t - t1) / Tr)
        return -A * s0, -A * s1 / Tr, -A * s2 / Tr ** 2, -A * s3 / Tr ** 3
    s0, s1, s2, s3 = smooth_step((t - t3) / Tr)
    return -A * (1.0 - s0), A * s1 / Tr, A * s2 / Tr ** 2, A * s3 / Tr ** 3


def reference_simulate(gaps=None, **overrides):
    """§8: the closed loop without wall noise, or with the gap of step k given as gaps[k].

    Returns (trajectory dict, metrics dict, vehicle dict).
    """
    p = dict(DEFAULTS)
    for key in overrides:
        assert key in p, key
    p.update(overrides)
    veh = vehicle(p)
    V, L, R = p["vehicle.V"], p["vehicle.L"], p["vehicle.R"]
    a, b, gv, pv = veh["a"], veh["b"], veh["gv"], veh["pv"]
    a11, a12, a21, a22 = a[0][0], a[0][1], a[1][0], a[1][1]
    b11, b12, b21, b22 = b[0][0], b[0][1], b[1][0], b[1][1]
    g1, g2, p1, p2 = gv[0], gv[1], pv[0], pv[1]
    wa = p["actuator.bandwidth"]
    tau = veh["tau"]
    tau_hat = tau * (1.0 + p["controller.delay_error"])
    gap = gap0 = veh["gap0"]  # noise off: nu = 0, the gap is nominal
    dt = p["simulation.dt"]
    assert dt <= tau
    Ts = p["controller.sample_time"] or dt
    every = round(Ts / dt)
    assert abs(every * dt - Ts) < 1e-12 * Ts, "sample_time must be a multiple of dt here"
    nsteps = round(p["simulation.duration"] / dt)
    k110, k111 = p["controller.gains.k110"], p["controller.gains.k111"]
    k220, k221 = p["controller.gains.k220"], p["controller.gains.k221"]
    kappa = p["maneuver.pitch_alignment"]
    compensate = p["controller.planing_compensation"]

    # Plant history for the cavity memory: step-start states and derivatives of z, theta, w.
    hz, hth, hw, dz, dth, dw = [], [], [], [], [], []

    def delayed(tq, k):
        """Plant z, theta, w at tq <= t_k: cubic Hermite on the step-start nodes."""
        if tq <= 0.0:
            return 0.0, 0.0, 0.0  # the past equals the initial state
        x = tq / dt
        j = math.floor(x)
        s = x - j
        if j >= k:  # tq == t_k (rounding): the newest node itself
            return hz[k], hth[k], hw[k]
        s2, s3 = s * s, s * s * s
        h00, h10, h01, h11 = 2 * s3 - 3 * s2 + 1, s3 - 2 * s2 + s, -2 * s3 + 3 * s2, s3 - s2
        return (h00 * hz[j] + h10 * dt * dz[j] + h01 * hz[j + 1] + h11 * dt * dz[j + 1],
                h00 * hth[j] + h10 * dt * dth[j] + h01 * hth[j + 1] + h11 * dt * dth[j + 1],
                h00 * hw[j] + h10 * dt * dw[j] + h01 * hw[j + 1] + h11 * dt * dw[j + 1])

    # Controller memory: its samples of z, theta, w.
    mz, mth, mw = [], [], []

    def remembered(tq):
        if tq <= 0.0:
            return 0.0, 0.0, 0.0
        x = tq / Ts
        j = math.floor(x)
        s = x - j
        if j >= len(mz) - 1:
            return mz[-1], mth[-1], mw[-1]
        return (mz[j] + s * (mz[j + 1] - mz[j]), mth[j] + s * (mth[j + 1] - mth[j]),
                mw[j] + s * (mw[j + 1] - mw[j]))

    def rhs(X, d, cf, cc):
        z, th, w, q, df, dc = X
        zd, thd, wd = d
        mode, h, Fp = planing(z + L * th - zd, th - thd + wd / V, gap, V, L, R)
        return ([w - V * th, q,
                 a11 * w + a12 * q + b11 * df + b12 * dc + g1 + p1 * Fp,
                 a21 * w + a22 * q + b21 * df + b22 * dc + g2 + p2 * Fp,
                 wa * (cf - df), wa * (cc - dc)], mode, h, z + L * th - zd, Fp)

    cols = {c: [] for c in ("t", "z", "theta", "w", "q", "delta_f", "delta_c", "delta_f_cmd",
                            "delta_c_cmd", "z_ref", "theta_ref", "mode", "immersion", "offset",
                            "gap", "planing_force")}
    X = [0.0, 0.0, 0.0, 0.0, veh["utrim"][0], veh["utrim"][1]]
    cf = cc = None
    diverged_at = None
    k = 0
    while True:
        t = k * dt
        if gaps is not None:
            gap = gaps[k]  # held over step k (the plant's wall); the controller keeps gap0
        zr, zr1, zr2, zr3 = reference(t, p)
        if k % every == 0:  # controller sample: measure, estimate, command, hold
            z, th, w, q = X[:4]
            mz.append(z), mth.append(th), mw.append(w)
            Fhat = 0.0
            if compensate:
                zd, thd, wd = remembered(t - tau_hat)
                Fhat = planing(z + L * th - zd, th - thd + wd / V, gap0, V, L, R)[2]
            th_r, q_r, th_r2 = -kappa * zr1 / V, -kappa * zr2 / V, -kappa * zr3 / V
            v1 = -k110 * (z - zr) - k111 * ((w - V * th) - zr1)
            v2 = -k220 * (th - th_r) - k221 * (q - q_r)
            cf, cc = solve2(b, [zr2 + v1 - a11 * w - (a12 - V) * q - g1 - p1 * Fhat,
                                th_r2 + v2 - a21 * w - a22 * q - g2 - p2 * Fhat])
        # Store the node first so that a delayed time equal to t_k can read it.
        hz.append(X[0]), hth.append(X[1]), hw.append(X[2])
        k1, mode, h, e, Fp = rhs(X, delayed(t - tau, k), cf, cc)
        dz.append(k1[0]), dth.append(k1[1]), dw.append(k1[2])
        for name, value in zip(cols, (t, *X, cf, cc, zr, -kappa * zr1 / V, mode, h, e, gap,
                                      Fp * veh["newton"])):
            cols[name].append(value)
        if k == nsteps:
            break
        d2 = delayed(t + 0.5 * dt - tau, k)
        k2 = rhs([x + 0.5 * dt * y for x, y in zip(X, k1)], d2, cf, cc)[0]
        k3 = rhs([x + 0.5 * dt * y for x, y in zip(X, k2)], d2, cf, cc)[0]
        k4 = rhs([x + dt * y for x, y in zip(X, k3)], delayed(t + dt - tau, k), cf, cc)[0]
        X = [x + dt / 6.0 * (y1 + 2.0 * y2 + 2.0 * y3 + y4)
             for x, y1, y2, y3, y4 in zip(X, k1, k2, k3, k4)]
        k += 1
        if not all(math.isfinite(x) for x in X) or abs(X[0] - reference(k * dt, p)[0]) > 5.0 \
                or abs(X[1]) > 1.0:
            diverged_at = k * dt
            break
    traj = {name: np.array(v, dtype=float) for name, v in cols.items()}
    mode = traj["mode"]
    metrics = {
        "diverged": diverged_at is not None,
        "diverged_at": diverged_at,
        "max_immersion": float(traj["immersion"].max()),
        "planing_fraction": float(np.count_nonzero(mode) / len(mode)),
        "top_planing_fraction": float(np.count_nonzero(mode == 2) / len(mode)),
        "max_abs_delta_f": float(np.abs(traj["delta_f"]).max()),
        "max_abs_delta_c": float(np.abs(traj["delta_c"]).max()),
        "max_abs_planing_force": float(np.abs(traj["planing_force"]).max()),
        "max_abs_z_error": float(np.abs(traj["z"] - traj["z_ref"]).max()),
    }
    return traj, metrics, veh


# ----------------------------------------------------------------------------------
# The reference against the numbers the model description states (so that a shared misreading of the
# equations cannot pass unnoticed just because both implementations make it)
# ----------------------------------------------------------------------------------


def test_reference_reproduces_the_numbers_stated_in_the_specification():
    p = dict(DEFAULTS)
    veh = vehicle(p)
    m, R, L, V = p["vehicle.m"], p["vehicle.R"], p["vehicle.L"], p["vehicle.V"]
    # §1: integrate the body (cone over the first third, cylinder behind), per unit rho*pi*R^2*L
    x = np.linspace(0.0, L, 300001)
    r = np.where(x < L / 3, 3 * R * x / L, R)
    dm = m * r ** 2 / (R * R * L)  # mass per unit length
    trap = lambda f: float(np.sum((f[1:] + f[:-1]) * np.diff(x)) / 2)
    mass, first = trap(dm), trap(dm * x)
    inertia = trap(dm * (x * x + r * r / 4))  # a disc of radius r about a diameter: r^2/4
    assert mass == pytest.approx(7 / 9 * m, rel=1e-9)
    assert first / mass == pytest.approx(17 / 28 * L, rel=1e-9)
    assert first == pytest.approx(17 / 36 * m * L, rel=1e-9)
    assert inertia == pytest.approx(m * (11 / 60 * R * R + 133 / 405 * L * L), rel=1e-9)
    assert veh["M"][0] == pytest.approx([mass, first], rel=1e-9)
    assert veh["M"][1] == pytest.approx([first, inertia], rel=1e-9)
    # §2, §3
    assert veh["Rc"] == pytest.approx(0.090175, abs=5e-7)
    assert veh["gap0"] == pytest.approx(0.039375, abs=5e-7)
    assert veh["tau"] == pytest.approx(0.024, rel=1e-15)
    assert veh["gv"] == pytest.approx([p["vehicle.g"], 0.0], abs=1e-14)
    assert veh["utrim"] == pytest.approx([0.099326, 0.032135], abs=5e-7)
    # A = [[0, -V, 1, 0], [0, 0, 0, 1], [0, 0, a], [0, 0, a]] is block triangular: its
    # eigenvalues are 0, 0 and those of a.
    eig = np.sort(np.linalg.eigvals(np.array(veh["a"])).real)
    assert eig == pytest.approx([-31.197, 15.546], abs=5e-4)
    # §4: continuity at the wall and the sign of the force on either wall
    gap = veh["gap0"]
    assert planing(gap * (1 + 1e-12), 0.01, gap, V, L, R)[2] == pytest.approx(0.0, abs=1e-8)
    mode, h, Fp = planing(gap + 0.01, 0.02, gap, V, L, R)  # bottom planing, tail into the wall
    assert (mode, h) == (1, pytest.approx(0.01)) and Fp < 0  # pushes the tail up (z down)
    mode, h, Fp = planing(-gap - 0.01, -0.02, gap, V, L, R)
    assert (mode, h) == (2, pytest.approx(0.01)) and Fp > 0
    # §7: the reference is C^3 at its joints and reaches -A
    for t in (0.2, 1.8, 2.2, 3.8):
        lo, hi = reference(t - 1e-12, p), reference(t + 1e-12, p)
        assert lo == pytest.approx(hi, abs=1e-8)
    assert reference(2.0, p) == (-17.5, 0.0, 0.0, 0.0)


# ----------------------------------------------------------------------------------
# The reference against the engine
# ----------------------------------------------------------------------------------

# A coarser step than the default keeps the Python loop short.  3.125e-4 s is not a
# divisor of tau = 0.024 s (tau/dt = 76.8, and tau_hat/dt = 92.16 at 20 % delay error),
# so the cavity memory and the controller memory are read between their nodes.
DT = 3.125e-4
COARSE = {"simulation.dt": DT, "controller.sample_time": DT}

# Largest |engine - reference| allowed, relative to the column's peak |value| over the run.
# Both sides run the same discrete algorithm in double precision; what remains is
# rounding amplified by the loop (the 4e4 and 9e4 gains act on z - z_ref and theta -
# theta_ref, and the reference polynomial is itself only good to ~1e-13 m near u = 1:
# rewriting it in Horner form moves this reference's own commands by ~3e-10 of their
# peak).  The worst differences measured over the stable cases below are 30x (theta),
# 10x (w, q, deflections), 6x (commands) and 35x (planing quantities) below these.
# A modelling difference is far above them: linear instead of Hermite cavity memory
# gives ~1e-4 in the commands, a 1e-6 error in the Hermite slopes ~3e-8.
TOL = {"z": 1e-12, "theta": 1e-12, "w": 1e-10, "q": 1e-10,
       "delta_f": 1e-9, "delta_c": 1e-9, "delta_f_cmd": 3e-9, "delta_c_cmd": 3e-9,
       "z_ref": 1e-12, "theta_ref": 1e-12,
       "immersion": 1e-10, "offset": 1e-10, "planing_force": 1e-10}
# A diverging run amplifies rounding exponentially towards its end (measured: up to 7e-10
# of the peak in every column, the planing force included).
TOL_DIVERGING = dict.fromkeys(TOL, 1e-8)

CASES = {
    "paper scenario, dt = 1e-4": {},
    "paper scenario": COARSE,
    "20 % delay error": {**COARSE, "controller.delay_error": 0.2},
    "no planing compensation": {**COARSE, "controller.planing_compensation": False},
    "controller held over 2 steps, 10 % delay error": {
        "simulation.dt": DT, "controller.sample_time": 2 * DT, "controller.delay_error": 0.1},
    "controller held over 3 steps diverges": {"simulation.dt": DT, "controller.sample_time": 3 * DT},
    "narrower cavity (Rc = 0.08 m), 15 m obstacle": {
        **COARSE, "cavity.Rc": 0.08, "maneuver.amplitude": 15.0},
    "V = 60 m/s (tau = 0.03 s)": {**COARSE, "vehicle.V": 60.0},
    "actuators at 20 rad/s diverge": {**COARSE, "actuator.bandwidth": 20.0},
}


def engine(noise=False, **overrides):
    base = {"output.decimate": 1}
    if not noise:
        base["cavity.noise.amplitude"] = 0.0
    return supercav.simulate(**base, **overrides)


def compare(run, ref, metrics, tol):
    got = run.trajectory
    assert list(got) == list(ref)
    assert len(got["t"]) == len(ref["t"])
    np.testing.assert_allclose(got["t"], ref["t"], rtol=0, atol=1e-12)
    np.testing.assert_array_equal(got["mode"], ref["mode"])  # step by step
    np.testing.assert_array_equal(got["gap"], ref["gap"])
    worst = {}
    for name, rtol in tol.items():
        scale = np.abs(got[name]).max()
        worst[name] = np.abs(got[name] - ref[name]).max() / scale
        assert worst[name] <= rtol, f"{name}: {worst[name]:.2e} of its peak {scale:.4g} > {rtol:.0e}"
    m = run.metrics
    assert m["diverged"] is metrics["diverged"]
    assert m["diverged_at"] == (None if metrics["diverged_at"] is None
                                else pytest.approx(metrics["diverged_at"], abs=1e-12))
    assert m["planing_fraction"] == metrics["planing_fraction"]
    assert m["top_planing_fraction"] == metrics["top_planing_fraction"]
    for key in ("max_immersion", "max_abs_delta_f", "max_abs_delta_c", "max_abs_planing_force"):
        assert m[key] == pytest.approx(metrics[key], rel=1e-9), key
    assert m["max_abs_z_error"] == pytest.approx(metrics["max_abs_z_error"], abs=1e-11)
    return worst


@pytest.mark.parametrize("case", CASES)
def test_engine_matches_the_independent_reference(case):
    overrides = CASES[case]
    run = engine(**overrides)
    ref, metrics, _ = reference_simulate(**overrides)
    assert metrics["diverged"] is ("diverge" in case)
    worst = compare(run, ref, metrics, TOL_DIVERGING if metrics["diverged"] else TOL)
    if not metrics["diverged"]:
        modes = ref["mode"]
        # Both walls are met: the climb planes on the upper wall, the descent on the lower.
        assert set(modes[(ref["t"] > 0.8) & (ref["t"] < 1.4)]) >= {2}
        assert set(modes[(ref["t"] > 2.8) & (ref["t"] < 3.4)]) >= {1}
        assert np.all(modes[ref["t"] < 0.7] == 0)
    print(case, " ".join(f"{k} {v:.1e}" for k, v in worst.items()))


@pytest.mark.parametrize("noise", [{}, {"cavity.noise.amplitude": 0.5, "cavity.noise.bandwidth": 60.0}])
def test_engine_with_wall_noise_matches_the_reference_fed_the_same_gap(noise):
    """The noise sequence comes from the engine's generator; given the same gaps, the rest
    (gap held over the step for the plant, nominal gap for the controller) must agree."""
    run = engine(noise=True, **COARSE, **noise)
    gaps = run.trajectory["gap"]
    assert np.ptp(gaps) > 0
    ref, metrics, _ = reference_simulate(gaps=gaps, **COARSE)
    compare(run, ref, metrics, TOL)


@pytest.mark.parametrize("amplitude, bandwidth", [(0.1, 600.0), (0.5, 600.0), (0.1, 60.0)])
def test_engine_wall_noise_is_the_clamped_ornstein_uhlenbeck_process(amplitude, bandwidth):
    """§6 on the engine's gap column: xi_k = (gap_k/gap0 - 1)/A is an AR(1) sequence with
    coefficient exp(-w_n dt), innovations of standard deviation sqrt(1 - phi^2)/3, clamped
    to [-1, 1]."""
    dt = 1e-4
    overrides = {"simulation.duration": 20.0, "maneuver.amplitude": 0.0,
                 "cavity.noise.amplitude": amplitude, "cavity.noise.bandwidth": bandwidth}
    run = engine(noise=True, **overrides)
    gap0 = vehicle(dict(DEFAULTS))["gap0"]
    xi = (run.trajectory["gap"] / gap0 - 1.0) / amplitude
    assert np.abs(xi).max() == pytest.approx(1.0, abs=1e-12)  # the clamp is reached, never passed
    slow = bandwidth < 600  # fewer correlation times in the run: coarser statistics
    clamped = np.mean(np.abs(xi) > 1 - 1e-9)
    assert clamped == pytest.approx(0.0027, abs=0.003 if slow else 0.001)  # P(|N| > 3)
    phi = math.exp(-bandwidth * dt)
    free = (np.abs(xi[:-1]) < 1 - 1e-9) & (np.abs(xi[1:]) < 1 - 1e-9)
    innovation = (xi[1:] - phi * xi[:-1])[free]
    sd = math.sqrt(1 - phi * phi) / 3
    assert innovation.std() == pytest.approx(sd, rel=0.02)
    assert abs(innovation.mean()) < 0.02 * sd
    assert abs(np.corrcoef(innovation[:-1], innovation[1:])[0, 1]) < 0.02  # white
    kurtosis = np.mean((innovation - innovation.mean()) ** 4) / innovation.var() ** 2
    assert kurtosis == pytest.approx(3.0, abs=0.1)  # Gaussian
    assert xi.std() == pytest.approx(1 / 3, rel=0.1 if slow else 0.05)
    again = engine(noise=True, **overrides).trajectory["gap"]
    other = engine(noise=True, **overrides, **{"cavity.noise.seed": 2}).trajectory["gap"]
    np.testing.assert_array_equal(again, run.trajectory["gap"])  # reproducible from the seed
    assert not np.array_equal(other, run.trajectory["gap"])
