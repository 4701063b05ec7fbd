"""The ring designer (issue 38 item 4): the damping rings' stiffness and loss factor that minimise the worst
response over a band of foundation frequencies, with a stable harmonic-balance verdict at every point.

Each candidate is the model with every ring's ``stiffness_n_m`` (k1 at its reference frequency) and
``loss_factor`` replaced (one design for all rings, its law kept or the one asked for), written as a model file
that ``extends`` the original (:func:`rotor_core.model.writer.extension_text`) and evaluated by the harmonic
balance over the band (the ``frc`` study, Hill's verdict at every point, no Newmark checks): its objective is the
largest transmissibility (p-p / 2A at the node) or p-p over the band's converged points; it is feasible when every
point converged and is stable. The search: a grid of stiffnesses (log-spaced) by loss factors, each cell a case
of the engine's runner (this process, local processes or Dask), then Nelder-Mead (scipy) from the best feasible
cell within the bounds (in log k and eta). The Pareto front: at each stiffness, its best feasible loss factor, kept
where no stiffer design does better (a stiffer ring sags less under the rotor's weight; the front is drawn
against k1, not against a computed sag). Why a grid first: the objective is a maximum over a band,
kinked where the peak moves from one resonance to another, and infeasible in patches (a soft ring's backward
whirl); a local search alone stalls on either.

Not searched: each ring on its own (one design for all), the supports, the clearance-open fraction, flight
motion (the band is the foundation's sine); each is said in the result's ``meta.not_searched``.
"""

from __future__ import annotations

import math
import os
import tempfile
import time
from collections.abc import Iterator
from dataclasses import dataclass, field, replace

import numpy as np

from ..params import RotorParams, assumptions
from .engine import Context, StudyKind, finish, register
from .events import StudyPoint, StudyStarted
from .spec import Spec

OBJECTIVES = {"transmissibility": "transmissibility", "response": "pp_y_m"}
NOT_SEARCHED = (
    "each ring on its own (one design for every ring)",
    "the supports' stiffness and damping",
    "the clearance-open fraction",
    "flight motion other than the band's sine and the tones given on top of it",
)


@dataclass
class RingDesignSpec(Spec):
    """``start``..``stop``: the foundation's frequency band [Hz], ``n`` harmonic-balance points; the rings'
    ``stiffness_min_n_m``..``stiffness_max_n_m`` and ``loss_min``..``loss_max`` bounds, a grid of
    ``n_stiffness`` by ``n_loss`` candidates, then ``refine_evaluations`` Nelder-Mead evaluations at most (0: the
    grid alone); ``objective``: "transmissibility" or "response"; ``law``: the rings' law (None: each ring's
    own)."""

    swept = "base_frequency_hz"
    stiffness_min_n_m: float = 3e5
    stiffness_max_n_m: float = 3e6
    loss_min: float = 0.05
    loss_max: float = 0.5
    n_stiffness: int = 5
    n_loss: int = 4
    refine_evaluations: int = 12
    objective: str = "transmissibility"
    law: str | None = None
    # foundation tones on top of the band's sine ({"tones": ...}, as the frc study's motion): every candidate's
    # curve carries them (each a base frequency of its lattice)
    motion: dict = field(default_factory=dict)

    def check_kind(self, p: RotorParams) -> None:
        from ..elements.ring_laws import RING_LAWS
        from ..model.resolve import PAPER, resolve_model

        if p.model == PAPER:
            raise ValueError(
                "the ring designer takes a model (a built-in or a model file): the paper's machine as a file is "
                "the built-in paper-machine (--model paper-machine, or an uploaded file that extends it)"
            )
        if not any(b.ring is not None for b in resolve_model(p.model).bearings):
            raise ValueError(f"model {p.model!r} has no damping ring to design")
        if p.base_amplitude_m <= 0:
            raise ValueError("amplitude: the band's sine needs an amplitude above 0")
        if not 0 < self.stiffness_min_n_m < self.stiffness_max_n_m <= 1e10:
            raise ValueError(
                f"stiffness: {self.stiffness_min_n_m:g}:{self.stiffness_max_n_m:g} must satisfy 0 < MIN < MAX "
                "<= 1e10 N/m"
            )
        if not 0 <= self.loss_min < self.loss_max <= 2:
            raise ValueError(f"loss: {self.loss_min:g}:{self.loss_max:g} must satisfy 0 <= MIN < MAX <= 2")
        if not (1 <= int(self.n_stiffness) <= 20 and 1 <= int(self.n_loss) <= 20):
            raise ValueError(f"grid: {self.n_stiffness}x{self.n_loss} must be 1..20 by 1..20")
        if not 0 <= int(self.refine_evaluations) <= 200:
            raise ValueError(f"refine: {self.refine_evaluations} must be in 0..200")
        if self.objective not in OBJECTIVES:
            raise ValueError(f"objective: one of {', '.join(OBJECTIVES)}, got {self.objective!r}")
        if self.law is not None and self.law not in RING_LAWS:
            raise ValueError(f"law: one of {', '.join(RING_LAWS)}, got {self.law!r}")
        from .frc import FrcSpec

        FrcSpec(self.start, self.stop, 2, motion=dict(self.motion)).tones(p)  # tones only, each one valid

    def values_checked(self) -> list[float]:
        return [self.start, self.stop]

    def grid(self) -> list[tuple[float, float]]:
        ks = np.geomspace(self.stiffness_min_n_m, self.stiffness_max_n_m, int(self.n_stiffness))
        etas = np.linspace(self.loss_min, self.loss_max, int(self.n_loss))
        return [(float(k), float(e)) for k in ks for e in etas]


def design_text(model_spec: str, k: float, eta: float, law: str | None, name: str) -> str:
    """The model file of a design: ``model_spec``'s machine (a built-in's name or a file) with every ring's
    stiffness, loss factor (and ``law``, if given) replaced."""
    from ..model.builtin import FILES
    from ..model.resolve import model_path, resolve_model
    from ..model.writer import extension_text

    base = resolve_model(model_spec)
    stations = [
        replace(b, ring=replace(b.ring, stiffness_n_m=k, loss_factor=eta, **({"law": law} if law else {})))
        for b in base.bearings
        if b.ring is not None
    ]
    extends = model_spec if model_spec in FILES else str(model_path(model_spec).resolve())
    notes = f"ring design: every ring k1 {k:.6g} N/m, loss factor {eta:.6g}" + (f", law {law}" if law else "")
    return extension_text(extends, name, stations, notes)


def evaluate(payload: dict) -> dict:
    """One candidate (a case of the engine's runner): the harmonic balance over the band on the design's file,
    Hill's verdict at each point; the objective and feasibility. ``payload``: params, k, eta, law, band, objective,
    name."""
    from .engine import run_to_end
    from .frc import FrcSpec

    p0 = RotorParams(**payload["params"])
    text = design_text(p0.model, payload["k"], payload["eta"], payload["law"], payload["name"])
    fd, path = tempfile.mkstemp(prefix="ring-design-", suffix=".toml")
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as fh:
            fh.write(text)
        p = RotorParams(**dict(payload["params"], model=path))  # the mirrored knobs are the same machine's
        start, stop, n = payload["band"]
        motion = dict(payload.get("motion") or {})
        curve = run_to_end(p, FrcSpec(start=start, stop=stop, n=n, stability="hill", checks=0, motion=motion))
    finally:
        os.unlink(path)
    rows = curve["rows"]
    key = OBJECTIVES[payload["objective"]]
    ok = [r for r in rows if r["converged"] and r[key] is not None and math.isfinite(r[key])]
    unstable = [r for r in ok if r["stable"] is not True]
    top = max(ok, key=lambda r: r[key]) if ok else None
    return dict(
        stiffness_n_m=payload["k"],
        loss_factor=payload["eta"],
        objective=float(top[key]) if top else None,
        at_hz=float(top["f_base_hz"]) if top else None,
        n_not_converged=len(rows) - len(ok),
        n_unstable=len(unstable),
        feasible=bool(ok) and len(ok) == len(rows) and not unstable,
        wall_s=curve["wall_s"],
    )


def _baseline(p: RotorParams, spec: RingDesignSpec) -> dict:
    """The model as it is, over the band: what a design must beat."""
    from ..model.resolve import resolve_model

    ring = next(b.ring for b in resolve_model(p.model).bearings if b.ring is not None)
    return evaluate(_payload(p, spec, ring.stiffness_n_m, ring.loss_factor, keep_law=True))


def _payload(p: RotorParams, spec: RingDesignSpec, k: float, eta: float, keep_law: bool = False) -> dict:
    return dict(
        params=p.values(),
        k=float(k),
        eta=float(eta),
        law=None if keep_law else spec.law,
        band=(spec.start, spec.stop, int(spec.n)),
        objective=spec.objective,
        name="ring design",
        motion=dict(spec.motion),
    )


def pareto_front(rows: list) -> list[dict]:
    """At each stiffness, the feasible candidate of least objective; then only those no stiffer one beats
    (the front of peak response against stiffness: a stiffer ring sags less)."""
    best: dict = {}
    for r in rows:
        if r["feasible"] and (r["stiffness_n_m"] not in best or r["objective"] < best[r["stiffness_n_m"]]["objective"]):
            best[r["stiffness_n_m"]] = r
    front, floor = [], math.inf
    for k in sorted(best, reverse=True):  # from the stiffest: keep those a stiffer one does not beat
        if best[k]["objective"] < floor:
            front.append(best[k])
            floor = best[k]["objective"]
    return sorted(front, key=lambda r: r["stiffness_n_m"])


class RingDesign(StudyKind):
    name = "ring-design"
    title = "ring design"
    spec = RingDesignSpec

    def run(self, p: RotorParams, spec: RingDesignSpec, ctx: Context) -> Iterator:
        t0 = time.perf_counter()
        grid = spec.grid()
        total = 1 + len(grid) + int(spec.refine_evaluations)
        yield StudyStarted(
            self.name,
            total,
            f"ring design over {spec.start:g}-{spec.stop:g} Hz ({spec.n} points): {spec.n_stiffness} stiffnesses "
            f"{spec.stiffness_min_n_m:g}-{spec.stiffness_max_n_m:g} N/m by {spec.n_loss} loss factors "
            f"{spec.loss_min:g}-{spec.loss_max:g}, then at most {spec.refine_evaluations} Nelder-Mead steps",
            assumptions(p),
        )
        baseline = dict(_baseline(p, spec), stage="baseline")
        rows = [baseline]
        yield StudyPoint(self.name, 1, total, [baseline])
        stopped = False
        for event in ctx.cases(evaluate, [_payload(p, spec, k, e) for k, e in grid]):
            if event is None:
                continue
            _, row = event
            rows.append(dict(row, stage="grid"))
            yield StudyPoint(self.name, len(rows), total, [rows[-1]])
            if ctx.interrupted():
                stopped = True
                break
        feasible = [r for r in rows if r["feasible"] and r["stage"] == "grid"]
        if feasible and int(spec.refine_evaluations) > 0 and not stopped:
            yield from self._refine(p, spec, ctx, rows, min(feasible, key=lambda r: r["objective"]), total)
        candidates = [r for r in rows if r["feasible"] and r["stage"] != "baseline"]
        best = min(candidates, key=lambda r: r["objective"]) if candidates else None
        meta = dict(
            baseline=baseline,
            best=best,
            front=pareto_front([r for r in rows if r["stage"] != "baseline"]),
            objective=spec.objective,
            law=spec.law,
            not_searched=list(NOT_SEARCHED),
            design_text=design_text(p.model, best["stiffness_n_m"], best["loss_factor"], spec.law, "ring design")
            if best
            else None,
        )
        yield finish(spec, p, rows, meta, stopped, t0)

    def _refine(self, p, spec: RingDesignSpec, ctx: Context, rows: list, start: dict, total: int) -> Iterator:
        """Nelder-Mead in (log k, eta) from the best feasible grid cell, within the bounds (an infeasible or
        out-of-bounds point scores infinity); each evaluation a row."""
        from scipy.optimize import minimize

        lo = np.array([math.log(spec.stiffness_min_n_m), spec.loss_min])
        hi = np.array([math.log(spec.stiffness_max_n_m), spec.loss_max])
        seen: list = []
        known = {(r["stiffness_n_m"], r["loss_factor"]): r for r in rows if r["stage"] != "baseline"}

        def score(z: np.ndarray) -> float:
            z = np.clip(z, lo, hi)  # Nelder-Mead's bounds clip its points: at a bound it asks for one often
            k, eta = float(np.exp(z[0])), float(z[1])
            key = min(known, key=lambda c: abs(math.log(c[0] / k)) + abs(c[1] - eta), default=None)
            if key is not None and abs(math.log(key[0] / k)) < 1e-9 and abs(key[1] - eta) < 1e-9:
                row = known[key]
            else:
                row = known[(k, eta)] = dict(evaluate(_payload(p, spec, k, eta)), stage="refine")
                seen.append(row)
            return row["objective"] if row["feasible"] else math.inf

        # a first simplex a grid cell wide (or a tenth of the range) about the best cell
        dk = (hi[0] - lo[0]) / max(int(spec.n_stiffness) - 1, 10)
        de = (hi[1] - lo[1]) / max(int(spec.n_loss) - 1, 10)
        z0 = np.array([math.log(start["stiffness_n_m"]), start["loss_factor"]])
        simplex = np.array([z0, np.clip(z0 + [dk, 0], lo, hi), np.clip(z0 + [0, de], lo, hi)])
        budget = int(spec.refine_evaluations)

        def callback(_z) -> None:
            if ctx.interrupted():
                raise StopIteration

        try:
            minimize(
                score,
                z0,
                method="Nelder-Mead",
                bounds=list(zip(lo, hi)),
                callback=callback,
                options=dict(maxfev=budget, initial_simplex=simplex, xatol=1e-3, fatol=1e-4),
            )
        except StopIteration:
            pass
        for row in seen[:budget]:
            rows.append(row)
            yield StudyPoint(self.name, len(rows), total, [row])

    def table(self, result: dict) -> tuple[list[str], list[list]]:
        cols = ["stage", "stiffness_n_m", "loss_factor", "objective", "at_hz", "feasible", "n_unstable"]
        cols += ["n_not_converged", "wall_s"]
        return cols, [[r.get(c) for c in cols] for r in result["rows"]]

    def summary(self, result: dict) -> str:
        meta = result["meta"]
        base, best = meta["baseline"], meta["best"]
        what = meta["objective"]
        unit = (lambda v: f"{v:.4g}") if what == "transmissibility" else (lambda v: f"{v * 1e6:.4g} um")
        tones = (result.get("spec") or {}).get("motion", {}).get("tones")
        head = (f"with foundation tones {tones} on the band's sine; " if tones else "") + (
            f"baseline {what} {unit(base['objective'])} at {base['at_hz']:.4g} Hz"
            + ("" if base["feasible"] else f" ({base['n_unstable']} unstable, {base['n_not_converged']} unsolved)")
            if base["objective"] is not None
            else "baseline: no converged point"
        )
        if best is None:
            return f"{head}; no feasible design in the bounds ({len(result['rows']) - 1} evaluated)"
        change = (
            f", {100 * (best['objective'] / base['objective'] - 1):+.1f} % against the baseline"
            if base["objective"]
            else ""
        )
        law = f"{meta['law']} rings" if meta["law"] else "rings"
        return (
            f"{head}; best: {law} of k1 {best['stiffness_n_m']:.4g} N/m, loss factor {best['loss_factor']:.3g}: {what} "
            f"{unit(best['objective'])} at {best['at_hz']:.4g} Hz{change} ({len(result['rows']) - 1} evaluated, "
            f"{len(meta['front'])} on the front)"
        )

    def figures(self, result: dict) -> list:
        from ..report import study_figures as sf

        return [sf.ring_design_plot(result["rows"], result["meta"])]


register(RingDesign())
