"""Frequency-response curves by pseudo-arclength continuation of the harmonic balance, with folds and stability.

The branch is followed in x = (c / c_0, lambda / span): c the link coordinates' harmonics, lambda the
parameter (f_base [Hz], the base amplitude A [m] or the speed [rpm]) scaled by the range asked for, c_0 the
largest harmonic at the start. Each step
predicts along the tangent (the null vector of [dr/dc, dr/dlambda]) and corrects by Newton on the residual plus
the arclength condition; the step grows after an easy correction, halves after a failed one. A fold is where
the tangent's lambda component changes sign; it is located by linear interpolation between the two points.

Stability of each point is :mod:`.stability`'s (Hill's method; the averaged linearisation as the cheap
variant), asked for by the caller: a curve is the solutions alone. Curves are cross-checked by Newmark runs
started from their states (:mod:`.check`, ``rotor-core frc --check``).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from .harmonic_balance import HarmonicBalance, HBSolution, past
from .shooting import MAX_PERIOD_S, lyapunov_stability, monodromy_stability
from .stability import averaged_stability, hill_converged, hill_stability

PARAMETERS = {"f_base": "base_frequency_hz", "amplitude": "base_amplitude_m", "speed": "speed_rpm"}


@dataclass
class CurvePoint:
    value: float  # the parameter [Hz, m or rpm]
    solution: HBSolution
    tangent_dlam: float  # the tangent's parameter component (its sign change marks a fold)
    iterations: int


@dataclass
class Curve:
    parameter: str
    points: list = field(default_factory=list)
    folds: list = field(default_factory=list)  # [{value, index}] (jump=True: a sweep's jump, confirmed)
    coarse: list = field(default_factory=list)  # [{value, index}]: a sweep's jump that refining took away
    stopped: str = ""  # why the continuation ended early (empty: it reached the end)
    wall_s: float = 0.0
    factor: object = None  # the last point's Newton factors (a sweep continuing this curve starts from them)


def _lin(hb: HarmonicBalance, parameter: str, value: float):
    if parameter == "f_base":
        return hb.linear_parts(f_base_hz=value)
    if parameter == "amplitude":
        return hb.linear_parts(amplitude_m=value)
    return hb.linear_parts(speed_rpm=value)


def continuation(
    hb: HarmonicBalance,
    parameter: str,
    start: float,
    stop: float,
    max_step: float = 1 / 150,
    max_arc: float = 0.25,
    min_step: float = 1e-5,
    max_points: int = 2000,
    tol: float = 1e-9,
    progress=None,
    deadline=None,
    keep_last: int | None = None,
) -> Curve:
    """Follow the branch from ``start`` to ``stop`` (the parameter's SI unit). A step moves the parameter by at
    most ``max_step`` of the range (1 / 150: at least 150 points) and the response by at most ``max_arc`` of the
    start's largest harmonic; it shrinks when the corrector struggles. ``progress(fraction)`` after each
    point. ``deadline`` (a ``time.perf_counter()`` instant, or a callable: :func:`past`): the continuation stops
    there and says so in
    ``stopped``. ``keep_last``: keep only that many of the latest points (each holds its linear parts, MBs)."""
    if parameter not in PARAMETERS:
        raise ValueError(f"parameter: one of {', '.join(PARAMETERS)}, got {parameter!r}")
    t0 = time.perf_counter()
    span = stop - start
    if span == 0:
        raise ValueError("continuation: start and stop are equal")
    lin = _lin(hb, parameter, start)
    first = solve_from_rest(hb, lin, tol=tol, deadline=deadline)
    # the harmonics are measured in units of the start's largest one: a change of the response by its own
    # size weighs as much as the whole parameter range
    scale_c = max(float(np.max(np.abs(first.c))), hb.system.length_scale_m, 1e-9)
    curve = Curve(parameter)
    if not first.converged:
        curve.stopped = (
            f"its time budget ran out before the start ({start:g}) was solved"
            if past(deadline)
            else f"no solution at the start ({start:g}): Newton did not converge (residual {first.residual:.2g})"
        )
        return curve
    x = np.append(first.c / scale_c, 0.0)  # lambda scaled: 0 at start, 1 at stop
    tangent = None
    ds = max_step / 4
    curve.points.append(CurvePoint(start, first, 1.0, first.iterations))

    def lam_of(z: float) -> float:
        return start + z * span

    def system(xv: np.ndarray):
        """Residual (scaled by the clearance) and its Jacobian in x, with the linear parts at lambda."""
        lam = lam_of(xv[-1])
        lin = _lin(hb, parameter, lam)
        r, J = hb.residual(xv[:-1] * scale_c, lin)
        eps = 1e-6
        lin2 = _lin(hb, parameter, lam_of(xv[-1] + eps))
        r2, _ = hb.residual(xv[:-1] * scale_c, lin2, jacobian=False)
        dr = (r2 - r) / eps
        return r / scale_c, np.hstack([J, dr[:, None] / scale_c]), lin

    _, Jx, _ = system(x)
    n_points = 1
    while n_points < max_points:
        if past(deadline):
            curve.stopped = f"its time budget ran out at {lam_of(x[-1]):.6g}"
            break
        tangent = _null_vector(Jx, tangent)
        accepted = False
        # the step is limited twice: by the parameter resolution asked for (max_step of the range) and by how
        # far the response may move in one step (max_arc, in units of the start's largest harmonic)
        ds = min(ds, max_arc, max_step / max(abs(tangent[-1]), 1e-12))
        while ds >= min_step:
            xp = x + ds * tangent
            xc, ok, its, lin, Jc = _correct(system, xp, tangent, tol)
            if ok:
                accepted = True
                break
            ds /= 2
        if not accepted:
            curve.stopped = f"the step fell below {min_step:g} at {lam_of(x[-1]):.6g} (no convergence)"
            break
        sol = HBSolution(hb, lin, xc[:-1] * scale_c, True, its, 0.0)
        r, _ = hb.residual(sol.c, lin, jacobian=False)
        sol.residual = float(np.max(np.abs(r))) / scale_c
        # the tangent at the new point (from the corrector's last Jacobian), oriented along the direction of
        # travel: its parameter component changes sign at a fold
        tn = _null_vector(Jc, tangent)
        prev = curve.points[-1]
        if tn[-1] * prev.tangent_dlam < 0 and len(curve.points) > 1:
            w = prev.tangent_dlam / (prev.tangent_dlam - tn[-1])
            curve.folds.append(dict(value=lam_of(x[-1] + w * (xc[-1] - x[-1])), index=len(curve.points)))
        curve.points.append(CurvePoint(lam_of(xc[-1]), sol, float(tn[-1]), its))
        n_points += 1
        if keep_last and len(curve.points) > keep_last:
            del curve.points[:-keep_last]
        x, tangent, Jx = xc, tn, Jc
        ds = ds * (1.6 if its <= 3 else 1.0 if its <= 6 else 0.5)
        if progress:
            progress(min(max(xc[-1], 0.0), 1.0))
        if xc[-1] >= 1.0 or xc[-1] < -0.05:
            break
    curve.wall_s = time.perf_counter() - t0
    return curve


def solve_from_rest(hb: HarmonicBalance, lin, tol: float = 1e-10, deadline=None) -> HBSolution:
    """A solution at ``lin`` with no neighbour to start from: Newton from the linear guess and, if that fails
    (near a strong resonance the linear guess is far off, and the branch may fold in A), pseudo-arclength
    continuation in the base amplitude from a twentieth of it (where the response is nearly linear) up to it,
    through any folds, then Newton at ``lin`` from where that arrives."""
    sol = hb.solve(lin, tol=tol, deadline=deadline)
    if sol.converged or "f_base" not in hb.names or lin.amplitude_m <= 0 or past(deadline):
        return sol
    from ..params import RotorParams

    f_base = float(lin.base_hz[hb.names.index("f_base")])
    small = RotorParams(
        **dict(hb.p.values(), base_frequency_hz=f_base, speed_rpm=lin.speed_rpm, base_amplitude_m=lin.amplitude_m)
    )
    path = continuation(
        HarmonicBalance(small, orders=hb.orders, system=hb.system, tones=hb.tones),
        "amplitude",
        0.05 * lin.amplitude_m,
        lin.amplitude_m,
        max_step=1 / 20,
        tol=tol,
        deadline=deadline,
        keep_last=2,  # only the last two bracket A; a long path kept whole grew a worker past 1.5 GB
    )
    if path.stopped or len(path.points) < 2:
        return sol
    # the branch's last two points bracket A: interpolate between them for Newton's start
    (a1, s1), (a2, s2) = [(pt.value, pt.solution.c) for pt in path.points[-2:]]
    w = (lin.amplitude_m - a1) / (a2 - a1) if a2 != a1 else 1.0
    again = hb.solve(lin, guess=s1 + w * (s2 - s1), tol=tol)
    return again if again.converged else sol


def _null_vector(J: np.ndarray, previous: np.ndarray | None) -> np.ndarray:
    """Unit null vector of the N x (N+1) Jacobian, oriented like ``previous`` (or with increasing lambda)."""
    n = J.shape[0]
    A = np.vstack([J, (previous if previous is not None else np.eye(n + 1)[-1])[None, :]])
    b = np.zeros(n + 1)
    b[-1] = 1.0
    t = np.linalg.solve(A, b)
    t /= np.linalg.norm(t)
    ref = previous if previous is not None else np.eye(n + 1)[-1]
    return t if t @ ref >= 0 else -t


def _correct(system, xp: np.ndarray, tangent: np.ndarray, tol: float, max_iter: int = 10):
    """Newton on (r(x) = 0, tangent . (x - xp) = 0); (x, converged, iterations, linear parts, Jacobian at x).
    Converged when the residual (in units of the start's largest harmonic) is below ``tol``."""
    x = xp.copy()
    lin, Jx = None, None
    for it in range(1, max_iter + 1):
        r, Jx, lin = system(x)
        if np.max(np.abs(r)) < tol and it > 1:
            return x, True, it - 1, lin, Jx
        F = np.append(r, tangent @ (x - xp))
        A = np.vstack([Jx, tangent[None, :]])
        try:
            dx = np.linalg.solve(A, -F)
        except np.linalg.LinAlgError:
            return x, False, it, lin, Jx
        if not np.all(np.isfinite(dx)):
            return x, False, it, lin, Jx
        x += dx
    return x, False, max_iter, lin, Jx


def sweep(
    hb: HarmonicBalance,
    parameter: str,
    values,
    tol: float = 1e-6,
    progress=None,
    after: Curve | None = None,
    deadline=None,
) -> Curve:
    """Natural-parameter continuation: solve at each value in turn, starting from the previous two solutions'
    secant extrapolation. A fold between two values shows as a jump (the solution moves by more than half its
    size from the prediction); it is refined with smaller steps (:func:`_jump_confirmed`) and listed in
    ``folds`` with ``jump=True`` if still there, else in ``coarse`` (the grid was too coarse there). The arclength
    :func:`continuation` follows the branch through it. ``after``: a curve this one continues (its last two
    solutions start the secant). ``tol``: Newton stops when its step is below tol times the length scale (1e-6:
    on the 200-point 10-300 Hz curve the p-p moves by 2e-7 of itself from 1e-8, with a quarter fewer steps)."""
    if parameter not in PARAMETERS:
        raise ValueError(f"parameter: one of {', '.join(PARAMETERS)}, got {parameter!r}")
    t0 = time.perf_counter()
    curve = Curve(parameter)
    prev: list = [(pt.value, pt.solution.c) for pt in (after.points if after else []) if pt.solution.converged][-2:]
    values = [float(v) for v in values]
    prev_factor = after.factor if after is not None else None  # a curve continued point by point keeps its chord
    for i, v in enumerate(values):
        lin = _lin(hb, parameter, v)
        guess = None
        if len(prev) == 1:
            guess = prev[-1][1]
        elif len(prev) >= 2:
            (v1, c1), (v2, c2) = prev[-2], prev[-1]
            guess = c2 + (c2 - c1) * (v - v2) / (v2 - v1) if v2 != v1 else c2
        sol = hb.solve(lin, guess=guess, tol=tol, factor=prev_factor, deadline=deadline)
        if not sol.converged:  # from the linear guess, or along A from a small one (until ``deadline``)
            sol = solve_from_rest(hb, lin, tol=tol, deadline=deadline)
        if guess is not None and sol.converged and _jumped(sol.c, guess):
            where = dict(value=0.5 * (v + prev[-1][0]), index=len(curve.points))
            if _jump_confirmed(hb, parameter, prev, v, sol, tol):
                curve.folds.append(dict(where, jump=True))
            else:
                curve.coarse.append(where)
        curve.points.append(CurvePoint(v, sol, 1.0, sol.iterations))
        if sol.converged:
            prev = (prev + [(v, sol.c)])[-2:]
        # the next point starts from these factors; the curve does not keep them (2.4 MB a point at the defaults)
        prev_factor, sol.factor = sol.factor or prev_factor, None
        if progress:
            progress((i + 1) / len(values))
    curve.wall_s = time.perf_counter() - t0
    curve.factor = prev_factor  # the last point's factors, for a sweep that continues this one (``after``)
    return curve


#: a sweep's jump is refined with this many natural steps between its two values before it is reported
JUMP_REFINE_STEPS = 8


def _jumped(c: np.ndarray, guess: np.ndarray) -> bool:
    """The solution moved by more than half its size from the secant prediction."""
    return bool(np.max(np.abs(c - guess)) > 0.5 * max(float(np.max(np.abs(c))), 1e-300))


def _jump_confirmed(hb: HarmonicBalance, parameter: str, prev: list, v: float, sol, tol: float) -> bool:
    """Whether a sweep's jump to ``sol`` at ``v`` is real: natural continuation from the last solutions over
    :data:`JUMP_REFINE_STEPS` smaller steps still jumps (a fold: the branch ends between them), or arrives at
    another solution than ``sol`` (it changed branch). A steep but single-valued stretch, which a coarse grid's
    secant overshoots (five "jumps" on a 10 Hz grid of a curve without folds), gives neither."""
    path = list(prev)
    c_end = None
    for w in np.linspace(prev[-1][0], v, JUMP_REFINE_STEPS + 1)[1:]:
        (v1, c1), (v2, c2) = path[-2] if len(path) > 1 else path[-1], path[-1]
        guess = c2 + (c2 - c1) * (w - v2) / (v2 - v1) if v2 != v1 else c2
        sub = hb.solve(_lin(hb, parameter, float(w)), guess=guess, tol=tol)
        if not sub.converged or _jumped(sub.c, guess):
            return True
        path = (path + [(float(w), sub.c)])[-2:]
        c_end = sub.c
    scale = max(float(np.max(np.abs(sol.c))), 1e-300)
    return bool(np.max(np.abs(c_end - sol.c)) > 1e-3 * scale)


def reference_pp(hb: HarmonicBalance, node: int | None = None) -> tuple | None:
    """The fixed-foundation steady state's midspan (or ``node``) p-p (x, y) [m], the amplitude ratio's
    denominator, with the same lattice orders as ``hb`` (no sine and none of its foundation tones); None if it
    does not converge."""
    from ..params import RotorParams

    fixed = HarmonicBalance(
        RotorParams(**dict(hb.p.values(), base_amplitude_m=0.0)), orders={n: hb.orders[n] for n in hb.names}
    )
    ref = solve_from_rest(fixed, fixed.linear_parts())
    return ref.pp(node) if ref.converged else None


def verdict_method(st: dict) -> str | None:
    """Which method's verdict a point carries: ``hill``, ``hill-converged``, ``monodromy``, ``lyapunov`` or
    ``averaged`` (None:
    no verdict). ``verdict_by`` says how in words; code reads this."""
    return st.get("method") if st.get("stable") is not None else None


def _hill_beside(hill: dict | None, label: str, agrees: bool) -> str:
    """The Hill verdict stated beside a time-domain one (monodromy, Lyapunov): "" where there is none."""
    if hill is None:
        return ""
    hz = hill.get("mode_hz")
    return (
        f"; {label}: {'stable' if hill['stable'] else 'unstable'}, {hill['growth_rate_1_s']:.3g} 1/s"
        + (f" at {hz:.4g} Hz" if hz is not None and np.isfinite(hz) else "")
        + ("" if agrees else " (THE OTHER SIGN)")
        + f" ({hill['verdict_by']})"
    )


def verdict_by(st: dict) -> str | None:
    """How a point's stability verdict was reached, in words (None: not computed)."""
    method = st.get("method")
    if method == "monodromy":
        if st.get("stable") is None:
            return f"monodromy: {st['reason']}"
        text = (
            f"monodromy over T = {1e3 * st['period_s']:.4g} ms ({st['steps']} steps; at half of them "
            f"{st['growth_rate_half_steps_1_s']:.3g} 1/s), orbit closed to {st['orbit_closure']:.2g}"
        )
        if st.get("relaxation"):
            text += f"; a relaxation pole at {st['relaxation']['growth_rate_1_s']:.3g} 1/s apart"
        return text + _hill_beside(st.get("hill"), "Hill on the torus beside it", bool(st.get("agrees")))
    if method == "lyapunov":
        if st.get("stable") is None:
            return f"Lyapunov: {st['reason']}"
        text = (
            f"leading Lyapunov exponent along the integrated orbit, {st['duration_s']:.3g} s carried on "
            f"{len(st['exponents_1_s'])} directions ({st['steps']} steps), standard error "
            f"{st['growth_rate_se_1_s']:.2g} 1/s from its blocks"
            + ("" if st["settled"] else " (NOT SETTLED: within two standard errors of 0)")
            + (f"; the run left the orbit at {st['departed_at_s']:.3g} s" if st.get("departed_at_s") else "")
        )
        hill = st.get("hill")
        agrees = hill is not None and bool(hill["stable"]) == bool(st["stable"])
        return text + _hill_beside(hill, "Hill beside it", agrees)
    if st.get("stable") is None:
        return None
    if method in ("hill", "hill-converged"):
        orders = ", ".join(f"{k} {v}" for k, v in st["hill_orders"].items())
        text = f"Hill, orders {orders}, {st['modes_kept']} modes to {st['mode_cutoff_hz']:.0f} Hz" + (
            " + residual flexibility" if st.get("residual_flexibility") else ""
        )
        if "monodromy" in st:  # hill+monodromy where there was no common period
            text += f" (no monodromy: {st['monodromy']['reason']})"
        conv = st.get("convergence")
        if conv is None:
            return text + "; truncation not raised"
        from .stability import convergence_text

        return text + "; ladder " + convergence_text(conv)
    return str(method)


def slowest_rate(st: dict) -> float:
    """The slowest exponent a perturbation of the point shows [1/s]: the verdict's least stable oscillatory
    one, or its relaxation pole (a ring's internal state) where that is slower. A perturbation decays at this
    rate once the faster ones have gone, so it is what a time run from a perturbed state measures."""
    rate = float(st.get("growth_rate_1_s", float("nan")))
    relaxation = st.get("relaxation")
    if relaxation is not None and np.isfinite(rate):
        rate = max(rate, float(relaxation["growth_rate_1_s"]))
    return rate


def curve_rows(
    curve: Curve,
    p,
    ref_pp: tuple | None,
    axis: int,
    node: int | None = None,
    stability_method: str | None = "hill",
    progress=None,
    monodromy_period_s: float | None = None,
) -> list[dict]:
    """One row per point: the parameter, the node's p-p, the amplitude ratio against ``ref_pp`` and the
    transmissibility p-p / 2A along ``axis`` (0: x, 1: y), the stability verdict (``stability_method`` hill,
    hill-converged, averaged or None) with the least stable oscillatory exponent (the margin), the slowest
    exponent a perturbation shows (:func:`slowest_rate`, relaxation poles included) and how it was reached
    (``verdict_by``; with hill-converged also ``hill_convergence``, the ladder of truncations; ``verdict_method``:
    the method whose verdict it is), and the solver's own figures. ``monodromy_period_s``: the longest common
    period a monodromy verdict is taken over (None: :data:`rotor_core.frequency.shooting.MAX_PERIOD_S`)."""
    rows = []
    for pt in curve.points:
        sol = pt.solution
        pp = sol.pp(node)
        A = pt.value if curve.parameter == "amplitude" else p.base_amplitude_m
        if stability_method and sol.converged:
            st = stability(sol, stability_method, monodromy_period_s=monodromy_period_s)
        else:
            st = dict(stable=None, growth_rate_1_s=float("nan"), mode_hz=float("nan"), whirl=None)
        row_extra = {}
        if "convergence" in st:
            row_extra["hill_convergence"] = st["convergence"]
        rows.append(
            dict(
                value=float(pt.value),
                pp_x_m=pp[0],
                pp_y_m=pp[1],
                amplitude_ratio=pp[axis] / ref_pp[axis] if ref_pp and ref_pp[axis] > 0 else float("nan"),
                transmissibility=pp[axis] / (2 * A) if A > 0 else float("nan"),
                stable=st["stable"],
                growth_rate_1_s=float(st["growth_rate_1_s"]),
                slowest_rate_1_s=slowest_rate(st),
                least_stable_mode_hz=float(st["mode_hz"]),
                least_stable_whirl=st["whirl"],
                verdict_by=verdict_by(st),
                verdict_method=verdict_method(st),
                converged=bool(sol.converged),
                residual=float(sol.residual),
                iterations=int(pt.iterations),
                **row_extra,
            )
        )
        if progress:
            progress(len(rows) / len(curve.points))
    return rows


def stability(sol: HBSolution, method: str = "hill", monodromy_period_s: float | None = None, **kw) -> dict:
    """A point's stability verdict by name: Hill's method (``hill``), its ladder of truncations
    (``hill-converged``), the averaged linearisation (``averaged``), all in :mod:`.stability`, the monodromy
    matrix (``monodromy``, :func:`rotor_core.frequency.shooting.monodromy_stability`), over common periods up to
    ``monodromy_period_s`` [s] (None: :data:`rotor_core.frequency.shooting.MAX_PERIOD_S`), or the leading
    Lyapunov exponent along the integrated orbit (``lyapunov``, :func:`rotor_core.frequency.shooting.
    lyapunov_stability`: any orbit, seconds to minutes a point)."""
    period = MAX_PERIOD_S if monodromy_period_s is None else float(monodromy_period_s)
    if method == "monodromy":
        return monodromy_stability(sol, max_period_s=period, **kw)
    if method == "lyapunov":
        return lyapunov_stability(sol, **kw)
    if method == "hill":
        return hill_stability(sol, **kw)
    if method in ("hill+monodromy", "hill-converged+monodromy"):
        return hill_then_monodromy(sol, converge=method.startswith("hill-converged"), max_period_s=period)
    if method == "hill-converged":
        return hill_converged(sol, **kw)
    if method == "averaged":
        return averaged_stability(sol)
    raise ValueError(
        "stability method: hill, hill+monodromy, hill-converged, hill-converged+monodromy, averaged, monodromy or "
        "lyapunov, "
        f"got {method!r}"
    )


#: the default verdict's monodromy is taken where its period takes at most this many steps (each integrator step
#: split in four; about 0.3 ms a step for 208 states): every speed of a B_N = 3.2 machine takes 12,800 (T = 5 /
#: f_rot, dt = 1 / (200 f_vc)), about 4 s; T = 0.25 s with f_vc = 224 Hz the fastest 44,800, about 14 s (the skew
#: ring at 100 Hz, Rayleigh 2 %: Hill 10.3 1/s, not converged in its ladder, the monodromy 1.6, the runs 1.9);
#: f_base = 300 Hz with f_vc = 224 Hz (T = 0.25 s) would take 60,000 and gets Hill's verdict (a 200-point curve
#: over 10-300 Hz ends there)
MONODROMY_MAX_STEPS = 48000


def hill_then_monodromy(sol: HBSolution, converge: bool = False, max_period_s: float | None = None) -> dict:
    """Hill's method at every point, and where the base frequencies have a short common period (up to
    ``max_period_s``, default :data:`rotor_core.frequency.shooting.MAX_PERIOD_S`, and at most
    :data:`MONODROMY_MAX_STEPS` steps) the
    monodromy matrix's verdict instead, Hill's kept beside it (``hill``: its stable, growth_rate_1_s, mode_hz,
    whirl and verdict_by; ``agrees``: the same sign).

    Why the monodromy wins where it exists: it is truncated neither in harmonics nor in modes, and it follows the
    one orbit a time run follows. At a commensurate point the torus is a family of periodic orbits that differ
    in the phase between the frequencies, and Hill's method on the torus treats the frequencies as independent:
    where a lattice difference k . f is 0 for a small k (the paper's ring at f_base = f_vc / 2 = 112 Hz: k = (2,
    -1)) the phase matters and the torus exponent is not this orbit's (measured: torus Hill 18.9 1/s at 118.7 Hz
    whatever its orders, 10.5-18.9 over five rungs; monodromy 32.4; perturbed time runs 35.0 at 112.5 Hz). Where
    no small k is resonant the two answer the same question, and the monodromy is the one not truncated (the
    passive ring with unbalance at 2100 rpm: Hill at its default orders -27.3 1/s, the monodromy 7.65, the time
    runs 8.2). Elsewhere the point's verdict is Hill's (``converge``: its ladder, :func:`hill_converged`), and
    ``monodromy`` says why there is no second one."""
    period = MAX_PERIOD_S if max_period_s is None else max_period_s
    m = monodromy_stability(sol, max_period_s=period, max_steps=MONODROMY_MAX_STEPS)
    if m["stable"] is None:
        h = hill_converged(sol) if converge else hill_stability(sol)
        return dict(h, monodromy=dict(reason=m["reason"]))
    h = hill_stability(sol)  # beside the monodromy, at the default orders: the ladder would not change the verdict
    beside = {k: h[k] for k in ("stable", "growth_rate_1_s", "mode_hz", "whirl")}
    beside["verdict_by"] = verdict_by(h)
    return dict(m, hill=beside, agrees=bool(m["stable"]) == bool(h["stable"]))
