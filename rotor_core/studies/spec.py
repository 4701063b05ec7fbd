"""The part every study's spec shares: a range ``start``..``stop`` with ``n`` values, its checks, and the
parameter set at each value. Each kind subclasses :class:`Spec` with its own fields (a dataclass) and says which
parameter its values set (``swept``) and what else it checks (``check_kind``)."""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, fields
from typing import ClassVar

import numpy as np

from ..params import RotorParams

#: the most cases or speeds one study takes (the dashboard's views stop at 400; the cost of the rest is the
#: caller's estimate to refuse)
MAX_POINTS = 100_000


@dataclass
class Spec:
    """``start``/``stop``/``n``: the swept range in SI units (what the kind's ``swept`` parameter takes), ``n``
    values inclusive. Subclasses add their fields with defaults; ``kind`` is the registry's name for it."""

    kind: ClassVar[str] = ""
    #: the RotorParams field each value sets (None: the values are not parameters, e.g. run-up frames)
    swept: ClassVar[str | None] = None
    start: float
    stop: float
    n: int

    def check(self, p: RotorParams) -> None:
        """Raise ValueError (one line, naming the field) when this study cannot run with ``p``."""
        for f in fields(self):
            v = getattr(self, f.name)
            if f.type in ("float", float) and isinstance(v, (int, float)) and not math.isfinite(v):
                raise ValueError(f"{f.name}: must be a finite number, got {v}")
        if not 1 <= int(self.n) <= MAX_POINTS:
            raise ValueError(f"points: {self.n} is outside the allowed range [1, {MAX_POINTS}]")
        if self.stop < self.start:
            raise ValueError(f"to: must not be below from ({self.start:g}), got {self.stop:g}")
        self.check_kind(p)
        for v in self.values_checked():
            self.params_at(p, v).check()

    def check_kind(self, p: RotorParams) -> None:
        """The kind's own checks (ValueError, one line)."""

    def values(self) -> list[float]:
        return [float(v) for v in np.linspace(self.start, self.stop, int(self.n))]

    def values_checked(self) -> list[float]:
        """The values whose parameter sets are checked before the study runs (all of them unless a kind says)."""
        return self.values()

    def swept_name(self) -> str | None:
        return self.swept

    def params_at(self, p: RotorParams, v: float) -> RotorParams:
        """``p`` with the swept parameter at ``v`` (ValueError naming it when ``v`` is out of its range)."""
        name = self.swept_name()
        try:
            return RotorParams(**dict(p.values(), **{name: float(v)}))
        except ValueError as e:
            raise ValueError(f"{name} = {v:g}: {e}") from None

    def estimated_steps(self, p: RotorParams) -> int:
        """Time steps the study takes at most (0: no time integration)."""
        return 0

    def to_dict(self) -> dict:
        """The spec as the study's result and the dashboard's worker message carry it (with its kind)."""
        return dict(kind=self.kind, **asdict(self))


def check_window(name: str, value_s: float, high_s: float) -> None:
    if not 0 < value_s <= high_s:
        raise ValueError(f"{name}: {value_s:g} s is outside the allowed range (0, {high_s:g}] s")


def study_motion(motion: dict, p: RotorParams, duration_s: float, what: str, steady: bool):
    """The foundation motion a study's ``motion`` field describes, on top of its sine (None: none described);
    ValueError (one line) when it cannot be used (:func:`rotor_core.environment.study_motion`)."""
    if not motion:
        return None
    from ..base_motion import MotionError
    from ..environment import study_motion as made

    try:
        return made(dict(motion), p, duration_s, what, steady)
    except MotionError as e:
        raise ValueError(str(e)) from None


def step_ratio(p: RotorParams, motion) -> float:
    """How many more time steps a run of ``p`` takes in ``motion`` than on its sine alone (>= 1: the motion's
    top frequency or its sampled grid may ask for a finer step)."""
    if motion is None:
        return 1.0
    from ..base_motion import time_step_for

    dt = motion.sampled.dt_s if motion.sampled is not None else time_step_for(p, motion)
    return max(1.0, p.time_step() / dt)


def motion_said(motion) -> str:
    """The motion on top of a study's sine, in words for its start line ("" for none)."""
    if motion is None:
        return ""
    from ..environment import motion_text

    return f"; foundation motion on top: {motion_text(motion.to_dict())}"
