"""A run streamed as it goes, for a live view: the dashboard's worker only moves these events through a pipe.

:func:`live_run` is a generator: it advances a :class:`~rotor_core.simulate.Simulation` in chunks of about
``chunk_wall_s`` of compute, and yields what a view draws: the start, thinned samples, spectra of the latest
window with their combination tones, the modal summary once, and the end with the finished
:class:`~rotor_core.results.SimulationResult` and its :class:`~rotor_core.analysis.SteadyState`. The caller
cancels by not asking for the next event (closing the generator); nothing runs between events.

The settle rule is the one :meth:`Simulation.run` uses (:func:`~rotor_core.results.window_change` of the last
two windows against ``settle_tol``).
"""

from __future__ import annotations

import time
from collections.abc import Iterator
from dataclasses import dataclass

import numpy as np

from .analysis import every_kth, steady_state, tone_table, window_spectrum
from .analysis.thin import peak_preserving
from .integrate import Status
from .params import RotorParams
from .results import window_change


@dataclass
class RunOptions:
    run_s: float = 1.5  # simulated time [s]
    window_s: float = 0.5  # steady window: settle rule, spectrum, result [s]
    first_chunk_s: float = 0.02  # simulated time of the first chunk, so the first points come at once [s]
    chunk_wall_s: float = 0.1  # compute per later chunk [s]
    spectrum_every_s: float = 0.4  # wall time between spectra [s]
    max_points_per_chunk: int = 500
    spectrum_points: int = 1200
    settle_tol: float = 0.01
    f_max_hz: float | None = None  # spectrum shown up to; None: from the excitation frequencies


@dataclass
class RunStarted:
    dt_s: float
    f_vc_hz: float
    f_rot_hz: float
    f_base_hz: float | None  # None without base excitation
    n_steps: int
    run_s: float
    static_x_m: float  # the node's static equilibrium: orbits are drawn about it
    static_y_m: float


@dataclass
class RunChunk:
    t: np.ndarray
    x: np.ndarray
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


@dataclass
class RunModes:
    summary: dict  # ModalSummary.to_dict(12)


@dataclass
class RunDone:
    result: object  # SimulationResult of the last window
    steady: object  # SteadyState
    wall_s: float


def live_run(
    params: RotorParams, options: RunOptions | None = None, node: int | None = None
) -> Iterator[RunStarted | RunChunk | RunSpectrum | RunModes | RunDone]:
    """Yield RunStarted, then RunChunk / RunSpectrum / RunModes as they come, then RunDone."""
    from .modal import modal_summary
    from .simulate import Simulation

    o = options or RunOptions()
    sim = Simulation(params, node=node)
    total = int(round(o.run_s / sim.dt))
    window_n = max(16, int(round(o.window_s / sim.dt)))
    x0, y0 = sim.x[sim.rec_idx]
    f_base = params.base_frequency_hz if params.base_amplitude_m > 0 else None
    yield RunStarted(sim.dt, params.f_vc_hz, params.f_rot_hz, f_base, total, o.run_s, float(x0), float(y0))
    buf_t, buf_v = np.zeros(0), np.zeros((0, 2))
    steps = max(50, int(o.first_chunk_s / sim.dt))
    last_spec = 0.0
    modes_sent = False
    f_max = o.f_max_hz or max(3.2 * params.f_vc_hz, 2.5 * params.base_frequency_hz, 300.0)
    while sim.step < total and sim.status == Status.OK:
        t0 = time.perf_counter()
        c = sim.advance(min(steps, total - sim.step))
        wall = time.perf_counter() - t0
        if len(c.t):
            td, xd, yd = every_kth(o.max_points_per_chunk, c.t, c.values[:, 0], c.values[:, 1])
            yield RunChunk(td, xd, yd, sim.step / total, sim.t)
            buf_t = np.concatenate([buf_t, c.t])[-2 * window_n :]
            buf_v = np.concatenate([buf_v, c.values])[-2 * window_n :]
        steps = int(np.clip(o.chunk_wall_s / max(wall / max(c.steps, 1), 1e-7), 200, 200000))
        if not modes_sent:
            yield RunModes(modal_summary(params, sim.system, sim.static).to_dict(12))
            modes_sent = True
        now = time.perf_counter()
        if len(buf_t) >= 64 and (now - last_spec > o.spectrum_every_s or sim.step >= total):
            last_spec = now
            tail_t, tail_v = buf_t[-window_n:], buf_v[-window_n:]
            spec = window_spectrum(tail_t, tail_v[:, 0], tail_v[:, 1])
            if spec is not None:
                _, _, table = tone_table(spec, params.values(), params.f_rot_hz, params.f_vc_hz, 16)
                f, ax = peak_preserving(spec.f_hz, spec.a_x_m, f_max, o.spectrum_points)
                _, ay = peak_preserving(spec.f_hz, spec.a_y_m, f_max, o.spectrum_points)
                yield RunSpectrum(
                    f, ax, ay, table, spec.resolution_hz, float(np.ptp(tail_v[:, 0])), float(np.ptp(tail_v[:, 1]))
                )
    n = min(window_n, len(buf_t))
    settled, change = False, float("inf")
    if len(buf_t) >= 2 * window_n and sim.status == Status.OK:
        change = window_change(buf_v[:window_n], buf_v[window_n:], 1e-3 * sim.system.clearance_m)
        settled = change <= o.settle_tol
    result = sim.result_from(buf_t[-n:], buf_v[-n:], settled, change, max(sim.t - o.window_s, 0.0))
    yield RunDone(result, steady_state(result), sim.wall_s)
