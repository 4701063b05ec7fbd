"""Bifurcation diagram: one steady run per f_base, its Poincare samples (once per base period) and its kind
(:func:`rotor_core.analysis.classify`: periodic with its period, quasi-periodic, chaotic), or diverged with its
growth rate. Each case is :func:`rotor_core.bifurcation.run_poincare_case`."""

from __future__ import annotations

import math
import time
from collections.abc import Iterator
from dataclasses import dataclass, field

import numpy as np

from ..live import StopRun
from ..params import RotorParams, assumptions
from .engine import Context, StudyKind, finish, register
from .events import StudyPoint, StudyStarted, StudyTick
from .spec import Spec, check_window, motion_said, step_ratio, study_motion


@dataclass
class BifurcationSpec(Spec):
    """``start``..``stop``: f_base [Hz], ``n`` runs."""

    swept = "base_frequency_hz"
    duration_s: float = 0.5  # steady window per run [s]
    max_discard_s: float = 4.0  # longest start-up discarded while waiting to settle [s]
    node: int | None = None  # shaft node sampled (None: midspan)
    values_hz: list | None = None  # the f_base values themselves [Hz], in this order (start..stop then unused)
    # a foundation motion on top of the swept sine (tones or random motion, as rotor_core.environment's
    # motion_from_spec takes it; {}: the sine alone); the section still samples the sine's period
    motion: dict = field(default_factory=dict)

    def values(self) -> list[float]:
        return [float(v) for v in self.values_hz] if self.values_hz else super().values()

    def check_kind(self, p: RotorParams) -> None:
        check_window("steady window", self.duration_s, 100.0)
        if min([self.start, *(self.values_hz or [])]) <= 0:
            raise ValueError(f"from: f_base must be > 0 Hz, got {min([self.start, *(self.values_hz or [])]):g}")
        if p.base_amplitude_m <= 0:
            raise ValueError("base excitation amplitude: must be > 0 (the section samples the base period)")
        if self.node is not None and not 0 <= int(self.node) <= p.n_elements:
            raise ValueError(f"node: {self.node} is outside the allowed range [0, {p.n_elements}]")
        self.motion_at(p)

    def motion_at(self, p: RotorParams):
        """The motion on top of the sine, made for ``p`` (None: none); ValueError (one line)."""
        return study_motion(self.motion, p, self.duration_s, "bifurcation", steady=True)

    def estimated_steps(self, p: RotorParams) -> int:
        ratio = step_ratio(p, self.motion_at(p))
        return math.ceil(ratio * p.estimated_steps(self.duration_s + self.max_discard_s)) * len(self.values())


class Bifurcation(StudyKind):
    name = "bifurcation"
    title = "bifurcation diagram"
    spec = BifurcationSpec

    def run(self, p: RotorParams, spec: BifurcationSpec, ctx: Context) -> Iterator:
        from ..analysis import classify
        from ..bifurcation import poincare_payloads, run_poincare_case

        t0 = time.perf_counter()
        values = spec.values()
        payloads = poincare_payloads(p, values, spec.duration_s, spec.node, spec.max_discard_s, spec.motion)
        motion = spec.motion_at(p)
        test = classify(np.zeros(0), np.zeros(0))["test"]
        node = p.middle_node if spec.node is None else int(spec.node)
        yield StudyStarted(
            self.name,
            len(values),
            f"bifurcation diagram over f_base {spec.start:g} to {spec.stop:g} Hz ({len(values)} runs, "
            f"A = {p.base_amplitude_m * 1e3:g} mm, {p.speed_rpm:g} rpm, {spec.duration_s:g} s steady window"
            f"{motion_said(motion)}); {test}",
            assumptions(p),
            dict(test=test, node=node, **({"motion": motion.to_dict()} if motion else {})),
        )
        rows = []
        stopped = False
        cases = ctx.cases(run_poincare_case, payloads)
        try:
            for item in cases:
                if item is None:
                    yield StudyTick(len(rows), len(values))
                    continue
                rows.append(item[1])
                yield StudyPoint(self.name, len(rows), len(values), [item[1]])
        except StopRun:
            stopped = True
        finally:
            cases.close()
        rows.sort(key=lambda r: r["f_base_hz"])
        meta = dict(test=test, node=node, **({"motion": motion.to_dict()} if motion else {}))
        yield finish(spec, p, rows, meta, stopped, t0)

    def table(self, result: dict) -> tuple[list[str], list[list]]:
        """One row per Poincare sample (a run without samples: one row)."""
        cols = ["f_base_hz", "kind", "period", "k_01", "sample", "poincare_x_m", "poincare_y_m"]
        out = []
        for r in result["rows"]:
            xs, ys = r.get("poincare_x_m") or [None], r.get("poincare_y_m") or [None]
            for j, (x, y) in enumerate(zip(xs, ys)):
                out.append([r["f_base_hz"], r["kind"], r.get("period"), r.get("k_01"), j, x, y])
        return cols, out

    def report_table(self, result: dict) -> tuple[list[str], list[list]]:
        """One line per run, not per sample."""
        from ..report.study_figures import kind_text

        return ["f_base_hz", "kind"], [[r["f_base_hz"], kind_text(r)] for r in result["rows"]]

    def summary(self, result: dict) -> str:
        from ..report.study_figures import kind_text

        rows = result["rows"]
        return "; ".join(f"{r['f_base_hz']:.4g} Hz: {kind_text(r)}" for r in rows) if rows else "no points"

    def figures(self, result: dict) -> list:
        import html

        from ..report import study_figures as sf
        from ..report.figures import div, source

        return [
            sf.bifurcation_plot(source(**sf.bifurcation_columns(result["rows"]))),
            div(f"<p>Test: {html.escape(result['meta']['test'])}</p>"),
        ]


register(Bifurcation())
