"""One summary of a run's steady window, used by every consumer (CLI, sweeps, studies, reports, dashboard).

:func:`steady_state` turns a :class:`~rotor_core.results.SimulationResult` into a :class:`SteadyState`:
peak-to-peak and spectral peaks at the node, the combination-tone table, the base-frequency line, and the
run's verdicts (settled, diverged). A diverged run has no steady state: its amplitudes are ``None`` and it has
no peaks or tones (the growth is not a response to summarise).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from ..results import SimulationResult

from ..model.resolve import bearing_nodes, ring_label
from ..params import assumptions
from .combination import combination_table
from .growth import dominant_frequency, growth_fit
from .measures import node_measures
from .spectrum import amplitude_spectrum, spectral_peaks

#: keys of a combination-table row in JSON output
TABLE_KEYS = ("freq_hz", "amplitude_m", "direction", "relation", "m", "n", "k")


@dataclass
class Spectrum:
    """Amplitude spectra of a window (Hann, amplitude of a sinusoid; see :mod:`.spectrum`)."""

    f_hz: np.ndarray
    a_x_m: np.ndarray
    a_y_m: np.ndarray

    @property
    def resolution_hz(self) -> float:
        return float(self.f_hz[1] - self.f_hz[0]) if len(self.f_hz) > 1 else math.nan

    def line(self, axis: str, freq_hz: float) -> float:
        """The amplitude at the bin nearest freq_hz [m]."""
        a = self.a_x_m if axis == "x" else self.a_y_m
        return float(a[np.argmin(np.abs(self.f_hz - freq_hz))])


@dataclass
class SteadyState:
    """The steady response of one run at one node, with the facts needed to read it."""

    f_rot_hz: float
    f_vc_hz: float
    b_n: float
    b_n_geometric: float
    node: int
    pp_x_m: float | None
    pp_y_m: float | None
    peaks_x: list  # [{freq_hz, amplitude_m}], by frequency
    peaks_y: list
    combination_table: list  # [{freq_hz, amplitude_m, direction, relation, m, n, k, order}]
    base_line_x_m: float | None  # amplitude of the f_base line (None without base excitation)
    base_line_y_m: float | None
    settled: bool
    settle_change: float | None
    diverged: bool
    diverged_at_s: float | None
    divergence_reason: str | None
    discard_s: float
    window_s: float
    n_steps: int
    dt_s: float
    solver_wall_s: float
    ring_model: str
    bearings: list = field(default_factory=list)  # [{node, pp_x_m, pp_y_m, peaks_x, peaks_y}] where recorded
    growth_rate_1_s: float | None = None  # a diverged run: exponential growth of its envelope (median of signals)
    growth_frequency_hz: float | None = None  # ... and the frequency that grows
    growth_phase: dict | None = None  # ... the exponential phase that rate was fitted on (analysis.growth.GrowthFit)
    assumptions: dict = field(default_factory=dict)  # params.assumptions: ring, Rayleigh, imperfection, B_N, bound
    imperfection_m: float | None = None  # the deliberate initial offset the run started from [m]
    # the node's measures in the one vocabulary of every run (analysis.measures; pp_x_m and pp_y_m among them)
    measures: dict = field(default_factory=dict)
    spectrum: Spectrum | None = field(default=None, repr=False)

    @property
    def status(self) -> str:
        return "diverged" if self.diverged else "ok"

    def to_dict(self) -> dict:
        """The JSON form (``simulate --json``): every field but the spectrum arrays."""
        out = asdict(self)
        out.pop("spectrum")
        out.update(out.pop("measures"))
        out["combination_table"] = [{k: row[k] for k in TABLE_KEYS} for row in self.combination_table]
        return out


def window_spectrum(t: np.ndarray, x: np.ndarray, y: np.ndarray) -> Spectrum | None:
    """Spectra of a finite window of at least 8 samples, else None."""
    if len(t) < 8 or not (np.all(np.isfinite(x)) and np.all(np.isfinite(y))):
        return None
    f, ax = amplitude_spectrum(t, x)
    _, ay = amplitude_spectrum(t, y)
    return Spectrum(f, ax, ay)


def tone_table(
    spec: Spectrum, params: dict, f_rot_hz: float, f_vc_hz: float, n_peaks: int, rel_height: float = 0.01
) -> tuple[list, list, list]:
    """(peaks_x, peaks_y, combination table) of a spectrum: peaks labelled with the simplest
    |m f_base + n f_vc + k f_rot| within the resolution (at least 0.5 Hz); f_rot only with unbalance on."""
    peaks = {
        axis: spectral_peaks(spec.f_hz, a, rel_height=rel_height, max_peaks=n_peaks)
        for axis, a in (("x", spec.a_x_m), ("y", spec.a_y_m))
    }
    f_base = params["base_frequency_hz"] if params["base_amplitude_m"] > 0 else 0.0
    f_rot = f_rot_hz if params["unbalance_kgm"] > 0 else None
    table = combination_table(peaks, f_base, f_vc_hz, f_rot, max(spec.resolution_hz, 0.5))
    as_m = {axis: [dict(freq_hz=pk["freq_hz"], amplitude_m=pk["amplitude"]) for pk in peaks[axis]] for axis in peaks}
    return as_m["x"], as_m["y"], table


def node_response(result: SimulationResult, node: int, n_peaks: int = 12) -> dict:
    """Peak-to-peak and spectral peaks of X and Y at one shaft node (None and [] for a diverged run)."""
    x, y = result.orbit(node)
    ok = not result.diverged and len(x) > 1
    spec = window_spectrum(result.t, x, y) if ok else None
    peaks = {}
    for axis, a in (("x", spec.a_x_m if spec else None), ("y", spec.a_y_m if spec else None)):
        found = spectral_peaks(spec.f_hz, a, max_peaks=n_peaks) if spec else []
        peaks[axis] = [dict(freq_hz=pk["freq_hz"], amplitude_m=pk["amplitude"]) for pk in found]
    return dict(
        node=node,
        pp_x_m=float(np.ptp(x)) if ok else None,
        pp_y_m=float(np.ptp(y)) if ok else None,
        peaks_x=peaks["x"],
        peaks_y=peaks["y"],
    )


def steady_state(result: SimulationResult, n_peaks: int = 12, node: int | None = None) -> SteadyState:
    """Summarise ``result`` (a :class:`~rotor_core.results.SimulationResult`) at ``node`` (default its own),
    and at the bearing nodes (the shaft's end nodes) when the run recorded them."""
    x, y = result.orbit(node)
    p = result.params
    ok = not result.diverged and len(x) > 1
    spec = window_spectrum(result.t, x, y) if ok else None
    peaks_x, peaks_y, table = tone_table(spec, p, result.f_rot_hz, result.f_vc_hz, n_peaks) if spec else ([], [], [])
    has_base = p["base_amplitude_m"] > 0 and spec is not None
    window = float(result.t[-1] - result.t[0]) if len(result.t) > 1 else 0.0
    j = result.node if node is None else node
    measures = node_measures(
        np.column_stack([x, y]) if ok else np.zeros((0, 2)),
        result.base_displacement,
        _static_xy(result, j),
    )
    return SteadyState(
        f_rot_hz=result.f_rot_hz,
        f_vc_hz=result.f_vc_hz,
        b_n=result.b_n,
        b_n_geometric=result.b_n_geometric,
        node=j,
        pp_x_m=measures["pp_x_m"],
        pp_y_m=measures["pp_y_m"],
        peaks_x=peaks_x,
        peaks_y=peaks_y,
        combination_table=table,
        base_line_x_m=spec.line("x", p["base_frequency_hz"]) if has_base else None,
        base_line_y_m=spec.line("y", p["base_frequency_hz"]) if has_base else None,
        settled=bool(result.settled),
        settle_change=float(result.settle_change) if np.isfinite(result.settle_change) else None,
        diverged=bool(result.diverged),
        diverged_at_s=result.diverged_at_s,
        divergence_reason=result.divergence_reason,
        discard_s=float(result.discard_s),
        window_s=window,
        n_steps=int(result.n_steps),
        dt_s=float(result.dt_s),
        solver_wall_s=float(result.solver_wall_s),
        ring_model=ring_label(p),
        spectrum=spec,
        bearings=[
            node_response(result, j, n_peaks)
            for j in bearing_nodes(p)
            if f"shaft[{j}].x" in result.dof_names and f"shaft[{j}].y" in result.dof_names
        ],
        assumptions=assumptions(p),
        imperfection_m=p.get("imperfection_m"),
        measures=measures,
        **_growth(result),
    )


def _static_xy(result: SimulationResult, node: int) -> tuple[float, float]:
    """The node's static (x, y) [m] from the run's static displacement (0, 0 where it was not kept)."""
    names, static = result.all_dof_names, result.static_displacement
    if static is None or f"shaft[{node}].x" not in names:
        return (0.0, 0.0)
    return tuple(float(static[names.index(f"shaft[{node}].{c}")]) for c in "xy")


def _growth(result: SimulationResult) -> dict:
    """Growth rate and frequency of a diverged run's recorded signals: the exponential phase of the signal whose
    rate is the median of those that grew (its span and saturation level as ``growth_phase``),
    and the median frequency."""
    if not result.diverged or len(result.t) < 128:
        return {}
    cols = range(result.values.shape[1])
    fits = [f for k in cols if (f := growth_fit(result.t, result.values[:, k])) is not None]
    freqs = [f for k in cols if (f := dominant_frequency(result.t, result.values[:, k]))]
    median = sorted(fits, key=lambda f: f.rate_1_s)[(len(fits) - 1) // 2] if fits else None
    return dict(
        growth_rate_1_s=median.rate_1_s if median else None,
        growth_frequency_hz=float(np.median(freqs)) if freqs else None,
        growth_phase=median.to_dict() if median else None,
    )


def result_combination_table(result: SimulationResult, rel_height: float = 0.01, max_peaks: int = 16) -> list[dict]:
    """Combination table of a result's window at its node (also for an unfinished or diverging window: the
    dashboard labels what it has)."""
    x, y = result.orbit()
    spec = window_spectrum(result.t, x, y)
    if spec is None:
        return []
    return tone_table(spec, result.params, result.f_rot_hz, result.f_vc_hz, max_peaks, rel_height)[2]
