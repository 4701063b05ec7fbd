"""Critical speeds against the operating band (issue 38 item 1) as a study kind, so the page, ``rotor-core study
criticals``, reports and A/B have it: each forward 1X critical with its amplification factor, separation margin
and the margin API 617 requires (:func:`rotor_core.frequency.unbalance_response.critical_speeds`, the
``criticals`` command's), and the unbalance response engineers read beside it: Bode magnitude and phase and the
polar plot at a station, to the unbalance at the first critical's antinode (or at a stated node)."""

from __future__ import annotations

import math
import time
from collections.abc import Iterator
from dataclasses import dataclass

import numpy as np

from ..params import RotorParams, assumptions
from .engine import Context, StudyKind, finish, register
from .events import StudyPoint, StudyStarted
from .spec import Spec


@dataclass
class CriticalsSpec(Spec):
    """``start``..``stop``: the operating band [rpm]; ``n``: speeds of the Bode sweep up to ``to_rpm``
    (None: 1.5 x the band's top); ``unbalance_kgm`` (None: API 617's 6350 W / N g mm) or ``grade_mm_s`` (ISO
    21940-11's permissible residual for that grade); ``node``: where the unbalance acts and the response is read
    for the Bode and polar plots (None: the first critical's antinode, else midspan). Each critical's AF is read
    at its own mode's antinode, as the ``criticals`` command does."""

    to_rpm: float | None = None
    unbalance_kgm: float | None = None
    grade_mm_s: float | None = None
    node: int | None = None

    def check_kind(self, p: RotorParams) -> None:
        if not 0 < self.start < self.stop <= 60000:
            raise ValueError(f"band: {self.start:g}:{self.stop:g} must satisfy 0 < MIN < MAX <= 60000 rpm")
        top = self.top_rpm()
        if not (math.isfinite(top) and self.stop <= top <= 60000):
            raise ValueError(f"to_rpm: {top:g} must lie between the band's top ({self.stop:g}) and 60000 rpm")
        if not 2 <= int(self.n) <= 2000:
            raise ValueError(f"points: {self.n} is outside the allowed range [2, 2000]")
        if self.unbalance_kgm is not None and not self.unbalance_kgm > 0:
            raise ValueError(f"unbalance: {self.unbalance_kgm:g} kg m; give one above 0 (or none: the standard's)")
        if self.grade_mm_s is not None and not 0 < self.grade_mm_s <= 4000:
            raise ValueError(f"grade: G{self.grade_mm_s:g} is outside (0, 4000] mm/s")
        if self.grade_mm_s is not None and self.unbalance_kgm is not None:
            raise ValueError("grade and unbalance both give the unbalance: give one")
        if self.node is not None and not 0 <= int(self.node) <= p.n_elements:
            raise ValueError(f"node: {self.node} is outside the allowed range [0, {p.n_elements}]")

    def top_rpm(self) -> float:
        return 1.5 * self.stop if self.to_rpm is None else float(self.to_rpm)

    def values_checked(self) -> list[float]:
        return []  # its values are the Bode sweep's speeds, not a parameter of the run


def bode(p: RotorParams, system, speeds_rpm, node: int, amount_kgm: float) -> dict:
    """The unbalance response at ``node`` to ``amount_kgm`` at ``node``: per speed the orbit's semi-major axis
    [m], the x and y amplitudes [m] and phases [deg] (lag of the response behind the unbalance's x force), and x
    as a complex number (the polar plot)."""
    from ..frequency.unbalance_response import unbalance_response

    r = unbalance_response(system, speeds_rpm, node, amount_kgm)
    x, y = r["x"][:, node], r["y"][:, node]
    return dict(
        speed_rpm=[float(v) for v in speeds_rpm],
        node=int(node),
        amount_kgm=float(amount_kgm),
        semi_major_m=r["semi_major_m"][:, node].tolist(),
        amp_x_m=np.abs(x).tolist(),
        amp_y_m=np.abs(y).tolist(),
        phase_x_deg=(-np.degrees(np.unwrap(np.angle(x)))).tolist(),
        phase_y_deg=(-np.degrees(np.unwrap(np.angle(y)))).tolist(),
        x_re_m=x.real.tolist(),
        x_im_m=x.imag.tolist(),
    )


class Criticals(StudyKind):
    name = "criticals"
    title = "Critical speeds against the operating band (API 617 margins, unbalance response)"
    spec = CriticalsSpec

    def run(self, p: RotorParams, spec: CriticalsSpec, ctx: Context) -> Iterator:
        from ..analysis.margins import STANDARD
        from ..assembly import build_system
        from ..frequency.unbalance_response import critical_speeds

        t0 = time.perf_counter()
        band = (float(spec.start), float(spec.stop))
        top = spec.top_rpm()
        yield StudyStarted(
            self.name,
            1,
            f"critical speeds up to {top:g} rpm against the band {band[0]:g}-{band[1]:g} rpm ({STANDARD}), and the "
            f"unbalance response at {int(spec.n)} speeds",
            assumptions(p),
        )
        system = build_system(p)
        out = critical_speeds(p, system, band, top, spec.unbalance_kgm, spec.grade_mm_s)
        rows = out["criticals"]
        node = spec.node if spec.node is not None else (rows[0]["node"] if rows else p.middle_node)
        speeds = np.linspace(top / int(spec.n), top, int(spec.n))  # from above 0: no force, no phase at rest
        response = bode(p, system, speeds, int(node), out["unbalance_kgm"])
        yield StudyPoint(self.name, 1, 1, rows)
        meta = dict(
            standard=STANDARD,
            band_rpm=list(band),
            to_rpm=top,
            unbalance_kgm=out["unbalance_kgm"],
            unbalance_rule=out["unbalance_rule"],
            bode=response,
        )
        yield finish(spec, p, rows, meta, False, t0)

    def table(self, result: dict) -> tuple[list[str], list[list]]:
        cols = ["speed_rpm", "mode_hz", "damping_ratio", "amplification_factor", "af_method"]
        cols += ["separation_margin_pct", "required_margin_pct", "passes", "clearance_passes", "node"]
        return cols, [[r.get(c) for c in cols] for r in result["rows"]]

    def summary(self, result: dict) -> str:
        rows, meta = result["rows"], result["meta"]
        lo, hi = meta["band_rpm"]
        if not rows:
            return (
                f"no critical speed (a forward or planar mode at 1X) up to {meta['to_rpm']:g} rpm (band {lo:g}-{hi:g})"
            )
        failing = [r for r in rows if not r["passes"]]
        parts = [
            f"{r['speed_rpm']:.0f} rpm (AF {r['amplification_factor']:.3g}, margin {r['separation_margin_pct']:.1f} % "
            f"against {r['required_margin_pct']:.1f} % required: {'passes' if r['passes'] else 'FAILS'})"
            if r["amplification_factor"] is not None
            else f"{r['speed_rpm']:.0f} rpm (no AF)"
            for r in rows
        ]
        return (
            f"{len(rows)} critical speeds (forward or planar modes at 1X) up to {meta['to_rpm']:g} rpm against the "
            f"band {lo:g}-{hi:g} rpm, "
            f"{len(failing)} failing {meta['standard']}'s separation margin: "
            + "; ".join(parts)
            + f"; unbalance {meta['unbalance_kgm'] * 1e6:.4g} g mm ({meta['unbalance_rule']})"
        )

    def figures(self, result: dict) -> list:
        from ..report import study_figures as sf
        from ..report.figures import source

        bode_src = source(**sf.bode_columns(result["meta"]))
        crit_src = source(**sf.criticals_columns(result["rows"], result["meta"]))
        return [*sf.bode_plots(bode_src, crit_src, result["meta"]["band_rpm"])]


register(Criticals())
