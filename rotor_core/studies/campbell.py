"""Campbell diagram: natural frequencies against speed with whirl and damping, the stability about static
equilibrium and with the clearance closed at each speed, and the crossings with 1X and the VC line."""

from __future__ import annotations

import time
from collections.abc import Iterator
from dataclasses import dataclass

import numpy as np

from ..analysis import campbell_crossings
from ..live import StopRun
from ..model.resolve import vc_ratio
from ..params import RotorParams, assumptions
from .engine import Context, StudyKind, finish, register
from .events import StudyPoint, StudyStarted
from .spec import Spec


@dataclass
class CampbellSpec(Spec):
    """``start``..``stop``: speed [rpm], ``n`` speeds."""

    swept = "speed_rpm"
    n_modes: int = 8  # modes kept per speed

    def check_kind(self, p: RotorParams) -> None:
        if self.start < 0:
            raise ValueError(f"from: speed must be >= 0 rpm, got {self.start:g}")
        if not 1 <= int(self.n_modes) <= 100:
            raise ValueError(f"modes: {self.n_modes} is outside the allowed range [1, 100]")


#: what a Campbell row keeps of each mode's shape (its node positions are the study's, in meta)
SHAPE_KEYS = ("index", "freq_hz", "damping_ratio", "whirl", "x_re", "x_im", "y_re", "y_im", "semi_major")
SHAPE_KEYS += ("semi_minor", "strain_energy_share")


def _compact(shape: dict) -> dict:
    return {k: shape[k] for k in SHAPE_KEYS}


def crossings_of(rows: list, b_n: float | None) -> list:
    """Crossings of the rows' mode curves with 1X and the VC line (B_N x speed; none without ball bearings),
    each tagged with its line, its damping ratio there (interpolated between the bracketing speeds) and the
    whirl of the tracked mode line it lies on (``line_whirl``: analysis.mode_tracking, one label per line)."""
    from ..analysis.mode_tracking import track_modes

    if len(rows) < 2:
        return []
    s = np.array([r["speed_rpm"] for r in rows])
    F = np.array([r["frequencies_hz"] for r in rows])
    Z = np.array([r["damping_ratios"] for r in rows])
    whirl = [r["whirl"] for r in rows]
    vc = [] if b_n is None else [dict(c, line="VC") for c in campbell_crossings(s, F, b_n, whirl)]
    out = [dict(c, line="1X") for c in campbell_crossings(s, F, 1.0, whirl)] + vc
    line_of = {pt: line["whirl"] for line in track_modes(rows) for pt in line["points"]}
    for c in out:
        i = int(np.searchsorted(s, c["speed_rpm"]) - 1)  # the bracketing speeds i, i + 1
        i = min(max(i, 0), len(s) - 2)
        w = (c["speed_rpm"] - s[i]) / (s[i + 1] - s[i]) if s[i + 1] != s[i] else 0.0
        c["damping_ratio"] = float((1 - w) * Z[i, c["mode"]] + w * Z[i + 1, c["mode"]])
        c["line_whirl"] = line_of.get((i + 1, c["mode"]), c["whirl"])
    return sorted(out, key=lambda c: c["speed_rpm"])


class Campbell(StudyKind):
    name = "campbell"
    title = "Campbell diagram and stability"
    spec = CampbellSpec

    def run(self, p: RotorParams, spec: CampbellSpec, ctx: Context) -> Iterator:
        from ..analysis.mode_shapes import element_stiffnesses, mode_shape
        from ..assembly import build_system
        from ..modal import closed_clearance_modes, linearise, speed_modes

        t0 = time.perf_counter()
        speeds = spec.values()
        system = build_system(p)
        lin = linearise(system)
        z = system.shaft.node_z_m
        # where the rows' shapes are drawn: the shaft's nodes and the bearing stations along it [m]
        shape_meta = dict(node_z_m=[float(v) for v in z], bearing_z_m=[float(z[node]) for _, node in system.stations])
        yield StudyStarted(
            self.name,
            len(speeds),
            f"Campbell diagram {spec.start:g} to {spec.stop:g} rpm ({len(speeds)} speeds, {spec.n_modes} modes, "
            f"{p.ring_model} ring), about static equilibrium and with the clearance closed",
            assumptions(p),
            dict(b_n=vc_ratio(p), **shape_meta),
        )
        rows = []
        stopped = False
        try:
            parts = None
            for s in speeds:
                m, at, lin_at = speed_modes(p, s, system, lin)
                cc, k_b = closed_clearance_modes(p, s, system, lin)
                unstable = cc.unstable()
                k = int(spec.n_modes)
                if parts is None or at is not system:  # rebuilt at each speed where its bearings are tabulated
                    parts = element_stiffnesses(at, lin_at)
                row = dict(
                    speed_rpm=float(s),
                    frequencies_hz=m.frequencies_hz[:k].tolist(),
                    damping_ratios=m.damping_ratios[:k].tolist(),
                    whirl=list(m.whirl[:k]),
                    stable=bool(m.stable),
                    # each mode's shape (a tapped Campbell point draws it): the figure's arrays and its facts
                    shapes=[_compact(mode_shape(at, lin_at, m, i, parts)) for i in range(len(m.frequencies_hz[:k]))],
                    closed_clearance_stable=not unstable,
                    closed_clearance_min_zeta=float(np.min(cc.damping_ratios)),
                    closed_clearance_unstable=unstable,
                    closed_clearance_k_n_m=k_b,
                )
                rows.append(row)
                yield StudyPoint(self.name, len(rows), len(speeds), [row])
        except StopRun:
            stopped = True
        meta = dict(b_n=vc_ratio(p), crossings=crossings_of(rows, vc_ratio(p)), **shape_meta)
        yield finish(spec, p, rows, meta, stopped, t0)

    def table(self, result: dict) -> tuple[list[str], list[list]]:
        rows = result["rows"]
        n = max((len(r["frequencies_hz"]) for r in rows), default=0)
        cols = ["speed_rpm", "stable", "closed_clearance_stable"]
        cols += [f"mode{j}_{k}" for j in range(n) for k in ("hz", "zeta", "whirl")]
        out = []
        for r in rows:
            line = [r["speed_rpm"], r["stable"], r["closed_clearance_stable"]]
            for f, z, w in zip(r["frequencies_hz"], r["damping_ratios"], r["whirl"]):
                line += [f, z, w]
            out.append(line)
        return cols, out

    def summary(self, result: dict) -> str:
        rows, meta = result["rows"], result["meta"]
        if not rows:
            return "no points"
        cross = meta["crossings"]
        unstable = [(r["speed_rpm"], u) for r in rows for u in r["closed_clearance_unstable"]]
        # the unbalance's criticals: 1X meeting a forward or planar mode line (a backward one it barely drives)
        driven = [c for c in cross if c["line"] == "1X" and c.get("line_whirl", c["whirl"]) in ("forward", "planar")]
        text = (
            "unbalance critical speeds (1X on a forward or planar mode): "
            + (", ".join(f"{c['speed_rpm']:.0f} rpm ({c['freq_hz']:.1f} Hz)" for c in driven) or "none in range")
            + "; every crossing with 1X and VC: "
            + (
                ", ".join(f"{c['line']} {c['speed_rpm']:.0f} rpm ({c['freq_hz']:.1f} Hz, {c['whirl']})" for c in cross)
                or "none in range"
            )
        )
        if unstable:
            s0, s1 = min(s for s, _ in unstable), max(s for s, _ in unstable)
            worst = min((u for _, u in unstable), key=lambda u: u["damping_ratio"])
            text += (
                f"; with the clearance closed unstable from {s0:.0f} to {s1:.0f} rpm (least damping "
                f"{worst['damping_ratio']:.3g} at {worst['freq_hz']:.1f} Hz, {worst['whirl']} whirl)"
            )
        else:
            text += "; with the clearance closed every mode is damped over the range"
        return text

    def figures(self, result: dict) -> list:
        from ..report import study_figures as sf
        from ..report.figures import source

        rows, meta, spec = result["rows"], result["meta"], result["spec"]
        points = sf.campbell_columns(rows)
        cross = source(**sf.crossing_columns(meta["crossings"]))
        return [
            sf.campbell_live_plot(
                source(**points),
                source(**sf.campbell_unstable_columns(rows)),
                source(**sf.order_line_columns(spec["start"], spec["stop"], meta["b_n"])),
                cross,
                seg_src=source(**sf.campbell_segment_columns(points)),
            ),
            sf.crossing_table(cross),
        ]


register(Campbell())
