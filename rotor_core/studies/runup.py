"""Run-up: a speed ramp with frames of the amplitude envelope and a short-window spectrum against speed (the
cascade), with the Campbell crossings of 1X and the VC line (B_N x speed) over the same range."""

from __future__ import annotations

import math
import time
from collections.abc import Iterator
from dataclasses import dataclass, field

import numpy as np

from ..analysis import amplitude_spectrum, peak_preserving, runup_envelope
from ..live import StopRun
from ..model.resolve import vc_ratio
from ..params import RotorParams, assumptions
from .engine import Context, StudyKind, finish, register
from .events import StudyPoint, StudyStarted
from .spec import Spec, check_window, motion_said, step_ratio, study_motion

#: speeds of the Campbell diagram whose crossings mark the run-up
CAMPBELL_SPEEDS = 41
#: the fewest recorded samples a frame's spectrum is taken from (analysis.amplitude_spectrum's own minimum)
MIN_SPECTRUM_SAMPLES = 8


@dataclass
class RunupSpec(Spec):
    """``start``..``stop``: speed [rpm]; ``n``: the number of frames streamed."""

    accel_rad_s2: float = 200.0  # angular acceleration [rad/s^2]
    unbalance_kgm: float = 1e-5  # unbalance [kg m] (the paper's run-ups: 10 g mm)
    with_base_excitation: bool = False  # keep the base excitation (the paper's run-ups have none)
    n_modes: int = 8  # modes of the Campbell diagram whose crossings are marked
    window_s: float = 0.05  # the amplitude envelope's window [s]
    # a frame's simulated length [s] (None: the run-up in n frames). The ramp refactors its linear part frame by
    # frame, so the frames' length moves the numbers by about 1e-7 (the CLI's are 1 s, as run_up's chunks)
    frame_s: float | None = None
    # a foundation motion during the ramp (any kind rotor_core.environment's motion_from_spec takes: tones,
    # random, a shock at t = 0, a record as long as the run-up; {}: none), on top of the base sine if kept
    motion: dict = field(default_factory=dict)

    def check_kind(self, p: RotorParams) -> None:
        if self.start < 0:
            raise ValueError(f"from: speed must be >= 0 rpm, got {self.start:g}")
        if self.stop <= self.start:
            raise ValueError(f"to: the run-up must end above its start ({self.start:g} rpm), got {self.stop:g}")
        if not 0 < self.accel_rad_s2 <= 1e5:
            raise ValueError(f"acceleration: {self.accel_rad_s2:g} rad/s^2 is outside the allowed range (0, 1e5]")
        if not (math.isfinite(self.unbalance_kgm) and 0 <= self.unbalance_kgm <= 1.0):
            raise ValueError(f"unbalance: {self.unbalance_kgm:g} kg m is outside the allowed range [0, 1]")
        check_window("envelope window", self.window_s, 10.0)
        if self.frame_s is not None:
            check_window("frame", self.frame_s, 100.0)
        self.motion_at(p)

    def motion_at(self, p: RotorParams):
        """The foundation motion of the ramp of ``p`` (None: none); ValueError (one line)."""
        return study_motion(self.motion, self.ramped(p), self.duration_s(), "run-up", steady=False)

    def values(self) -> list[float]:
        return [self.start, self.stop]

    def params_at(self, p: RotorParams, v: float) -> RotorParams:
        return self.ramped(p)

    def ramped(self, p: RotorParams) -> RotorParams:
        """``p`` ramped from ``start`` to ``stop`` rpm, with this spec's unbalance (and no base excitation
        unless ``with_base_excitation``)."""
        ramp = dict(
            speed_rpm=self.start,
            final_speed_rpm=self.stop,
            angular_accel_rad_s2=self.accel_rad_s2,
            unbalance_kgm=self.unbalance_kgm,
        )
        if not self.with_base_excitation:
            ramp["base_amplitude_m"] = 0.0
        try:
            return RotorParams(**dict(p.values(), **ramp))
        except ValueError as e:
            raise ValueError(f"run-up: {e}") from None

    def duration_s(self) -> float:
        return (self.stop - self.start) * 2 * math.pi / 60 / self.accel_rad_s2

    def estimated_steps(self, p: RotorParams) -> int:
        q = self.ramped(p)
        return math.ceil(step_ratio(q, self.motion_at(p)) * q.estimated_steps(self.duration_s()))


class Runup(StudyKind):
    name = "runup"
    title = "run-up"
    spec = RunupSpec

    def run(self, p: RotorParams, spec: RunupSpec, ctx: Context) -> Iterator:
        from ..assembly import build_system
        from ..modal import campbell_analysis, linearise
        from ..simulate import RunUpRecord

        t0 = time.perf_counter()
        q = spec.ramped(p)
        duration = spec.duration_s()
        system = build_system(q)
        speeds = np.linspace(spec.start, spec.stop, CAMPBELL_SPEEDS)
        camp = campbell_analysis(q, speeds, spec.n_modes, system, linearise(system))
        motion = spec.motion_at(p)
        # the cascade reaches past the VC line at the top speed, and past the foundation motion's top frequency
        f_max = 1.25 * max(q.b_n_used * spec.stop / 60, motion.top_frequency_hz if motion is not None else 0.0)
        crossings = [dict(c, line="1X") for c in camp.crossings_1x]
        crossings += [dict(c, line="VC") for c in camp.crossings_vc]
        frames = int(spec.n) if spec.frame_s is None else max(1, math.ceil(duration / spec.frame_s - 1e-9))
        excitation = (
            f"A = {q.base_amplitude_m * 1e3:g} mm at {q.base_frequency_hz:g} Hz"
            if q.base_amplitude_m > 0
            else ("" if motion is not None else "fixed foundation")
        )
        if motion is not None:
            said = motion_said(motion)[2:]  # "foundation motion on top: ..."
            excitation = f"{excitation}, {said}" if excitation else said.replace(" on top", "")
        excitation += ")"
        yield StudyStarted(
            self.name,
            frames,
            f"run-up {spec.start:g} to {spec.stop:g} rpm at {spec.accel_rad_s2:g} rad/s^2 ({duration:.3g} s "
            f"simulated, unbalance {q.unbalance_kgm:g} kg m, " + excitation,
            assumptions(q),
            dict(
                b_n=vc_ratio(q),
                f_max_hz=f_max,
                crossings=crossings,
                duration_s=duration,
                **({"motion": motion.to_dict()} if motion else {}),
            ),
        )
        rec = RunUpRecord(q, base_motion=motion)
        frame_s = duration / frames if spec.frame_s is None else spec.frame_s
        spec_s = min(max(frame_s, 0.1), duration)  # the cascade's window: at least 0.1 s (10 Hz resolution)
        rows = []
        stopped = False
        try:
            for c in rec.chunks(duration, chunk_s=frame_s):
                if len(c.t) < 2:  # a last sliver of a step or two: nothing to draw
                    continue
                t_all = np.concatenate(rec.ts)
                tail = t_all >= t_all[-1] - spec_s
                y_all = np.concatenate(rec.ys)
                if np.count_nonzero(tail) >= MIN_SPECTRUM_SAMPLES:
                    f, a = amplitude_spectrum(t_all[tail], y_all[tail] - np.mean(y_all[tail]))
                    f, a = peak_preserving(f, a, f_max, 200)
                else:  # a frame too early for a spectrum (short run-ups cut in many frames): none drawn
                    f, a = np.zeros(0), np.zeros(0)
                rpm = rec.sim.system.speed.rpm(c.t)
                s_env, a_env = runup_envelope(c.t, rec.ys[-1], rpm, spec.window_s)  # as recorded (relative)
                row = dict(
                    speed_rpm=float(np.mean(rpm)),
                    t_s=float(c.t[-1]),
                    env_speed_rpm=s_env.tolist(),
                    env_amp_y_m=a_env.tolist(),
                    spec_f_hz=f.tolist(),
                    spec_a_m=a.tolist(),
                    spectrum_window_s=spec_s,
                    frame_rpm=(spec.stop - spec.start) * frame_s / duration,
                )
                rows.append(row)
                yield StudyPoint(self.name, len(rows), frames, [row])
        except StopRun:
            stopped = True
        res = rec.result(spec.window_s)
        # the run-up's own figures (RunUp.to_dict: status, divergence, peaks, steps, window), its simulation's
        # wall time apart from the study's
        ramp = {k: v for k, v in res.to_dict().items() if k != "wall_s"}
        meta = dict(
            b_n=q.b_n_used,
            f_max_hz=f_max,
            crossings=crossings,
            duration_s=duration,
            envelope=dict(speed_rpm=res.speed_rpm.tolist(), amp_x_m=res.amp_x_m.tolist(), amp_y_m=res.amp_y_m.tolist()),
            simulation_wall_s=res.wall_s,
            **({"motion": motion.to_dict()} if motion else {}),
            **ramp,
        )
        yield finish(spec, q, rows, meta, stopped, t0)

    def table(self, result: dict) -> tuple[list[str], list[list]]:
        """The whole run-up's envelope, one row per speed."""
        env = result["meta"].get("envelope", {})
        cols = ["speed_rpm", "amp_x_m", "amp_y_m"]
        return cols, [list(v) for v in zip(env.get("speed_rpm", []), env.get("amp_x_m", []), env.get("amp_y_m", []))]

    def summary(self, result: dict) -> str:
        meta = result["meta"]
        peaks = meta.get("peaks", [])
        measured = "" if meta.get("relative_to", "fixed ground") == "fixed ground" else f" (from {meta['relative_to']})"
        text = f"envelope peaks{measured}: " + (
            ", ".join(f"{pk['amplitude_m'] * 1e6:.3g} um at {pk['speed_rpm']:.0f} rpm" for pk in peaks[:4]) or "none"
        )
        if meta.get("diverged"):
            text += f"; diverged at {meta['divergence_speed_rpm']:.0f} rpm"
        return text

    def figures(self, result: dict) -> list:
        from ..report import study_figures as sf
        from ..report.figures import source

        meta, spec = result["meta"], result["spec"]
        env = meta.get("envelope", {})
        return list(
            sf.runup_plots(
                source(**sf.envelope_columns(env.get("speed_rpm", []), env.get("amp_y_m", []))),
                source(**sf.cascade_columns(result["rows"])),
                source(**sf.order_line_columns(spec["start"], spec["stop"], meta["b_n"])),
                source(**sf.crossing_columns(meta["crossings"])),
                meta["f_max_hz"],
            )
        )


register(Runup())
