"""Foundation environment: one run in a described foundation motion (``rotor_core.environment``: random from a
PSD table, tones, a shock or a recorded acceleration), its progress in hundredths, its measured quantities as the
result's meta and one row per bearing."""

from __future__ import annotations

import math
import time
from collections.abc import Iterator
from dataclasses import dataclass, field

from ..live import StopRun
from ..params import RotorParams, assumptions
from .engine import Context, StudyKind, finish, register
from .events import StudyPoint, StudyStarted
from .spec import Spec, check_window


def without_sine(p: RotorParams) -> RotorParams:
    """``p`` with its base sine off (an environment's motion replaces it)."""
    return p if p.base_amplitude_m == 0 else RotorParams(**dict(p.values(), base_amplitude_m=0.0))


@dataclass
class EnvironmentSpec(Spec):
    """No range (``start``, ``stop``, ``n`` are unused: one run); ``duration_s`` is the analysed record,
    ``max_discard_s`` the lead-in from rest before it, ``motion`` the foundation's motion
    (:func:`rotor_core.environment.motion_from_spec`)."""

    start: float = 0.0
    stop: float = 0.0
    n: int = 1
    duration_s: float = 2.0  # the analysed record [s]
    max_discard_s: float = 0.5  # the lead-in from rest [s]
    node: int | None = None  # shaft node recorded (None: midspan)
    motion: dict = field(default_factory=dict)

    def check_kind(self, p: RotorParams) -> None:
        check_window("record", self.duration_s, 60.0)
        self.motion_of(p)

    def values(self) -> list[float]:
        return []

    def motion_of(self, p: RotorParams):
        """(BaseMotion, PsdTable or None); ValueError (one line) if it cannot be made."""
        from ..base_motion import MotionError
        from ..environment import motion_from_spec

        try:
            return motion_from_spec(dict(self.motion), without_sine(p), self.duration_s, self.max_discard_s)
        except MotionError as e:
            raise ValueError(str(e)) from None

    def estimated_steps(self, p: RotorParams) -> int:
        from ..base_motion import time_step_for

        motion, _ = self.motion_of(p)
        dt = motion.sampled.dt_s if motion.sampled is not None else time_step_for(without_sine(p), motion)
        return int(math.ceil((self.duration_s + self.max_discard_s) / dt))


class Environment(StudyKind):
    name = "environment"
    title = "foundation environment"
    spec = EnvironmentSpec

    def run(self, p: RotorParams, spec: EnvironmentSpec, ctx: Context) -> Iterator:
        from ..assembly import build_system
        from ..environment import collect, environment_rows, environment_steps, record_names, summarise
        from ..simulate import Simulation

        t0 = time.perf_counter()
        motion, table = spec.motion_of(p)
        p = without_sine(p)  # the environment's motion replaces the base sine
        system = build_system(p)
        node = p.middle_node if spec.node is None else spec.node
        sim = Simulation(p, record=record_names(system, node), node=node, system=system, base_motion=motion)
        yield StudyStarted(
            self.name,
            100,
            f"{motion.kind} foundation motion, {spec.max_discard_s:g} s of lead-in and a {spec.duration_s:g} s "
            f"record at {p.speed_rpm:g} rpm, {sim.dt * 1e6:.3g} us steps",
            assumptions(p),
            dict(motion=motion.to_dict()),
        )
        chunks: list = []
        stopped = False
        done = 0
        try:
            for fraction in environment_steps(sim, spec.duration_s, spec.max_discard_s, chunks):
                now = int(100 * min(fraction, 1.0))
                if now > done:
                    done = now
                    yield StudyPoint(self.name, done, 100, [])
        except StopRun:
            stopped = True
        if stopped:
            meta = dict(motion=motion.to_dict(), stopped_at_s=sim.t)
            rows: list = []
        else:
            meta = summarise(collect(sim, chunks, spec.max_discard_s), sim, table)
            rows = environment_rows(meta)
        yield finish(spec, p, rows, meta, stopped, t0)

    def table(self, result: dict) -> tuple[list[str], list[list]]:
        from ..environment import ROW_COLUMNS

        return list(ROW_COLUMNS), [[r.get(c) for c in ROW_COLUMNS] for r in result["rows"]]

    def summary(self, result: dict) -> str:
        from ..environment import motion_text, summary_text

        meta = result["meta"]
        said = summary_text(meta) if not result["stopped"] else f"stopped at t = {meta['stopped_at_s']:.3f} s"
        motion = motion_text(meta["motion"] if result["stopped"] else meta["base_motion"])
        return "\n\n".join([f"foundation motion: {motion}", *said.splitlines()])  # one paragraph a line

    def figures(self, result: dict) -> list:
        if result["stopped"]:
            return []
        from ..report.environment_figures import environment_blocks

        return environment_blocks(result["meta"])


register(Environment())
