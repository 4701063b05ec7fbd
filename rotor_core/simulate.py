"""A time simulation of the coupled model: set up once, advance in chunks, stop any time.

>>> from rotor_core import RotorParams, Simulation
>>> p = RotorParams.preset("passive", base_amplitude_m=2e-4, base_frequency_hz=100.0)
>>> result = Simulation(p).run(duration_s=0.5)   # transient discarded until settled, then 0.5 s recorded
>>> result.settled, result.diverged
(True, False)
>>> round(result.pp("shaft[10].y") * 1e6)       # steady-state peak-to-peak at midspan [um]
422

For streaming (the dashboard), :meth:`Simulation.advance` runs a given number of steps and returns what was
recorded, keeping the state so the next call continues where this one stopped.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass

import numpy as np

from .assembly import CoupledSystem, build_system
from .base_motion import BaseMotion, MotionError, time_step_for, with_sine
from .elements.protocol import stacked_data
from .excitation import BaseExcitation, unbalance_force
from .integrate import (
    Controls,
    Links,
    Loads,
    Recorder,
    Speed,
    State,
    Status,
    band_factors,
    banded,
    kernel_for,
    sparse_rows,
)
from .params import ModelError, RotorParams
from .results import SimulationResult, divergence_explanation, window_change
from .statics import StaticState, static_equilibrium

#: steps per call of the compiled kernel (about 0.1 s of wall time for the paper model): Ctrl-C is seen between
#: calls, and a call costs tens of microseconds on top of its steps
SEGMENT_STEPS = 20_000


@dataclass
class Chunk:
    """What one :meth:`Simulation.advance` recorded."""

    t: np.ndarray  # [s]
    values: np.ndarray  # (len(t), len(dof_names)) [m or rad]
    dof_names: list
    status: int
    steps: int


#: two windows (or a record's two halves) whose change is below this count as settled (results.window_change)
SETTLE_TOL = 0.01


class Simulation:
    """The coupled model set up for time integration from its static equilibrium under gravity.

    ``record``: DOF names (or "all") to keep; ``record_every``: keep every k-th step (decimation);
    ``linear_solver``: "auto" (dense inverse or band by size, :func:`rotor_core.integrate.prefers_band`),
    "dense" or "banded".
    """

    NEWTON_TOL_FRACTION = 1e-9  # Newton stops when |dr| < this x clearance (or 1e-15 m)
    NEWTON_MAX = 50
    REFACTOR_TOL = 1e-3  # on a speed ramp, remake K_hat^-1 when the speed moved 0.1% of the top speed
    #: A run whose linearisation (about static equilibrium, and with the clearance closed) is stable goes on past
    #: the bearing bound (``divergence_clearances``): what passes it is a start-up transient or a large steady
    #: response, not a growing instability (a fan's start-up at 240 Hz passed 10 clearances and then settled
    #: within it). Such a run still ends as diverged past this many times the bound (mm for a 20 um clearance:
    #: no bearing works there, and a stable system's transient is bounded by its forcing well before).
    RUNAWAY_FACTOR = 100.0

    def __init__(
        self,
        params: RotorParams,
        record: str | list[str] = "node",
        node: int | None = None,
        record_every: int = 1,
        system: CoupledSystem | None = None,
        static: StaticState | None = None,
        linear_solver: str = "auto",
        base_motion: BaseMotion | None = None,
        base_rotation=None,
    ) -> None:
        self.params = params
        self.system = system or build_system(params)
        if base_motion is not None and params.base_amplitude_m > 0:
            # the knobs' sine and a motion on top of it: one foundation motion, the sine its first tone (its load
            # rows are the knobs' own, bit for bit: _motion_loads takes a zero-phase tone's as they are)
            base_motion = with_sine(
                base_motion, params.base_amplitude_m, params.base_frequency_hz, params.base_direction
            )
        self.base_motion = base_motion
        self.base_rotation = base_rotation
        rotation_rows = None
        if base_rotation is not None:
            self.system, rotation_rows = self._with_rotation(self.system, base_rotation)
        s = self.system
        self.node = params.middle_node if node is None else node
        if not 0 <= self.node <= params.n_elements:
            raise ValueError(f"node must be in 0..{params.n_elements}, got {self.node}")
        if record == "all":
            names = list(s.dofs.names)
        elif record == "node":
            names = [s.dofs.shaft_name(self.node, c) for c in "xy"]
        else:
            names = list(record)
        self.dof_names = names
        self.rec_idx = s.dofs.indices(names)
        self.record_every = max(1, int(record_every))
        # a sampled foundation motion was made on its own grid (by time_step_for, or a caller's step): the run
        # steps on it; tones alone take the paper's rule with their frequencies among the excitations
        sampled = base_motion.sampled if base_motion is not None else None
        self.dt = sampled.dt_s if sampled is not None else time_step_for(params, base_motion)
        if base_rotation is not None and base_rotation.top_frequency_hz > 0 and sampled is None and params.dt_s is None:
            self.dt = min(self.dt, 1.0 / (params.steps_per_period * base_rotation.top_frequency_hz))

        self._lin = banded(s.mass, s.damping, s.gyroscopic, s.stiffness, s.circulatory)
        if base_motion is None:
            harm_dof, harm_sin, harm_cos = s.base_load_coefficients()
            harm_w = np.full(len(harm_dof), 2 * np.pi * s.base.frequency_hz)
            table = ()
        else:
            harm_dof, harm_sin, harm_cos, harm_w, table = self._motion_loads(base_motion)
        if rotation_rows is not None:  # the base rotation's tones, after the foundation's
            harm_dof, harm_sin, harm_cos, harm_w = (
                np.concatenate([a, b]) for a, b in zip((harm_dof, harm_sin, harm_cos, harm_w), rotation_rows)
            )
        self._rotation_steps = None
        if base_rotation is not None and base_rotation.record is not None:
            from .base_rotation import RotationError, record_table

            if table:
                raise RotationError(
                    "base rotation: a rate record with a sampled foundation motion (record, random or shock) is not "
                    "taken yet; give the translation as tones, or the rotation as steady rates and tones"
                )
            table = record_table(s, base_rotation, s.speed.omega0, self.dt)
            self._rotation_steps = table[4].shape[0]
        self._loads = Loads(
            s.gravity_load, harm_dof, harm_sin, harm_cos, harm_w, s.unbalance_dofs(), float(s.unbalance_kgm), *table
        )
        self._speed = Speed(s.speed.omega0, s.speed.alpha, s.speed.top)
        groups = s.links.compiled_groups()
        self._kernel = kernel_for(groups)
        self._links = Links(*sparse_rows(s.selection), *stacked_data(groups))
        self._newton_tol = max(self.NEWTON_TOL_FRACTION * s.length_scale_m, 1e-15)
        # The numerical guard bounds every DOF's excursion from where the foundation has taken it: a shock's
        # foundation moves on at its velocity change (1.4 m/s after 20 g for 11 ms) and its travel is not
        # runaway numerics (before, a 2 s shock run stopped at 1 m of travel and was called diverged).
        self.guard_m = params.divergence_limit_m + (base_motion.travel_m() if base_motion is not None else 0.0)
        self._controls = Controls(
            params.newmark_beta,
            params.newmark_gamma,
            self.guard_m,
            params.divergence_bound_m,
            self._newton_tol,
            self.NEWTON_MAX,
            self.REFACTOR_TOL,
            band_factors(s.n_dof, self._lin.bw, linear_solver),
        )

        self.static = static or static_equilibrium(s)
        _check_static_within_bounds(self.static.displacement, s, params)
        self.x = self.static.displacement + params.imperfection_m * imperfection_shape(s)
        self.v = np.zeros_like(self.x)
        self.a = self._initial_acceleration()
        r0 = s.selection @ self.x
        self.link_history = np.vstack([r0, r0, r0])  # link coordinates at the last three steps
        self.step = 0
        self.status = Status.OK
        self.failed_at_s: float | None = None
        self.wall_s = 0.0
        self.bound = BoundPasses(params.divergence_bound_m, self.RUNAWAY_FACTOR * params.divergence_bound_m)

    # ---------------------------------------------------------------- set-up helpers
    def _with_rotation(self, s: CoupledSystem, rotation):
        """The system with a base rotation's steady load added to its constant one (it enters the static
        equilibrium the run starts from, as gravity does) and the rotation's harmonic rows
        (:mod:`rotor_core.base_rotation`)."""
        from dataclasses import replace

        from .base_rotation import RotationError, rotation_loads

        rotation.check()
        if s.speed.alpha > 0:
            raise RotationError(
                "base rotation: a run-up changes the spin its gyroscopic load is made with; run it at constant speed"
            )
        constant, rows = rotation_loads(s, rotation, s.speed.omega0)
        s = replace(s, gravity_load=s.gravity_load + constant)
        if rotation.roll_rad_s:
            from .base_rotation import roll_matrices

            C, K = roll_matrices(s, rotation.roll_rad_s, s.speed.omega0)
            s = replace(s, damping=C, stiffness=K)
        return s, rows

    def _motion_loads(self, motion: BaseMotion):
        """The kernel's load arrays of a :class:`~rotor_core.base_motion.BaseMotion`: one harmonic row per
        tone and support DOF (``u_b = A sin(w t + phase)`` gives k A sin(w t + phase) + c A w cos(w t + phase)),
        and the sampled part's table of gains."""
        s = self.system
        if not s.supports and any(motion.axes_used):
            raise ModelError(
                f"base motion: model {getattr(s.model, 'name', '?')!r} has no supports, and the foundation moves "
                "the rotor only through them"
            )
        dofs, sins, coss, ws = [], [], [], []
        for tone in motion.tones:
            ph = np.deg2rad(tone.phase_deg)
            unit = BaseExcitation(tone.amplitude_m, tone.frequency_hz, tone.direction)
            for dof, ks, cs in s.base_load(unit):
                dofs.append(dof)
                if tone.phase_deg == 0.0:  # the paper's sine, bit for bit
                    sins.append(ks)
                    coss.append(cs)
                else:
                    sins.append(ks * np.cos(ph) - cs * np.sin(ph))
                    coss.append(ks * np.sin(ph) + cs * np.cos(ph))
                ws.append(2 * np.pi * tone.frequency_hz)
        table = ()
        sampled = motion.sampled
        if sampled is not None:
            gains = s.foundation_gains()
            table = (
                s.dofs.indices([g[0] for g in gains]),
                np.array([g[1] for g in gains], dtype=np.int64),
                np.array([g[2] for g in gains], dtype=float),
                np.array([g[3] for g in gains], dtype=float),
                np.ascontiguousarray(sampled.displacement),
                np.ascontiguousarray(sampled.velocity),
            )
        return (
            s.dofs.indices(dofs),
            np.array(sins, dtype=float),
            np.array(coss, dtype=float),
            np.array(ws, dtype=float),
            table,
        )

    def _initial_acceleration(self) -> np.ndarray:
        s = self.system
        loads = self._loads
        f = s.gravity_load + s.selection.T @ s.link_forces(self.x, 0.0) - s.stiffness_at(s.speed.omega0) @ self.x
        np.add.at(f, loads.harm_dof, loads.harm_cos)  # cos(0) = 1, sin(0) = 0
        if loads.table_dof.shape[0]:
            np.add.at(
                f,
                loads.table_dof,
                loads.table_k * loads.table_x[0, loads.table_axis] + loads.table_c * loads.table_v[0, loads.table_axis],
            )
        if s.unbalance_kgm:
            f[loads.rot_dof] += unbalance_force(s.unbalance_kgm, s.speed.omega0, float(s.speed.accel(0.0)), 0.0)
        return consistent_acceleration(s.mass, s.damping, f)

    # ---------------------------------------------------------------- stepping
    @property
    def t(self) -> float:
        return self.step * self.dt

    @property
    def finished_badly(self) -> bool:
        return self.status != Status.OK

    def advance(self, n_steps: int) -> Chunk:
        """Run up to n_steps steps (fewer if it diverges) and return what was recorded."""
        n_steps = int(n_steps)
        cap = n_steps // self.record_every + 2
        rec = np.empty((cap, len(self.rec_idx)))
        rec_t = np.empty(cap)
        if self.status != Status.OK or n_steps <= 0:
            return Chunk(rec_t[:0], rec[:0], self.dof_names, self.status, 0)
        if self._rotation_steps is not None and self.step + n_steps >= self._rotation_steps:
            from .base_rotation import RotationError

            raise RotationError(
                f"the base's rate record lasts {(self._rotation_steps - 1) * self.dt:.6g} s; a run to "
                f"{(self.step + n_steps) * self.dt:.6g} s would outlast it"
            )
        lasts = self.base_motion.lasts_s() if self.base_motion is not None else None
        if lasts is not None and self.step + n_steps >= self.base_motion.sampled.displacement.shape[0]:
            raise MotionError(
                f"the base motion lasts {lasts:.6g} s; a run to {(self.step + n_steps) * self.dt:.6g} s would "
                "outlast it"
            )
        t0 = time.perf_counter()
        done = n_rec = 0
        status = Status.OK
        # each call starts at the bearing bound: a call in which it is passed again records it (the kept window of
        # a run whose steady response is beyond the bound says so)
        self._controls = self._controls._replace(link_limit=self.bound.bound_m)
        self.bound.calls += 1
        # in segments: Python sees a Ctrl-C only between calls of the compiled kernel, and recording follows the
        # global step index, so segments give the same numbers as one call, bit for bit. A speed ramp refactors
        # its linear part as the speed moves, counted from this call's start (as it always was: its callers,
        # run_up and the dashboard's stream, advance window by window); a later segment of the call goes on
        # from the speed the previous one factored at, so it factors where one call would have.
        speed = self._speed
        while done < n_steps and status == Status.OK:
            status, seg_done, seg_rec, _, factored = self._kernel(
                min(n_steps - done, SEGMENT_STEPS),
                self.step,
                self.dt,
                State(self.x, self.v, self.a, self.link_history),
                self._lin,
                self._loads,
                speed,
                self._links,
                self._controls,
                Recorder(self.rec_idx, self.record_every, rec[n_rec:], rec_t[n_rec:]),
            )
            if self._speed.alpha > 0:
                speed = self._speed._replace(factor_at=factored)
            self.step += seg_done
            done += seg_done
            n_rec += seg_rec
            if status == Status.DIVERGED and self._goes_on_past_bound():
                status = Status.OK
        self.wall_s += time.perf_counter() - t0
        if status != Status.OK:
            self.status = Status(status)
            self.failed_at_s = self.t
        return Chunk(rec_t[:n_rec], rec[:n_rec], self.dof_names, status, done)

    def advance_time(self, seconds: float) -> Chunk:
        return self.advance(int(round(seconds / self.dt)))

    def stream(self, total_s: float, chunk_s: float = 0.05) -> Iterator[Chunk]:
        """Yield chunks until total_s of simulated time or a failure; the caller may stop early."""
        end_step = self.step + int(round(total_s / self.dt))
        per = max(1, int(round(chunk_s / self.dt)))
        while self.step < end_step and self.status == Status.OK:
            yield self.advance(min(per, end_step - self.step))

    # ---------------------------------------------------------------- whole runs
    def run(
        self,
        duration_s: float = 1.0,
        discard_s: float | str = "auto",
        max_discard_s: float = 8.0,
        settle_tol: float = SETTLE_TOL,
        progress: Callable[[float], None] | None = None,
    ) -> SimulationResult:
        """Discard a transient, then record ``duration_s`` of steady state.

        ``discard_s="auto"``: advance window by window (each ``duration_s`` long) until two consecutive windows
        agree (peak-to-peak and mean of every recorded signal within ``settle_tol`` of the peak-to-peak), at most
        ``max_discard_s``; the last window is the result. A number: discard exactly that long, and ``settled``
        compares the steady window's two halves. ``settle_change`` says by how much the windows differed: a
        response that keeps wandering (not periodic) is reported as not settled, with its wander.
        ``progress(fraction)`` is called after each window.
        """
        if duration_s <= 0:
            raise ValueError(f"duration_s must be > 0, got {duration_s}")
        floor = self.settle_floor_m
        change = float("inf")
        if discard_s == "auto":
            prev = None
            windows = 0
            max_windows = max(2, int(np.ceil(max_discard_s / duration_s)) + 1)
            while True:
                chunk = self.advance_time(duration_s)
                windows += 1
                if progress:
                    progress(min(1.0, windows / max_windows))
                if self.status != Status.OK:
                    chunk = _joined(prev, chunk)  # the growth is fitted over the last two windows
                    break
                if prev is not None:
                    change = window_change(prev.values, chunk.values, floor)
                    if change <= settle_tol or windows >= max_windows:
                        break
                prev = chunk
            discard_used = self.t - duration_s
        else:
            discard_s = float(discard_s)
            if discard_s < 0:
                raise ValueError(f"discard_s must be >= 0, got {discard_s}")
            last = None
            for c in self.stream(discard_s, chunk_s=max(duration_s, 0.1)):
                last = c  # kept: a run that diverges while discarding is summarised from it
            chunk = self.advance_time(duration_s) if self.status == Status.OK else last or self.advance(0)
            if self.status != Status.OK and chunk is not last:
                chunk = _joined(last, chunk)
            half = len(chunk.t) // 2
            if self.status == Status.OK and half > 2:
                change = window_change(chunk.values[:half], chunk.values[half : 2 * half], floor)
            discard_used = discard_s
            if progress:
                progress(1.0)
        settled = self.status == Status.OK and change <= settle_tol
        return self.result_from(chunk.t, chunk.values, settled, change, discard_used)

    @property
    def settle_floor_m(self) -> float:
        """The p-p below which a signal's change between windows does not count against settling [m]: 1e-3 of
        the links' length scale (20 nm for the paper's clearance), and at least 1 nm (a model without nonlinear
        links has no length scale: its noise-level signals, 1e-20 m, were 'NOT settled')."""
        return max(1e-3 * self.system.length_scale_m, 1e-9)

    def _goes_on_past_bound(self) -> bool:
        """The link bound was just passed: go on (True, with the runaway bound for the rest of this call) when the
        linearised system at this speed is stable and the runaway bound is not what was passed."""
        b = self.bound
        if self._controls.link_limit >= b.runaway_m:
            b.runaway = True
            return False
        if b.linear is None:
            b.linear = self.linear_verdict()
        if not b.linear["stable"]:
            return False
        b.passed(self.t, self.bound.calls)
        self._controls = self._controls._replace(link_limit=b.runaway_m)
        return True

    def linear_verdict(self) -> dict:
        """The stability of the system linearised about its static equilibrium at the current speed, and with the
        clearance closed (:mod:`rotor_core.modal`): ``{stable, speed_rpm, least_damped: {freq_hz, whirl,
        growth_rate_1_s}}``, the least-damped vibration mode of the two linearisations."""
        from .modal import NON_VIBRATING, closed_clearance_modes, linearise, modes_at

        lin = linearise(self.system, self.static)
        rpm = float(self.system.speed.omega(self.t)) * 60.0 / (2.0 * np.pi)
        both = (modes_at(self.system, rpm, lin), closed_clearance_modes(self.params, rpm, self.system, lin)[0])
        rows = [
            (float(m.eigenvalues[i].real), float(m.frequencies_hz[i]), m.whirl[i])
            for m in both
            for i, w in enumerate(m.whirl)
            if w not in NON_VIBRATING
        ]
        stable = all(m.stable for m in both)
        rate, freq, whirl = max(rows) if rows else (float("nan"), float("nan"), None)
        return dict(
            stable=bool(stable),
            speed_rpm=rpm,
            least_damped=dict(freq_hz=freq, whirl=whirl, growth_rate_1_s=rate),
        )

    def base_displacement(self, t: np.ndarray) -> np.ndarray:
        """The foundation's displacement (n, 2) in X and Y at times ``t`` [m]: the run's motion, or the knobs'
        sine when it has none."""
        t = np.asarray(t, float)
        if self.base_motion is not None:
            return self.base_motion.displacement(t)
        base = self.system.base
        return base.displacement(t)[:, None] * base.axes[None, :]

    def divergence_reason(self) -> str | None:
        """What stopped the run, in words with its bound (None while it runs on)."""
        p = self.params
        if self.status == Status.DIVERGED and self.bound.runaway:
            lin = self.bound.linear["least_damped"]
            return (
                f"a bearing's relative displacement passed {self.RUNAWAY_FACTOR:g} times the bearing bound of "
                f"{p.divergence_clearances:g} clearances ({self.bound.runaway_m * 1e6:.4g} um), which the run had "
                f"gone on past at t = {self.bound.first_s:.4f} s because its linearisation is stable (least damped "
                f"{lin['freq_hz']:.2f} Hz {lin['whirl']}, {lin['growth_rate_1_s']:.3g} 1/s): a growth the "
                "linearisation does not have (parametric or nonlinear)"
            )
        return {
            Status.OK: None,
            Status.DIVERGED: f"a bearing's relative displacement passed {p.divergence_clearances:g} clearances "
            f"({p.divergence_bound_m * 1e6:.4g} um)",
            Status.NUMERIC_GUARD: f"a displacement passed the numerical guard of {self.guard_m:.3g} m from the "
            "foundation's travel, or became non-finite",
            Status.NEWTON_FAILED: "the Newton iteration on the bearing forces failed",
        }[self.status]

    def result_from(
        self, t: np.ndarray, values: np.ndarray, settled: bool, change: float, discard_s: float
    ) -> SimulationResult:
        """A :class:`SimulationResult` of recorded samples (t, values) with this run's state and parameters."""
        p = self.params
        diverged = self.status != Status.OK
        reason = None
        if diverged:
            reason = f"diverged at t = {self.failed_at_s:.4f} s: {self.divergence_reason()}. " + divergence_explanation(
                p
            )
        return SimulationResult(
            t=t,
            values=values,
            dof_names=list(self.dof_names),
            params=p.values(),
            node=self.node,
            dt_s=self.dt,
            n_steps=self.step,
            discard_s=max(discard_s, 0.0),
            settled=settled,
            settle_change=change,
            diverged=diverged,
            diverged_at_s=self.failed_at_s if diverged else None,
            divergence_reason=reason,
            solver_wall_s=self.wall_s,
            f_rot_hz=p.f_rot_hz,
            f_vc_hz=p.f_vc_hz,
            b_n=p.b_n_used,
            b_n_geometric=p.b_n_geometric,
            static_displacement=self.static.displacement.copy(),
            all_dof_names=list(self.system.dofs.names),
            bearing_bound=self.bound.summary(float(t[0]) if len(t) else self.t),
            base_rotation=self.base_rotation.to_dict() if self.base_rotation is not None else None,
            base_displacement=self.base_displacement(t),
        )


@dataclass
class BoundPasses:
    """Where a run went past the bearing bound and on (:meth:`Simulation._goes_on_past_bound`)."""

    bound_m: float  # the bearing bound [m] (divergence_clearances x clearance)
    runaway_m: float  # past this a run ends as diverged even with a stable linearisation [m]
    first_s: float | None = None  # when the bound was first passed [s]
    last_s: float | None = None  # when last passed (at the start of the last call that passed it) [s]
    last_call: int = 0  # which advance() call last passed it
    calls: int = 0
    linear: dict | None = None  # Simulation.linear_verdict(), once the bound was passed
    runaway: bool = False

    def passed(self, t: float, call: int) -> None:
        if self.first_s is None:
            self.first_s = t
        if call != self.last_call:
            self.last_s, self.last_call = t, call

    def summary(self, kept_from_s: float) -> dict | None:
        """The JSON form for a result whose kept window starts at ``kept_from_s`` [s]; None when never passed."""
        if self.first_s is None:
            return None
        return dict(
            bound_m=self.bound_m,
            first_passed_s=self.first_s,
            last_passed_s=self.last_s,
            in_kept_window=self.last_s >= kept_from_s,
            kept_from_s=kept_from_s,
            runaway_bound_m=self.runaway_m,
            linearisation=self.linear,
        )


def bound_text(summary: dict | None, clearances: float) -> str | None:
    """The sentence a result prints about a bearing bound it went past (None when it did not)."""
    if summary is None:
        return None
    lin = summary["linearisation"]["least_damped"]
    head = (
        f"a bearing's relative displacement passed the bound of {clearances:g} clearances "
        f"({summary['bound_m'] * 1e6:.4g} um) at t = {summary['first_passed_s']:.4f} s; the linearised system is "
        f"stable at {summary['linearisation']['speed_rpm']:.0f} rpm (least damped {lin['freq_hz']:.2f} Hz "
        f"{lin['whirl']}, {lin['growth_rate_1_s']:.3g} 1/s), so the run went on"
    )
    if summary["in_kept_window"]:
        return head + (
            f"; the kept window passes it too (last at t = {summary['last_passed_s']:.4f} s): the steady response "
            "is beyond the bound, a bearing overload rather than a growing whirl"
        )
    return head + (
        f"; it was a start-up transient: the kept window (from t = {summary['kept_from_s']:.4f} s) stays within it"
    )


def _check_static_within_bounds(x0: np.ndarray, system: CoupledSystem, p: RotorParams) -> None:
    """A model whose static equilibrium is already past the divergence bound or the numerical guard cannot be
    run (it would 'diverge' on its first step): refuse it with the numbers."""
    r = system.selection @ x0
    if r.size and np.max(np.abs(r)) >= p.divergence_bound_m:
        raise ModelError(
            f"the static equilibrium puts a bearing's relative displacement at {np.max(np.abs(r)) * 1e6:.4g} um, "
            f"past the divergence bound of {p.divergence_clearances:g} clearances ({p.divergence_bound_m * 1e6:.4g} "
            "um): the contact is too soft or the load too large for this bound"
        )
    if np.max(np.abs(x0)) >= p.divergence_limit_m:
        raise ModelError(
            f"the static equilibrium moves a DOF by {np.max(np.abs(x0)):.3g} m, past the numerical guard "
            f"divergence_limit_m = {p.divergence_limit_m:g} m"
        )


def _joined(first: Chunk | None, second: Chunk) -> Chunk:
    """Two consecutive chunks as one (first may be None)."""
    if first is None:
        return second
    return Chunk(
        np.concatenate([first.t, second.t]),
        np.vstack([first.values, second.values]),
        second.dof_names,
        second.status,
        first.steps + second.steps,
    )


def imperfection_shape(system: CoupledSystem) -> np.ndarray:
    """A unit rigid tilt of the shaft about midspan in the XZ plane: x = +1 m at the left end, -1 m at the right
    (and the matching slope psi = dx/dz), zero elsewhere. Scaled by ``imperfection_m`` it is the deliberate
    antisymmetric seed of a run (:attr:`RotorParams.imperfection_m`)."""
    d = system.dofs
    z = system.shaft.node_z_m
    e = np.zeros(len(d))
    length = z[-1] - z[0]
    e[d.shaft_indices("x")] = 1.0 - 2.0 * (z - z[0]) / length
    e[d.shaft_indices("psi")] = -2.0 / length
    return e


def consistent_acceleration(M: np.ndarray, C: np.ndarray, f: np.ndarray) -> np.ndarray:
    """Acceleration at t = 0 from ``M a = f`` (f: every force but inertia, the state at rest).

    DOFs without mass (a ring's internal nodes) have no inertia row: their equation ``C v + K x = f`` is first
    order. Started at rest on its own solution (static equilibrium), its time derivative gives their
    acceleration, ``C_ff a_f = -C_fm a_m`` (v = 0, f constant on those rows), and Newmark then advances them
    with the trapezoidal rule on their velocity."""
    massless = ~np.any(M != 0.0, axis=1)
    if not massless.any():
        return np.linalg.solve(M, f)
    m = ~massless
    a = np.zeros_like(f)
    a[m] = np.linalg.solve(M[np.ix_(m, m)], f[m])
    a[massless] = -np.linalg.solve(C[np.ix_(massless, massless)], C[np.ix_(massless, m)] @ a[m])
    return a


def simulate(
    params: RotorParams,
    duration_s: float = 1.0,
    discard_s: float | str = "auto",
    node: int | None = None,
    record: str | list[str] = "node",
    record_every: int = 1,
    **run_kw,
) -> SimulationResult:
    """One steady-state run; see :meth:`Simulation.run`."""
    return Simulation(params, record=record, node=node, record_every=record_every).run(
        duration_s=duration_s, discard_s=discard_s, **run_kw
    )


@dataclass
class RunUp:
    """A speed ramp's single-amplitude envelope at the node against speed, its peaks and its end."""

    speed_rpm: np.ndarray  # mean speed of each envelope window
    amp_x_m: np.ndarray  # single amplitude (half the window's peak-to-peak)
    amp_y_m: np.ndarray
    peaks: list  # [{speed_rpm, amplitude_m}] of the Y envelope, largest first
    diverged: bool
    diverged_at_s: float | None
    divergence_speed_rpm: float | None
    n_steps: int
    dt_s: float
    wall_s: float
    window_s: float
    # what the amplitudes are measured from: "fixed ground" on a fixed foundation (the paper's run-ups), "the
    # foundation" when the foundation moves (a shock's travel, tones' own amplitude are not the rotor's whirl)
    relative_to: str = "fixed ground"

    @property
    def status(self) -> str:
        return "diverged" if self.diverged else "ok"

    def to_dict(self, arrays: bool = False) -> dict:
        out = dict(
            status=self.status,
            diverged=self.diverged,
            diverged_at_s=self.diverged_at_s,
            divergence_speed_rpm=self.divergence_speed_rpm,
            peaks=self.peaks,
            n_steps=self.n_steps,
            dt_s=self.dt_s,
            wall_s=self.wall_s,
            window_s=self.window_s,
            relative_to=self.relative_to,
            max_amp_y_m=float(np.max(self.amp_y_m)) if len(self.amp_y_m) else None,
        )
        if arrays:
            out.update(speed_rpm=self.speed_rpm.tolist(), amp_x_m=self.amp_x_m.tolist(), amp_y_m=self.amp_y_m.tolist())
        return out


class RunUpRecord:
    """A speed ramp recorded chunk by chunk (the node's X and Y every ``record_every`` steps), so a live view
    can draw it as it goes; :meth:`result` makes the :class:`RunUp` of what was recorded. With a ``base_motion``
    the node's X and Y are recorded relative to the foundation (an absolute envelope would be the foundation's
    own travel: 2 m after 1.5 s behind a 20 g 11 ms shock)."""

    def __init__(self, p: RotorParams, record_every: int = 10, base_motion: BaseMotion | None = None) -> None:
        self.sim = Simulation(p, record_every=record_every, base_motion=base_motion)
        self._t0 = time.perf_counter()
        self.ts: list = []
        self.xs: list = []
        self.ys: list = []

    def chunks(self, duration_s: float, chunk_s: float = 1.0) -> Iterator[Chunk]:
        """Advance and record in chunks of ``chunk_s`` simulated seconds until ``duration_s`` or a failure."""
        moving = self.sim.base_motion is not None
        for c in self.sim.stream(duration_s, chunk_s=chunk_s):
            xy = c.values[:, :2] - self.sim.base_displacement(c.t) if moving else c.values[:, :2]
            self.ts.append(c.t)
            self.xs.append(xy[:, 0])
            self.ys.append(xy[:, 1])
            yield c

    def result(self, window_s: float = 0.05) -> RunUp:
        from .analysis import response_peaks, runup_envelope

        sim = self.sim
        t = np.concatenate(self.ts) if self.ts else np.zeros(0)
        rpm = sim.system.speed.rpm(t)
        s_x, a_x = runup_envelope(t, np.concatenate(self.xs) if self.xs else t, rpm, window_s)
        s_y, a_y = runup_envelope(t, np.concatenate(self.ys) if self.ys else t, rpm, window_s)
        diverged = sim.status != Status.OK
        return RunUp(
            s_y,
            a_x,
            a_y,
            response_peaks(s_y, a_y),
            diverged,
            sim.failed_at_s if diverged else None,
            float(sim.system.speed.rpm(sim.failed_at_s)) if diverged else None,
            sim.step,
            sim.dt,
            time.perf_counter() - self._t0,
            window_s,
            "the foundation" if sim.base_motion is not None else "fixed ground",
        )


def run_up(
    p: RotorParams,
    duration_s: float,
    record_every: int = 10,
    window_s: float = 0.05,
    progress: Callable[[float], None] | None = None,
) -> RunUp:
    """A speed ramp (p.angular_accel_rad_s2 from p.speed_rpm to p.final_speed_rpm) for duration_s: the envelope
    of the node's X and Y in windows of window_s against speed, and its peaks. ``progress(fraction)`` is
    called after each simulated second."""
    rec = RunUpRecord(p, record_every)
    for _ in rec.chunks(duration_s, chunk_s=1.0):
        if progress:
            progress(min(rec.sim.t / duration_s, 1.0))
    return rec.result(window_s)
