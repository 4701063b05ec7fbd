"""Parameter sweeps: every combination of the given values, run in parallel, gathered in one table.

Cases run in local worker processes by default (``workers``), or on a Dask distributed cluster when given its
scheduler address (``scheduler="tcp://host:8786"``): the way past one machine (:mod:`rotor_core.cases`). Each
case is independent and deterministic, so both paths give identical numbers. A case that diverges or raises is
recorded with its status and message; the others go on.

When the base excitation is swept, each combination of the other parameters also gets its fixed-foundation
reference case (``base_amplitude_m = 0``), so the table carries the paper's amplitude ratio beside the
transmissibility.
"""

from __future__ import annotations

import csv
import itertools
import json
import math
import os
import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
import param

from .analysis.measures import measure_keys
from .analysis.response import amplitude_ratio, transmissibility
from .atomic import atomic_open, atomic_path
from .cases import CasesInterrupted, backend_name, map_cases
from .interrupts import reraise_interrupt
from .params import RotorParams

#: every case's outcome, whatever it ran in
OUTCOME = ("diverged", "diverged_at_s", "growth_rate_1_s", "growth_frequency_hz", "wall_s", "n_steps")
#: a case's node in the one vocabulary of every run (analysis.measures: pp_x_m, pp_y_m, RMS, relative to the base)
NODE_MEASURES = tuple(measure_keys())
METRICS = NODE_MEASURES + ("amp_base_line_y_m", "settled", "settle_change") + OUTCOME


def parse_values(text: str, name: str = "value") -> list:
    """'a:b:n' -> n values from a to b (inclusive); 'a,b,c' -> that list; 'a' -> [a]. Strings stay strings."""
    text = str(text).strip()
    try:
        if ":" in text:
            a, b, n = text.split(":")
            n = int(n)
            if n < 1:
                raise ValueError
            a, b = float(a), float(b)
            if not (math.isfinite(a) and math.isfinite(b)):
                raise ValueError
            return [float(v) for v in np.linspace(a, b, n)]
        out = []
        for part in text.split(","):
            part = part.strip()
            try:
                v = float(part)
            except ValueError:
                out.append(part)
                continue
            if not math.isfinite(v):
                raise ValueError
            out.append(v)
        return out
    except ValueError:
        raise ValueError(
            f"{name}: cannot read {text!r}; use a:b:n (n values from a to b), a,b,c, or one value (finite numbers)"
        ) from None


def _coerce(name: str, value):
    if name not in RotorParams.param or name == "name":
        raise ValueError(f"unknown parameter {name!r}")
    par = RotorParams.param[name]
    if isinstance(par, param.Integer) and isinstance(value, float):
        if value != int(value):
            raise ValueError(f"{name} takes whole numbers, got {value}")
        return int(value)
    return value


def validate_case(preset: str, overrides: dict) -> None:
    """Raise ValueError naming the parameter if any override is out of range."""
    p = RotorParams.preset(preset)
    for k, v in overrides.items():
        if k not in p.param or k == "name":
            raise ValueError(f"unknown parameter {k!r}")
        par = p.param[k]
        bounds = getattr(par, "bounds", None)
        if bounds and isinstance(v, (int, float)) and not isinstance(v, bool):
            lo, hi = bounds
            if not math.isfinite(v) or (lo is not None and v < lo) or (hi is not None and v > hi):
                raise ValueError(f"{k}: {v:g} is outside the allowed range [{lo:g}, {hi:g}]")
        try:
            setattr(p, k, v)
        except ValueError as e:
            raise ValueError(f"{k}: {e}") from None
    p.check()


def run_case(payload: dict) -> dict:
    """Run one case; never raises (a failure becomes status 'failed' with its message)."""
    from .analysis import steady_state
    from .simulate import Simulation
    from .threads import single_blas_thread

    single_blas_thread()
    t0 = time.perf_counter()
    row = dict(index=payload["index"], status="failed", error=None)
    try:
        p = RotorParams.preset(payload["preset"], **payload["overrides"])
        r = Simulation(p, node=payload.get("node")).run(
            duration_s=payload["duration_s"],
            discard_s=payload["discard_s"],
            max_discard_s=payload.get("max_discard_s", 8.0),
        )
        st = steady_state(r)
        row.update(
            status=st.status,
            **{k: _nan(st.measures[k]) for k in NODE_MEASURES},
            amp_base_line_y_m=_nan(st.base_line_y_m),
            settled=st.settled,
            settle_change=_nan(st.settle_change),
            diverged=st.diverged,
            diverged_at_s=_nan(st.diverged_at_s),
            growth_rate_1_s=_nan(st.growth_rate_1_s),
            growth_frequency_hz=_nan(st.growth_frequency_hz),
            n_steps=st.n_steps,
            error=st.divergence_reason,
        )
    except Exception as e:  # recorded, the sweep goes on
        reraise_interrupt(e)  # Ctrl-C is not a failed case
        row["error"] = f"{type(e).__name__}: {e}"
    row["wall_s"] = time.perf_counter() - t0
    return row


#: a sweep in a foundation environment (``run_sweep(motion=...)``): per case, from rotor_core.environment's
#: summary: the node's measures as a sine case's, then the worst bearing's
ENVIRONMENT_METRICS = NODE_MEASURES + ("bearing_rms_y_max_m", "clearance_open_max", "peak_ball_load_max_n") + OUTCOME


def _nan(v) -> float:
    return math.nan if v is None else float(v)


def run_environment_case(payload: dict) -> dict:
    """One case in the foundation motion ``payload["motion"]`` (rotor_core.environment.motion_from_spec, made
    for this case's parameters: every case gets the same realisation of random motion, its seed's); never
    raises (a failure becomes status 'failed' with its message)."""
    from .assembly import build_system
    from .environment import motion_from_spec, record_names, run_environment, summarise
    from .simulate import Simulation
    from .threads import single_blas_thread

    single_blas_thread()
    t0 = time.perf_counter()
    row = dict(index=payload["index"], status="failed", error=None)
    try:
        p = RotorParams.preset(payload["preset"], **payload["overrides"])
        duration, discard = payload["duration_s"], payload["discard_s"]
        motion, table = motion_from_spec(payload["motion"], p, duration, 0.0 if discard == "auto" else discard)
        system = build_system(p)
        node = p.middle_node if payload.get("node") is None else payload["node"]
        sim = Simulation(p, record=record_names(system, node), node=node, system=system, base_motion=motion)
        out = summarise(run_environment(sim, duration, discard), sim, table)
        row.update(n_steps=sim.step, diverged=out["diverged"])
        if out["diverged"]:
            row.update(
                status="diverged",
                diverged_at_s=_nan(out["diverged_at_s"]),
                growth_rate_1_s=_nan(out["growth_rate_1_s"]),
                growth_frequency_hz=_nan(out["growth_frequency_hz"]),
                error=out["explanation"],
            )
        else:
            bearings = out["bearings"]
            worst = lambda key: max((b[key] for b in bearings if b.get(key) is not None), default=None)  # noqa: E731
            row.update(
                status="ok",
                **{k: _nan(out[k]) for k in NODE_MEASURES},
                bearing_rms_y_max_m=_nan(max((b["y"].get("rms_m") or 0.0 for b in bearings), default=None)),
                clearance_open_max=_nan(worst("clearance_open_fraction")),
                peak_ball_load_max_n=_nan(worst("peak_ball_load_n")),
            )
    except Exception as e:  # recorded, the sweep goes on
        reraise_interrupt(e)
        row["error"] = f"{type(e).__name__}: {e}"
    row["wall_s"] = time.perf_counter() - t0
    return row


@dataclass
class SweepResult:
    """One row per case: the swept parameters' values, ``is_reference``, ``status`` and the metrics."""

    param_names: list
    columns: dict
    meta: dict = field(default_factory=dict)

    def __len__(self) -> int:
        return len(self.columns["status"])

    def rows(self) -> list[dict]:
        keys = list(self.columns)
        return [{k: _py(self.columns[k][i]) for k in keys} for i in range(len(self))]

    def where(self, **conditions) -> np.ndarray:
        mask = np.ones(len(self), bool)
        for k, v in conditions.items():
            col = self.columns[k]
            mask &= np.isclose(col, v) if np.issubdtype(np.asarray(col).dtype, np.number) else (col == v)
        return mask

    def grid(self, metric: str) -> tuple[dict, np.ndarray]:
        """(axes {name: values}, N-D array of metric over the swept grid), excluding reference cases."""
        sel = ~self.columns["is_reference"]
        axes = {k: sorted(set(_py(v) for v in self.columns[k][sel]), key=_sort_key) for k in self.param_names}
        shape = [len(v) for v in axes.values()]
        out = np.full(shape, np.nan)
        for i in np.flatnonzero(sel):
            idx = tuple(axes[k].index(_py(self.columns[k][i])) for k in self.param_names)
            out[idx] = self.columns[metric][i]
        return axes, out

    def save(self, path: str) -> None:
        path = str(path)
        cols = {f"col_{k}": np.asarray(v) for k, v in self.columns.items()}
        with atomic_path(path) as tmp:
            np.savez_compressed(tmp, meta_json=json.dumps(dict(self.meta, param_names=self.param_names)), **cols)
        self.to_csv(os.path.splitext(path)[0] + ".csv")

    def to_csv(self, path: str) -> None:
        """One row per case, quoted by the csv module (messages with commas and quotes survive)."""
        keys = list(self.columns)
        with atomic_open(path, "w", newline="") as fh:
            writer = csv.writer(fh)
            writer.writerow(keys)
            for row in self.rows():
                writer.writerow(["" if row[k] is None else row[k] for k in keys])

    @classmethod
    def load(cls, path: str) -> SweepResult:
        with np.load(path, allow_pickle=False) as z:
            meta = json.loads(str(z["meta_json"]))
            cols = {k[4:]: z[k] for k in z.files if k.startswith("col_")}
        names = meta.pop("param_names")
        return cls(names, cols, meta)


def _py(v):
    return v.item() if hasattr(v, "item") else v


def _sort_key(v):
    return (0, v, "") if isinstance(v, (int, float)) else (1, 0, str(v))


def build_cases(grid: dict, fixed: dict | None = None, reference: bool | None = None) -> list[dict]:
    """Every combination of ``grid`` values (with ``fixed`` overrides), plus fixed-foundation references."""
    fixed = dict(fixed or {})
    names = list(grid)
    combos = [
        dict(zip(names, (_coerce(n, v) for n, v in zip(names, vals))))
        for vals in itertools.product(*(grid[n] for n in names))
    ]
    cases = [dict(fixed, **c) for c in combos]
    base_keys = {"base_amplitude_m", "base_frequency_hz", "base_direction"}
    if reference is None:
        reference = any(k in base_keys for k in names) or fixed.get("base_amplitude_m", 0) > 0
    refs = []
    if reference:
        seen = set()
        for c in cases:
            key = tuple(sorted((k, v) for k, v in c.items() if k not in base_keys))
            if key not in seen:
                seen.add(key)
                refs.append(dict({k: v for k, v in c.items() if k not in base_keys}, base_amplitude_m=0.0))
    return [dict(overrides=c, is_reference=False) for c in cases] + [dict(overrides=c, is_reference=True) for c in refs]


def run_sweep(
    grid: dict,
    preset: str = "paper",
    fixed: dict | None = None,
    duration_s: float = 0.5,
    discard_s: float | str = "auto",
    node: int | None = None,
    workers: int | None = None,
    scheduler: str | None = None,
    progress: bool | Callable | None = None,
    reference: bool | None = None,
    motion: dict | None = None,
) -> SweepResult:
    """Run every case of ``grid`` (``{param: [values]}``) and return the table.

    ``progress``: None (quiet), True (tqdm bar on stderr), or a callable ``(done, total)``. ``motion``: a
    foundation environment (rotor_core.environment.motion_from_spec) every case runs in instead of the base
    sine, ``discard_s`` seconds of lead-in then ``duration_s`` analysed; its table has
    :data:`ENVIRONMENT_METRICS` and no fixed-foundation references.
    """
    cases = build_cases(grid, fixed, False if motion else reference)
    for c in cases:
        validate_case(preset, c["overrides"])
    payloads = [
        dict(index=i, preset=preset, overrides=c["overrides"], duration_s=duration_s, discard_s=discard_s, node=node)
        for i, c in enumerate(cases)
    ]
    for pl in payloads if motion else ():
        pl["motion"] = motion
    t0 = time.perf_counter()
    meta = dict(preset=preset, fixed=fixed or {}, duration_s=duration_s, discard_s=discard_s)
    if motion:
        meta["motion"] = motion
    runner = run_environment_case if motion else run_case
    try:
        rows, backend = map_cases(runner, payloads, workers=workers, scheduler=scheduler, progress=progress)
    except CasesInterrupted as e:  # keep what finished, marked partial; no row for a case that did not
        done = [i for i, r in enumerate(e.results) if r is not None]
        meta.update(backend=backend_name(workers, scheduler, len(payloads)), wall_s=time.perf_counter() - t0)
        meta.update(partial=True, finished=len(done), total=len(cases))
        e.table = _table(grid, [cases[i] for i in done], [e.results[i] for i in done], meta)
        raise
    meta.update(backend=backend, wall_s=time.perf_counter() - t0)
    return _table(grid, cases, rows, meta)


def _table(grid, cases, rows, meta) -> SweepResult:
    names = list(grid)
    all_keys = sorted({k for c in cases for k in c["overrides"]})
    defaults = RotorParams.preset(meta["preset"])
    cols = {}
    for k in all_keys:
        vals = [c["overrides"].get(k, getattr(defaults, k)) for c in cases]
        cols[k] = np.array(vals, dtype=object if any(isinstance(v, str) for v in vals) else float)
        if cols[k].dtype == object:
            cols[k] = cols[k].astype(str)
    cols["is_reference"] = np.array([c["is_reference"] for c in cases])
    cols["status"] = np.array([r["status"] for r in rows])
    cols["error"] = np.array([r.get("error") or "" for r in rows])
    if meta.get("motion"):
        for m in ENVIRONMENT_METRICS:
            cols[m] = np.array([float(r.get(m, math.nan)) if r.get(m) is not None else math.nan for r in rows])
        return SweepResult(names, cols, meta)
    for m in METRICS:
        cols[m] = np.array([float(r.get(m, math.nan)) if r.get(m) is not None else math.nan for r in rows])
    # amplitude ratio against the fixed-foundation reference with the same other parameters
    base_keys = {"base_amplitude_m", "base_frequency_hz", "base_direction"}
    others = [k for k in all_keys if k not in base_keys]
    ref_pp = {}
    for i, c in enumerate(cases):
        if c["is_reference"]:
            ref_pp[tuple(_py(cols[k][i]) for k in others)] = (cols["pp_x_m"][i], cols["pp_y_m"][i])
    # also on the shaken axis (x for base motion along x; y, the vertical, for "y" and "xy"), which leads
    axis = ["x" if c["overrides"].get("base_direction", defaults.base_direction) == "x" else "y" for c in cases]
    for col in ("amplitude_ratio", "transmissibility"):
        for suffix in ("", "_y"):
            cols[col + suffix] = np.full(len(cases), math.nan)
    for i, c in enumerate(cases):
        key = tuple(_py(cols[k][i]) for k in others)
        A = c["overrides"].get("base_amplitude_m", 0.0)
        j = 0 if axis[i] == "x" else 1
        pp = cols[f"pp_{axis[i]}_m"][i]
        if not c["is_reference"] and key in ref_pp:
            cols["amplitude_ratio"][i] = amplitude_ratio(pp, ref_pp[key][j])
            cols["amplitude_ratio_y"][i] = amplitude_ratio(cols["pp_y_m"][i], ref_pp[key][1])
        cols["transmissibility"][i] = transmissibility(pp, A)
        cols["transmissibility_y"][i] = transmissibility(cols["pp_y_m"][i], A)
    cols["shaken_axis"] = np.array(axis)
    return SweepResult(names, cols, meta)


def summary_text(res: SweepResult, limit: int = 12) -> str:
    st = res.columns["status"]
    lines = [
        f"{len(res)} cases ({int(res.columns['is_reference'].sum())} fixed-foundation references) in "
        f"{res.meta.get('wall_s', float('nan')):.1f} s on {res.meta.get('backend')}: "
        f"{int((st == 'ok').sum())} ok, {int((st == 'diverged').sum())} diverged, "
        f"{int((st == 'failed').sum())} failed"
    ]
    head = res.param_names + (
        ["status", "rms_y_relative_to_base_m", "peak_y_relative_to_base_m"]
        + ["clearance_open_max", "peak_ball_load_max_n"]
        if res.meta.get("motion")
        else ["status", "shaken_axis", "pp_x_m", "pp_y_m", "transmissibility", "amplitude_ratio", "settled"]
    )
    lines.append("  ".join(f"{h:>16}" for h in head))
    shown = 0
    for row in res.rows():
        if row["is_reference"]:
            continue
        lines.append("  ".join(f"{_fmt(row[h]):>16}" for h in head))
        shown += 1
        if shown >= limit:
            rest = int((~res.columns["is_reference"]).sum()) - shown
            if rest > 0:
                lines.append(f"  ... {rest} more rows in the saved table")
            break
    failed = [r for r in res.rows() if r["status"] == "failed"]
    for r in failed[:3]:
        lines.append(f"  failed case {r['index'] if 'index' in r else ''}: {r['error']}")
    return "\n".join(lines)


def _fmt(v) -> str:
    if isinstance(v, float):
        return "nan" if math.isnan(v) else f"{v:.4g}"
    return str(v)
