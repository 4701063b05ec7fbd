"""A run streamed as it goes, for a live view: the dashboard's worker only moves these events through a pipe.

:func:`live_run` is a generator: it advances a :class:`~rotor_core.simulate.Simulation` in chunks of about
``chunk_wall_s`` of compute, and yields what a view draws: the start, thinned samples of the chosen node
(relative to its housing by default: a bearing node to its outer ring), spectra over the whole steady record so
far (1 Hz resolution once 1 s is in) with their combination tones and Poincare samples, the modal summary once,
and the end with the
:class:`~rotor_core.results.SimulationResult` of the steady record and its
:class:`~rotor_core.analysis.SteadyState`. The caller cancels by closing the generator (nothing runs between
events), or stops it keeping what was computed by throwing :class:`StopRun` into it.

The settle rule is the one :meth:`Simulation.run` uses (:func:`~rotor_core.results.window_change` of the last
two windows against ``settle_tol``).
"""

from __future__ import annotations

import time
from collections.abc import Iterator
from dataclasses import dataclass

import numpy as np

from .analysis import every_kth, steady_state, tone_table, window_spectrum
from .analysis.poincare import poincare_samples
from .analysis.thin import peak_preserving
from .integrate import Status
from .params import RotorParams
from .results import window_change


@dataclass
class RunOptions:
    run_s: float = 1.5  # simulated time [s]
    window_s: float = 0.5  # the settle rule compares the last two windows of this length [s]
    transient_s: float | None = None  # start-up dropped from orbit, spectrum and result; None: min(0.5, run_s / 3)
    node: int | None = None  # shaft node drawn (None: midspan; 0 and NE: the bearing nodes)
    relative_to_housing: bool = True  # relative to its housing (bearing node: its outer ring; else the supports)
    first_chunk_s: float = 0.02  # simulated time of the first chunk, so the first points come at once [s]
    chunk_wall_s: float = 0.1  # compute per later chunk [s]
    spectrum_every_s: float = 0.4  # wall time between spectra (at least 3x what one takes) [s]
    max_points_per_chunk: int = 500
    spectrum_points: int = 1200
    settle_tol: float = 0.01
    f_max_hz: float | None = None  # spectrum shown up to; None: from the excitation frequencies


class StopRun(Exception):
    """Thrown into :func:`live_run` (``generator.throw``) to end a run early: it yields its RunDone with what
    was computed so far (``stopped=True``), so a stopped run can still be looked at and exported."""


@dataclass
class RunStarted:
    dt_s: float
    f_vc_hz: float
    f_rot_hz: float
    f_base_hz: float | None  # None without base excitation
    n_steps: int
    run_s: float
    static_x_m: float  # the drawn quantity at static equilibrium: orbits are drawn about it
    static_y_m: float
    node: int = 0
    relative_to_housing: bool = True
    steady_from_s: float = 0.0  # orbit, spectrum and result use t >= this


@dataclass
class RunChunk:
    t: np.ndarray
    x: np.ndarray  # the node's displacement (relative to its housing when asked) [m]
    y: np.ndarray
    progress: float  # 0..1
    sim_t: float


@dataclass
class RunSpectrum:
    f_hz: np.ndarray
    a_x_m: np.ndarray
    a_y_m: np.ndarray
    table: list
    resolution_hz: float
    pp_x_m: float
    pp_y_m: float
    window_s: float = 0.0  # the steady record the spectrum is taken over [s]
    poincare_x_m: np.ndarray = None  # the state sampled once per period of poincare_hz (steady part)
    poincare_y_m: np.ndarray = None
    poincare_hz: float = 0.0


@dataclass
class RunModes:
    summary: dict  # ModalSummary.to_dict(12)


@dataclass
class RunDone:
    result: object  # SimulationResult of the steady record (t >= steady_from_s)
    steady: object  # SteadyState
    wall_s: float
    stopped: bool = False  # ended early by StopRun
    progress: float = 1.0


def housing_names(node: int, params) -> list[str]:
    """The DOFs a node is measured against: at a bearing's node its outer ring (the clearance is between them, so
    the orbit can be read against the clearance circle; without an outer ring, its support), elsewhere every
    support (their mean). None of them (a model without supports): the node is drawn absolute."""
    from .model.resolve import PAPER, resolve_model

    if params.model == PAPER:
        if node == 0:
            return ["outer_ring_left.x", "outer_ring_left.y"]
        if node == params.n_elements:
            return ["outer_ring_right.x", "outer_ring_right.y"]
        return ["support_left.x", "support_left.y", "support_right.x", "support_right.y"]
    stations = resolve_model(params.model).bearings
    here = next((b for b in stations if b.node == node), None)
    if here is not None and here.outer_ring_mass_kg is not None:
        return [f"outer_ring_{here.key}.x", f"outer_ring_{here.key}.y"]
    if here is not None and here.support is not None:
        return [f"support_{here.key}.x", f"support_{here.key}.y"]
    return [f"support_{b.key}.{c}" for b in stations if b.support is not None for c in "xy"]


def housing_text(node: int, params) -> str:
    """What :func:`housing_names` measures the node against, in words ("" where it is drawn absolute)."""
    names = housing_names(node, params)
    if not names:
        return ""
    if names[0].startswith("outer_ring_"):
        return "its outer ring"
    supports = len(names) // 2
    if supports == 1:
        return "its support" if _bearing_at(node, params) else "the support"
    return f"the {supports} supports' mean"


def _bearing_at(node: int, params) -> bool:
    from .model.resolve import bearing_nodes

    return node in bearing_nodes(params.values())


def _drawn(values: np.ndarray, relative: bool) -> np.ndarray:
    """(samples, 2): columns 0-1 are the node, the rest its housing's supports (x, y pairs): node - mean."""
    if not relative:
        return values[:, :2]
    supports = values[:, 2:]
    hx = supports[:, 0::2].mean(axis=1)
    hy = supports[:, 1::2].mean(axis=1)
    return np.column_stack([values[:, 0] - hx, values[:, 1] - hy])


def live_run(
    params: RotorParams, options: RunOptions | None = None, node: int | None = None
) -> Iterator[RunStarted | RunChunk | RunSpectrum | RunModes | RunDone]:
    """Yield RunStarted, then RunChunk / RunSpectrum / RunModes as they come, then RunDone."""
    from .modal import modal_summary
    from .simulate import Simulation

    o = options or RunOptions()
    node = next((n for n in (node, o.node) if n is not None), params.middle_node)
    housing = housing_names(node, params)
    names = [f"shaft[{node}].x", f"shaft[{node}].y"] + housing
    sim = Simulation(params, record=names, node=node)
    total = int(round(o.run_s / sim.dt))
    window_n = max(16, int(round(o.window_s / sim.dt)))
    transient = min(0.5, o.run_s / 3) if o.transient_s is None else o.transient_s
    rel = o.relative_to_housing and bool(housing)  # no housing to be relative to: absolute
    static_xy = _drawn(sim.static.displacement[sim.rec_idx][None, :], rel)[0]
    f_base = params.base_frequency_hz if params.base_amplitude_m > 0 else None
    f_poincare = f_base or params.f_rot_hz
    yield RunStarted(
        sim.dt,
        params.f_vc_hz,
        params.f_rot_hz,
        f_base,
        total,
        o.run_s,
        float(static_xy[0]),
        float(static_xy[1]),
        node,
        rel,
        transient,
    )
    steady_t: list = []
    steady_v: list = []  # raw recorded values (node and supports), t >= transient
    steps = max(50, int(o.first_chunk_s / sim.dt))
    last_spec, spec_cost = 0.0, 0.0
    modes_sent = False
    stopped = False
    f_max = o.f_max_hz or max(3.2 * params.f_vc_hz, 2.5 * params.base_frequency_hz, 300.0)
    try:
        while sim.step < total and sim.status == Status.OK:
            t0 = time.perf_counter()
            c = sim.advance(min(steps, total - sim.step))
            wall = time.perf_counter() - t0
            if len(c.t):
                xy = _drawn(c.values, rel)
                td, xd, yd = every_kth(o.max_points_per_chunk, c.t, xy[:, 0], xy[:, 1])
                yield RunChunk(td, xd, yd, sim.step / total, sim.t)
                keep = c.t >= transient
                if keep.any():
                    steady_t.append(c.t[keep])
                    steady_v.append(c.values[keep])
            steps = int(np.clip(o.chunk_wall_s / max(wall / max(c.steps, 1), 1e-7), 200, 200000))
            if not modes_sent:
                yield RunModes(modal_summary(params, sim.system, sim.static).to_dict(12))
                modes_sent = True
            now = time.perf_counter()
            if steady_t and (now - last_spec > max(o.spectrum_every_s, 3 * spec_cost) or sim.step >= total):
                last_spec = now
                spectrum = _spectrum_event(steady_t, steady_v, rel, params, f_max, o.spectrum_points, f_poincare)
                spec_cost = time.perf_counter() - now
                if spectrum is not None:
                    yield spectrum
    except StopRun:
        stopped = True
    t_all = np.concatenate(steady_t) if steady_t else np.zeros(0)
    v_all = np.vstack(steady_v) if steady_v else np.zeros((0, len(names)))
    settled, change = False, float("inf")
    if len(t_all) >= 2 * window_n and sim.status == Status.OK and not stopped:
        change = window_change(v_all[-2 * window_n : -window_n], v_all[-window_n:], sim.settle_floor_m)
        settled = change <= o.settle_tol
    result = sim.result_from(t_all, v_all, settled, change, transient)
    yield RunDone(result, steady_state(result), sim.wall_s, stopped, sim.step / max(total, 1))


def _spectrum_event(steady_t, steady_v, rel, params, f_max, points, f_poincare) -> RunSpectrum | None:
    """Spectrum and tones over the whole steady record so far (resolution 1 / its length), and its Poincare
    samples."""
    t = np.concatenate(steady_t)
    xy = _drawn(np.vstack(steady_v), rel)
    spec = window_spectrum(t, xy[:, 0], xy[:, 1])
    if spec is None:
        return None
    _, _, table = tone_table(spec, params.values(), params.f_rot_hz, params.f_vc_hz, 16)
    f, ax = peak_preserving(spec.f_hz, spec.a_x_m, f_max, points)
    _, ay = peak_preserving(spec.f_hz, spec.a_y_m, f_max, points)
    px, py = poincare_samples(t, xy[:, 0], xy[:, 1], f_poincare)
    return RunSpectrum(
        f,
        ax,
        ay,
        table,
        spec.resolution_hz,
        float(np.ptp(xy[:, 0])),
        float(np.ptp(xy[:, 1])),
        float(t[-1] - t[0]),
        px,
        py,
        f_poincare,
    )
