"""Harmonic-balance frequency response (``rotor-core frc``): the periodic or quasi-periodic steady state over
f_base, A or speed by natural continuation (or pseudo-arclength), each point with its stability (Hill's method,
the averaged tangent, or the monodromy matrix) and optionally checked against twin Newmark runs from its state.

Points stream as they are solved (natural continuation; an arclength curve comes whole), each with its verdict;
``budget_s`` ends the curve at a wall time and says so. :func:`curve_parts` is the continuation one point at a
time that the frequency response's curve (:mod:`.response`) draws too.
"""

from __future__ import annotations

import math
import time
from collections.abc import Iterator
from dataclasses import dataclass, field

import numpy as np

from ..live import StopRun
from ..params import RotorParams, assumption_text, assumptions
from .engine import Context, StudyKind, finish, register
from .events import StudyPoint, StudyStarted
from .spec import Spec

#: the swept parameter -> the harmonic balance's name for it
PARAMETERS = {"base_frequency_hz": "f_base", "base_amplitude_m": "amplitude", "speed_rpm": "speed"}
#: how each stability verdict is reached, in words
STABILITY = dict(
    hill="Hill's method on the torus (rotor_core.frequency.stability.hill_stability)",
    averaged="eigenvalues of the linearisation with the links' tangent averaged over the torus",
    monodromy="Floquet multipliers of the monodromy matrix along the integrated orbit "
    "(rotor_core.frequency.shooting.monodromy_stability)",
    **{
        "hill+monodromy": "Hill's method on the torus, and where the frequencies have a short common period "
        "(48000 steps at most) the monodromy matrix's verdict instead, Hill's beside it (rotor_core.frequency."
        "continuation.hill_then_monodromy)"
    },
    none="not computed",
)
HILL_CONVERGE = ("none", "checks", "all")
#: a harmonic-balance point takes about this long with Hill's-method stability (20-75 ms measured: README) on
#: the default lattice (69 harmonics); the averaged verdict costs about 0.4 of it
SECONDS_PER_POINT = 0.075
DEFAULT_HARMONICS = 69
#: a monodromy step's cost [s] scales as states^2 (n_u + 2) (the rank-n_u update of every column, then the
#: diagonal): 0.31 ms measured for the passive ring's 208 states and 4 link coordinates (12,800 steps about 4 s,
#: 44,800 about 14 s); the drive line's 268 and 10 took 1.03 ms (588,000 steps in 606 s), this model says 1.03
SECONDS_PER_MONODROMY_STEP = 0.31e-3 / (208**2 * 6)
#: the longest common period a monodromy may be asked over [s]: 10 s is ten minutes of steps for the drive line
MONODROMY_PERIOD_MAX_S = 10.0
#: a check's measured rate agrees with the slowest exponent when within this fraction of it (issue 36: 25 %)
RATE_AGREEMENT = 0.25


def rate_agrees(measured: float | None, predicted: float | None) -> bool | None:
    """Whether a check's runs decay or grow at the rate the verdict says a perturbation shows: within
    :data:`RATE_AGREEMENT` of it (None where either is missing)."""
    if measured is None or predicted is None or not math.isfinite(predicted):
        return None
    return abs(measured - predicted) <= RATE_AGREEMENT * abs(predicted)


@dataclass
class FrcSpec(Spec):
    """``start``..``stop``: the swept ``variable`` (f_base [Hz], A [m] or speed [rpm]), ``n`` points."""

    variable: str = "base_frequency_hz"
    order: int | None = None  # one lattice order for every frequency (None: frequency.default_orders)
    orders: dict = field(default_factory=dict)  # an order per frequency name (f_base, f_vc, f_rot)
    node: int | None = None  # the shaft node whose p-p is reported (None: midspan)
    # hill+monodromy, hill, averaged, monodromy or none. The default: the monodromy's verdict where the frequencies
    # have a short common period (there the torus's Hill can miss the orbit's own exponent: CHANGELOG 0.6.0),
    # Hill's elsewhere; it costs seconds at such points only
    stability: str = "hill+monodromy"
    hill_converge: str = "none"  # with hill: raise the truncation until it converges at "checks" or "all" points
    # the longest common period [s] a monodromy verdict is taken over (shooting.MAX_PERIOD_S): longer ones with
    # stability="monodromy" (the drive line's 60 Hz point, 1.93 s: minutes)
    monodromy_period_s: float = 0.25
    arclength: bool = False  # pseudo-arclength continuation (follows folds) instead of natural continuation
    checks: int = 0  # points checked by twin Newmark runs from their state
    check_duration_s: float = 1.0  # the twin runs' length [s] (a rate of 2 1/s changes their distance e^2)
    # where a check's runs contradict Hill's verdict, the orbit's Lyapunov exponent replaces it (seconds to a minute)
    lyapunov_on_disagreement: bool = True
    budget_s: float | None = None  # wall time the curve may take (None: no budget)
    # foundation tones on top of the sine ({"tones": "f:A[:phase[:dir]],..."}, as rotor_core.environment's
    # motion_from_spec takes them; {}: none): each a base frequency of the lattice (f_t1, f_t2, ...), fixed
    # while the curve moves f_base, A or the speed
    motion: dict = field(default_factory=dict)

    def swept_name(self) -> str:
        return self.variable

    def tones(self, p: RotorParams) -> tuple:
        """The foundation tones of ``motion`` (directions default to ``p``'s); ValueError (one line) for a
        motion with no harmonic balance (random, a shock, a record) or a bad tone."""
        if not self.motion:
            return ()
        from ..base_motion import MotionError, parse_tones
        from ..environment import MOTION_KEYS, motion_kind_of

        unknown = set(self.motion) - set(MOTION_KEYS)
        kind = motion_kind_of(self.motion)
        if unknown or kind != "tones":
            what = ", ".join(sorted(unknown)) if unknown else (kind or "an empty motion")
            raise ValueError(
                f"motion: the harmonic balance takes foundation tones, not {what} (a steady state of random motion, "
                "a shock or a record is a time simulation's: the response or environment study)"
            )
        try:
            return parse_tones(self.motion["tones"], p.base_direction)
        except MotionError as e:
            raise ValueError(str(e)) from None

    def check_kind(self, p: RotorParams) -> None:
        if self.variable not in PARAMETERS:
            raise ValueError(f"variable: must be one of {', '.join(PARAMETERS)}, got {self.variable!r}")
        if not 1 <= int(self.n) <= 5000:
            raise ValueError(f"points: {self.n} is outside the allowed range [1, 5000]")
        if int(self.n) == 1:  # one operating point: its state and verdict
            if not 0 < self.start == self.stop:
                raise ValueError(f"one point: need 0 < from = to, got {self.start:g} to {self.stop:g}")
            if self.arclength:
                raise ValueError("arclength: needs a range of at least 2 points")
        elif not 0 < self.start < self.stop:
            raise ValueError(f"range: need 0 < from < to, got {self.start:g} to {self.stop:g}")
        if self.variable == "base_frequency_hz" and p.base_amplitude_m <= 0:
            raise ValueError("base excitation amplitude: must be > 0 for a curve over f_base")
        if self.variable == "base_amplitude_m" and p.base_frequency_hz <= 0:
            raise ValueError("base frequency: a curve over A needs a base frequency > 0")
        if self.variable == "speed_rpm" and p.unbalance_kgm <= 0 and p.base_amplitude_m <= 0:
            raise ValueError("unbalance: a curve over speed needs unbalance (or base excitation) > 0")
        if self.stability not in STABILITY:
            raise ValueError(f"stability: one of {', '.join(STABILITY)}, got {self.stability!r}")
        if self.hill_converge not in HILL_CONVERGE:
            raise ValueError(f"hill_converge: one of {', '.join(HILL_CONVERGE)}, got {self.hill_converge!r}")
        if self.hill_converge != "none" and self.stability not in ("hill", "hill+monodromy"):
            raise ValueError(f"hill_converge {self.hill_converge}: needs the stability by Hill's method")
        if not (math.isfinite(self.monodromy_period_s) and 0 < self.monodromy_period_s <= MONODROMY_PERIOD_MAX_S):
            raise ValueError(
                f"monodromy period: {self.monodromy_period_s:g} s is outside the allowed range (0, "
                f"{MONODROMY_PERIOD_MAX_S:g}]"
            )
        if not 0 <= int(self.checks) <= 50:
            raise ValueError(f"checks: {self.checks} is outside the allowed range [0, 50]")
        from ..frequency.harmonic_balance import tone_name

        tones = self.tones(p)
        known = {"f_base", "f_vc", "f_rot", *(tone_name(i) for i in range(len(tones)))}
        unknown = set(self.orders) - known
        if unknown:
            raise ValueError(f"harmonics: frequencies are {', '.join(sorted(known))}, got {', '.join(sorted(unknown))}")
        for h in ([self.order] if self.order is not None else []) + list(self.orders.values()):
            if not 1 <= h <= 32:
                raise ValueError(f"harmonics: {h} is outside the allowed range [1, 32]")
        if self.node is not None and not 0 <= int(self.node) <= p.n_elements:
            raise ValueError(f"node: {self.node} is outside the allowed range [0, {p.n_elements}]")

    def values_checked(self) -> list[float]:
        return [self.start, self.stop]  # the parameter's bounds are checked at the ends only (5000 points)

    def start_params(self, p: RotorParams) -> RotorParams:
        """``p`` at the curve's start (the harmonic balance is built there; each point sets its own value)."""
        return self.params_at(p, self.start)

    def harmonic_balance(self, p: RotorParams):
        from ..frequency import HarmonicBalance

        return HarmonicBalance(self.start_params(p), order=self.order, orders=dict(self.orders), tones=self.tones(p))

    def stability_method(self) -> str | None:
        if self.stability == "none":
            return None
        if self.hill_converge == "all":
            return {"hill": "hill-converged", "hill+monodromy": "hill-converged+monodromy"}[self.stability]
        return self.stability

    def stability_text(self) -> str:
        """What the verdicts rest on, in words, with the monodromy's longest common period where it is used."""
        text = STABILITY[self.stability]
        if "monodromy" in self.stability:
            text += f"; common periods up to {self.monodromy_period_s:g} s"
        return text

    def estimated_s(self, n_harmonics: int, p: RotorParams | None = None) -> float:
        """Wall time on one core: without ``p``, the paper's measured cost per point scaled by the lattice's
        size; with it, a point measured on ``p``'s machine (:func:`probed_point_s`, a verdict's cost: up to
        seconds) times the points, plus the monodromy matrices the stability takes (at each value whose
        frequencies have a common period: seconds each, where a point otherwise takes milliseconds)."""
        if p is None:
            per_point = SECONDS_PER_POINT * (1.0 if self.stability.startswith("hill") else 0.4)
            return int(self.n) * per_point * n_harmonics / DEFAULT_HARMONICS
        total = int(self.n) * probed_point_s(self.harmonic_balance(p), self.stability)
        if self.stability in ("hill+monodromy", "monodromy"):
            total += sum(self.monodromy_steps(p)) * SECONDS_PER_MONODROMY_STEP * _monodromy_size(self.start_params(p))
        return total

    def monodromy_steps(self, p: RotorParams) -> list[int]:
        """The monodromy steps each value's verdict takes (0: none there: no common period up to
        ``monodromy_period_s``, or, by default, more steps than
        :data:`rotor_core.frequency.continuation.MONODROMY_MAX_STEPS`)."""
        from ..frequency.continuation import MONODROMY_MAX_STEPS
        from ..frequency.harmonic_balance import HarmonicBalance
        from ..frequency.shooting import SUBSTEPS, common_period

        hb = HarmonicBalance(self.start_params(p), order=1, tones=self.tones(p))  # its base frequencies only
        out = []
        for v in np.linspace(self.start, self.stop, int(self.n)):
            at = self.params_at(p, float(v))
            period = common_period(hb.base_hz(at.base_frequency_hz, at.speed_rpm), self.monodromy_period_s)
            steps = 0 if period is None else int(round(period / at.time_step())) * SUBSTEPS
            out.append(0 if self.stability == "hill+monodromy" and steps > MONODROMY_MAX_STEPS else steps)
        return out


#: Newton matrices (link forces, their Jacobian and its LU) a curve's point takes, on average: 4.6 on the paper's
#: passive ring over 10-300 Hz, 2.5 on the drive line over 60-80 Hz (0.11 and 0.24 s a point measured, against
#: 24 and 98 ms a matrix); a point near a resonance takes more (the fan's 20-300 Hz: 25)
NEWTON_MATRICES_PER_POINT = 4.0


def probed_point_s(hb, stability: str) -> float:
    """A point's cost on ``hb``'s machine [s], measured on one probe at the start's linear guess: one Newton
    matrix (times :data:`NEWTON_MATRICES_PER_POINT`) and the verdict the stability takes there (Hill's method,
    or the averaged linearisation). Why a probe: the cost grows with the link coordinates, the lattice and the
    averaged modes below Hill's cutoff (158 on the drive line, 52 on the paper's machine) at powers a size
    model missed by 70x (0.7 s estimated for the drive line's 50 s)."""
    from ..frequency.harmonic_balance import HBSolution
    from ..frequency.stability import averaged_stability, hill_stability

    lin = hb.linear_parts()
    c0 = hb.linear_guess(lin)
    hb._newton_matrix(c0, lin)  # once untimed: the links' compiled laws load (or compile) on their first call
    t0 = time.perf_counter()
    hb._newton_matrix(c0, lin)
    t1 = time.perf_counter()
    probe = HBSolution(hb, lin, c0, True, 0, 0.0)
    if stability.startswith("hill"):
        hill_stability(probe)
    elif stability == "averaged":
        averaged_stability(probe)
    t2 = time.perf_counter()
    return NEWTON_MATRICES_PER_POINT * (t1 - t0) + (t2 - t1)


def _monodromy_size(p: RotorParams) -> float:
    """states^2 (n_u + 2) of ``p``'s averaged system: what a monodromy step's cost scales with."""
    from ..frequency.harmonic_balance import HarmonicBalance
    from ..modal import state_space

    hb = HarmonicBalance(p, order=1)
    s = hb.system
    n = state_space(s.mass, s.damping, s.stiffness)[0].shape[0]
    return float(n**2 * (hb.n_u + 2))


def curve_parts(hb, parameter: str, values, deadline=None, arclength: bool = False, progress=None) -> Iterator:
    """The curve over ``values`` as it is solved: natural continuation yields a one-point curve per value (each
    continuing the last), pseudo-arclength the whole curve once (``progress(fraction)`` on the way)."""
    from ..frequency.continuation import Curve, continuation, sweep

    if arclength:
        n = len(values)
        yield continuation(
            hb, parameter, values[0], values[-1], max_step=1.0 / max(n - 1, 1), progress=progress, deadline=deadline
        )
        return
    # what the next point continues from: the last two converged points (the secant) and the last factors, as
    # one sweep over every value keeps them (the same solutions, point for point)
    behind = Curve(parameter)
    for v in values:
        part = sweep(hb, parameter, [v], after=behind, deadline=deadline)
        behind.points = [pt for pt in behind.points + part.points if pt.solution.converged][-2:]
        behind.factor = part.factor
        yield part


def check_points(rows: list, n: int) -> list[int]:
    """Where to start Newmark runs: the largest response, the least stable point, then the ends and evenly
    spread points, n in all."""
    if n <= 0 or not rows:
        return []
    ok = [i for i, r in enumerate(rows) if r["converged"]]
    if not ok:
        return []
    picks = [max(ok, key=lambda i: max(rows[i]["pp_x_m"], rows[i]["pp_y_m"]))]
    rate = [r["growth_rate_1_s"] if np.isfinite(r["growth_rate_1_s"]) else -math.inf for r in rows]
    picks.append(max(ok, key=lambda i: rate[i]))
    picks += [ok[0], ok[-1]] + [ok[int(k)] for k in np.linspace(0, len(ok) - 1, n + 2)[1:-1]]
    return list(dict.fromkeys(picks))[:n]


def row_key(variable: str) -> str:
    """A point's value's name: over f_base f_base_hz (the name a bifurcation study's rows use), else the
    parameter's."""
    return "f_base_hz" if variable == "base_frequency_hz" else variable


class Frc(StudyKind):
    name = "frc"
    title = "harmonic-balance frequency response"
    spec = FrcSpec

    def run(self, p: RotorParams, spec: FrcSpec, ctx: Context) -> Iterator:
        from ..frequency.continuation import Curve, curve_rows, reference_pp
        from ..frequency.harmonic_balance import is_tone

        t0 = time.perf_counter()
        q = spec.start_params(p)
        hb = spec.harmonic_balance(p)
        parameter = PARAMETERS[spec.variable]
        node = spec.node
        axis = 1 if q.base_direction != "x" else 0
        ref = reference_pp(hb, node) if parameter != "speed" or q.base_amplitude_m > 0 else None
        method = spec.stability_method()
        key = row_key(spec.variable)
        orders = ", ".join(f"{k} {v}" for k, v in hb.orders.items())
        how = "pseudo-arclength" if spec.arclength else "natural continuation"
        motion = hb.motion()
        tones = "".join(
            f"; foundation tone {name} = {t.frequency_hz:g} Hz, {t.amplitude_m:.3g} m at {t.phase_deg:g} deg along "
            f"{t.direction}"
            for name, t in zip([n for n in hb.names if is_tone(n)], hb.tones)
        )
        yield StudyStarted(
            self.name,
            int(spec.n),
            f"harmonic balance over {spec.variable} {spec.start:g} to {spec.stop:g} ({how}, {int(spec.n)} points, "
            f"orders {orders}{tones}); stability: {spec.stability_text()}",
            assumptions(q),
            dict(
                variable=spec.variable,
                orders=hb.orders,
                reference_pp_m=ref,
                **({"motion": motion.to_dict()} if motion is not None else {}),
            ),
        )

        def must_stop() -> bool:  # the budget, or the caller's Stop (looked at every continuation step)
            late = spec.budget_s is not None and time.perf_counter() > t0 + spec.budget_s
            return late or ctx.interrupted()

        curve = Curve(parameter)
        rows: list = []
        curve_s = rows_s = 0.0
        stopped = False
        values = np.linspace(spec.start, spec.stop, int(spec.n))
        parts = curve_parts(hb, parameter, values, must_stop, spec.arclength, ctx.progress)
        try:
            while True:
                t1 = time.perf_counter()
                part = next(parts, None)
                curve_s += time.perf_counter() - t1
                if part is None:
                    break
                offset = len(rows)
                # each solution holds its linear parts (0.74 MB at the defaults): the checks start from the points
                # they pick, so the curve keeps every one only when there are checks, else the last
                curve.points = curve.points + part.points if spec.checks else part.points[-1:]
                curve.folds += [dict(f, index=f["index"] + offset) for f in part.folds]
                curve.coarse += [dict(f, index=f["index"] + offset) for f in part.coarse]
                curve.stopped = curve.stopped or part.stopped
                t1 = time.perf_counter()
                new = [
                    dict({key: r.pop("value")}, **r)
                    for r in curve_rows(part, q, ref, axis, node, method, monodromy_period_s=spec.monodromy_period_s)
                ]
                rows_s += time.perf_counter() - t1
                rows += new
                jumps = [f["value"] for f in curve.folds if f.get("jump")]
                yield StudyPoint(self.name, len(rows), max(int(spec.n), len(rows)), new, dict(jumps=jumps))
                if must_stop() and not spec.arclength and len(rows) < int(spec.n):
                    curve.stopped = curve.stopped or (
                        f"after {len(rows)} of {int(spec.n)} points: "
                        + ("stopped" if ctx.interrupted() else f"{time.perf_counter() - t0:.0f} s, its budget")
                    )
                    stopped = True
                    break
            t1 = time.perf_counter()
            checks = [] if stopped else self._checks(spec, curve, rows, key)
            check_s = time.perf_counter() - t1
        except StopRun:
            stopped, checks, check_s = True, [], 0.0
        finally:
            parts.close()
        last = curve.points[-1].solution if curve.points else None
        meta = dict(
            variable=spec.variable,
            axis="xy"[axis],
            folds=[f for f in curve.folds if not f.get("jump")],
            jumps=[f for f in curve.folds if f.get("jump")],
            coarse=list(curve.coarse),
            stopped=curve.stopped,
            harmonics=dict(
                orders=hb.orders,
                frequencies=hb.names,
                n_harmonics=hb.lattice.n_harmonics,
                grid_points=list(hb.lattice.shape),
            ),
            reference_pp_m=ref,
            **({"motion": motion.to_dict()} if motion is not None else {}),
            tones_at_last=last.tones(node)[:12] if last is not None else [],
            node=node,
            method=how,
            stability=spec.stability_text(),
            checks=checks,
            curve_s=curve_s,
            stability_s=rows_s,
            check_s=check_s,
        )
        yield finish(spec, q, rows, meta, stopped, t0)

    @staticmethod
    def _checks(spec: FrcSpec, curve, rows: list, key: str) -> list:
        """Twin Newmark runs from the chosen points' states: the measured growth beside the verdict (with
        ``hill_converge="checks"`` the converged ladder's verdict replaces the point's first). Where the runs'
        sign contradicts a Hill verdict (``lyapunov_on_disagreement``), the orbit's leading Lyapunov exponent
        (:func:`rotor_core.frequency.shooting.lyapunov_stability`) becomes the point's verdict, Hill's beside it:
        the runs only call for it; its value is its own."""
        from ..frequency.check import perturbed_growth
        from ..frequency.continuation import slowest_rate, verdict_by, verdict_method
        from ..frequency.shooting import lyapunov_stability
        from ..frequency.stability import hill_converged

        checks = []
        for i in check_points(rows, int(spec.checks)):
            run = perturbed_growth(curve.points[i].solution, duration_s=spec.check_duration_s)
            rate = run["growth_rate_1_s"]
            grows = None if rate is None else rate > 0
            # the ladder's last rung is the point's verdict from now on (a monodromy's verdict is not Hill's: kept)
            if spec.hill_converge == "checks" and rows[i]["verdict_method"] != "monodromy":
                st = hill_converged(curve.points[i].solution)
                rows[i].update(
                    stable=st["stable"],
                    growth_rate_1_s=st["growth_rate_1_s"],
                    slowest_rate_1_s=slowest_rate(st),
                    least_stable_mode_hz=st["mode_hz"],
                    least_stable_whirl=st["whirl"],
                    verdict_by=verdict_by(st),
                    verdict_method=verdict_method(st),
                    hill_convergence=st["convergence"],
                )
            # a time run that contradicts Hill's verdict calls for one not truncated in harmonics: the orbit's own
            # Lyapunov exponent (the monodromy's where the point is periodic; it is not, or it would have one)
            lyapunov = None
            if (
                spec.lyapunov_on_disagreement
                and grows is not None
                and rows[i]["stable"] is grows
                and rows[i]["verdict_method"] in ("hill", "hill-converged")
            ):
                hill = {k: rows[i][k] for k in ("stable", "growth_rate_1_s", "verdict_by")}
                st = lyapunov_stability(curve.points[i].solution)
                if st["stable"] is not None:
                    lyapunov = st
                    st = dict(st, hill=dict(hill, mode_hz=rows[i]["least_stable_mode_hz"]))
                    rows[i].update(
                        stable=st["stable"],
                        growth_rate_1_s=st["growth_rate_1_s"],
                        slowest_rate_1_s=st["growth_rate_1_s"],  # the leading Lyapunov exponent, whatever it is
                        least_stable_mode_hz=st["mode_hz"],
                        least_stable_whirl=None,
                        verdict_by=verdict_by(st),
                        verdict_method=verdict_method(st),
                    )
            checks.append(
                dict(
                    value=rows[i][key],
                    stable=rows[i]["stable"],
                    predicted_growth_rate_1_s=rows[i]["growth_rate_1_s"],
                    # what the perturbation should show, and whether the runs' rate is within RATE_AGREEMENT of it
                    predicted_slowest_rate_1_s=rows[i]["slowest_rate_1_s"],
                    rate_agrees=rate_agrees(rate, rows[i]["slowest_rate_1_s"]),
                    newmark_growth_rate_1_s=rate,
                    newmark_freq_hz=run["freq_hz"],
                    fit_from_s=run["fit_from_s"],
                    fit_to_s=run["fit_to_s"],
                    saturated=run["saturated"],
                    floor_reached=run["floor_reached"],
                    perturbation_m=run["perturbation_m"],
                    agrees=None if rows[i]["stable"] is None or grows is None else grows != rows[i]["stable"],
                    verdict_by=rows[i]["verdict_by"],
                    verdict_method=rows[i]["verdict_method"],
                    # the verdict's truncation: converged (its ladder's last rungs agree), False, or None (not raised)
                    truncation_converged=(rows[i].get("hill_convergence") or {}).get("converged"),
                    # the Lyapunov verdict that replaced Hill's here, or None
                    lyapunov=None
                    if lyapunov is None
                    else {
                        k: lyapunov[k]
                        for k in (
                            "growth_rate_1_s",
                            "growth_rate_se_1_s",
                            "exponents_1_s",
                            "duration_s",
                            "settled",
                            "mode_hz",
                        )
                    },
                )
            )
        return checks

    def table(self, result: dict) -> tuple[list[str], list[list]]:
        key = row_key(result["meta"]["variable"])
        cols = [key, "pp_x_m", "pp_y_m", "amplitude_ratio", "transmissibility", "stable", "growth_rate_1_s"]
        cols += ["least_stable_mode_hz", "least_stable_whirl", "converged", "residual", "iterations"]
        return cols, [[r.get(c) for c in cols] for r in result["rows"]]

    def summary(self, result: dict) -> str:
        rows, meta = result["rows"], result["meta"]
        if not rows:
            return "no points"
        key = row_key(meta["variable"])
        axis = meta["axis"]
        ok = [r for r in rows if r["converged"]]
        parts = [f"{len(ok)} of {len(rows)} points converged"]
        if ok:
            top = max(ok, key=lambda r: r[f"pp_{axis}_m"])
            parts.append(f"largest p-p {axis} {top[f'pp_{axis}_m'] * 1e6:.4g} um at {top[key]:.5g}")
        bad = [r for r in ok if r["stable"] is False]
        if bad:
            worst = max(bad, key=lambda r: r["growth_rate_1_s"])
            parts.append(
                f"{len(bad)} unstable, growing at up to {worst['growth_rate_1_s']:.3g} 1/s (at {worst[key]:.5g})"
            )
        if meta["jumps"]:
            parts.append("jumps near " + ", ".join(f"{f['value']:.5g}" for f in meta["jumps"]))
        against = [c for c in meta.get("checks", []) if c["agrees"] is False]
        if against:
            parts.append(
                f"{len(against)} of {len(meta['checks'])} Newmark checks disagree with the verdict (at "
                + ", ".join(f"{c['value']:.5g}" for c in against)
                + ")"
            )
        return "; ".join(parts) + f" ({assumption_text(RotorParams(**result['params']))})"

    def figures(self, result: dict) -> list:
        from ..report import study_figures as sf

        variable = result["meta"]["variable"]
        label, scale = sf.VARIABLE_AXIS.get(variable, ("speed [rpm]", 1.0))
        return [sf.frc_plot(sf.frc_columns(result["rows"], row_key(variable), scale), label)]


register(Frc())
