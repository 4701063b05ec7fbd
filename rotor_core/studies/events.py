"""What a running study yields, in order: :class:`StudyStarted`, then :class:`StudyPoint` (and, for the frequency
response, :class:`StudyCurve`) as results come, :class:`StudyTick` while cases run elsewhere, and last
:class:`StudyDone` with the whole study as one JSON-able dict. Every kind's rows use one vocabulary: SI names with
their unit (``pp_y_m``, ``speed_rpm``, ``growth_rate_1_s``), ``status`` "ok" or the reason a case has no steady
state, ``error`` its text."""

from __future__ import annotations

from dataclasses import dataclass, field


@dataclass
class StudyStarted:
    kind: str
    total: int  # points expected (cases, frames or speeds)
    text: str  # what is run, in words
    assumptions: dict
    meta: dict = field(default_factory=dict)


@dataclass
class StudyPoint:
    kind: str
    done: int
    total: int
    rows: list  # the new points (dicts)
    so_far: dict = field(default_factory=dict)  # what the study has found beside its rows (frc: its jumps)


@dataclass
class StudyCurve:
    """Part of the frequency response's harmonic-balance curve (rows in order of the swept value)."""

    kind: str
    rows: list  # {value, pp_x_m, pp_y_m, amplitude_ratio, transmissibility, stable, growth_rate_1_s, converged}
    done: bool  # the curve is complete
    jumps: list  # values where the natural continuation jumped (a fold between two points)
    text: str


@dataclass
class StudyTick:
    """Nothing new: cases are still running elsewhere (lets the caller look for a cancel)."""

    done: int
    total: int


@dataclass
class StudyDone:
    kind: str
    result: dict  # the whole study (JSON-able): kind, spec, rows, meta, assumptions, stopped, wall_s
    stopped: bool
    wall_s: float
