"""A run's recorded signals with its parameters and DOF map, and what can be said of them."""

from __future__ import annotations

import csv
import json
import os
from dataclasses import dataclass, field

import numpy as np

from .atomic import atomic_open, atomic_path


def window_change(w1: np.ndarray, w2: np.ndarray, floor: float) -> float:
    """How much two consecutive windows (samples x signals) differ: the largest change of any signal's
    peak-to-peak or mean, relative to its peak-to-peak (``floor`` [m] keeps a vanishing response from
    counting as unsettled). A periodic steady state gives ~0; a transient or a wandering response more."""
    if len(w1) < 2 or len(w2) < 2:
        return float("inf")
    pp1, pp2 = np.ptp(w1, axis=0), np.ptp(w2, axis=0)
    ref = np.maximum(np.maximum(pp1, pp2), floor)
    return float(max(np.max(np.abs(pp2 - pp1) / ref), np.max(np.abs(w2.mean(axis=0) - w1.mean(axis=0)) / ref)))


def divergence_explanation(params_values: object, motion: str | None = None) -> str:
    """What the model of a diverged run was: its ring laws' energy balance (a property of each law) and the
    excitations that were on (``motion``: the foundation's motion in words, where it is not the knobs' sine).
    Growth rates and the linear prediction are reported beside it (analysis.steady)."""
    get = (lambda k: getattr(params_values, k, None)) if hasattr(params_values, "ring_model") else params_values.get
    amp, fb, unb = get("base_amplitude_m") or 0.0, get("base_frequency_hz") or 0.0, get("unbalance_kgm") or 0.0
    parts = [motion] if motion else []
    if amp > 0 and fb > 0:
        parts.append(f"base excitation {amp * 1e3:g} mm at {fb:g} Hz")
    if unb > 0:
        parts.append(f"unbalance {unb:g} kg m")
    forcing = (
        ("Excitation: " + ", ".join(parts) + " (and the bearings' VC vibration).")
        if parts
        else ("No base excitation or unbalance: the bearings' VC vibration was the only forcing.")
    )
    from .elements.ring_laws import RING_LAWS, ring_law

    if (get("model") or "paper") != "paper":  # a model's own rings, not the paper's knob
        from .model.resolve import resolve_model

        laws = sorted({b.ring.law for b in resolve_model(get("model")).bearings if b.ring is not None})
        active = [n for n in laws if not ring_law(n).passive]
        if not active:
            rings = f"rings {', '.join(laws)}" if laws else "no rings"
            return (
                f"{forcing} Model {get('model')!r}: {rings}, passive (they dissipate for every orbit), so the growth "
                "did not come from a ring; check the time step (dt_s) and parameters far outside the physical range."
            )
        return f"{forcing} Model {get('model')!r}: " + "; ".join(ring_law(n).energy for n in active) + "."
    ring = get("ring_model")
    ring_law_ = ring_law(ring)
    if ring_law_.passive:
        law = (
            f"Ring: '{ring}', {ring_law_.energy}; check the time step (dt_s) and parameters far outside the "
            "physical range."
        )
    else:
        passive = ", ".join(f"'{n}'" for n in sorted(RING_LAWS) if RING_LAWS[n].passive and n != "none")
        law = f"Ring: {ring_law_.energy}. The passive rings ({passive}) dissipate for every orbit."
    return f"{forcing} {law}"


@dataclass
class SimulationResult:
    """Steady-state window of one run: ``values[:, k]`` is DOF ``dof_names[k]`` at times ``t`` [s]."""

    t: np.ndarray
    values: np.ndarray
    dof_names: list
    params: dict
    node: int
    dt_s: float
    n_steps: int
    discard_s: float
    settled: bool
    settle_change: float  # window-to-window change behind `settled` (see window_change)
    diverged: bool
    diverged_at_s: float | None
    divergence_reason: str | None
    solver_wall_s: float
    f_rot_hz: float
    f_vc_hz: float
    b_n: float
    b_n_geometric: float
    static_displacement: np.ndarray = field(repr=False, default=None)
    all_dof_names: list = field(repr=False, default_factory=list)
    # where a run whose linearisation is stable went on past the bearing bound (simulate.BoundPasses.summary)
    bearing_bound: dict | None = None
    base_rotation: dict | None = None  # the base's rotation the run was under (base_rotation.BaseRotation.to_dict)
    # the foundation's displacement (n, 2) in X, Y at each of ``t`` [m] (None: a file saved before it was kept)
    base_displacement: np.ndarray | None = field(repr=False, default=None)

    def signal(self, name: str) -> np.ndarray:
        try:
            return self.values[:, self.dof_names.index(name)]
        except ValueError:
            raise KeyError(f"{name!r} was not recorded; recorded: {self.dof_names}") from None

    def orbit(self, node: int | None = None) -> tuple[np.ndarray, np.ndarray]:
        """(x, y) of a shaft node over the steady window [m] (absolute, static sag included)."""
        j = self.node if node is None else node
        return self.signal(f"shaft[{j}].x"), self.signal(f"shaft[{j}].y")

    def pp(self, name: str) -> float:
        s = self.signal(name)
        return float(np.ptp(s)) if len(s) else float("nan")

    @property
    def sample_rate_hz(self) -> float:
        return 1.0 / float(np.median(np.diff(self.t))) if len(self.t) > 1 else float("nan")

    def save(self, path: str | os.PathLike) -> None:
        """NPZ with the time histories, DOF names and parameters (JSON), reopenable with :meth:`load`; ``path`` may
        be a binary file object (written directly) or a path (written whole or not at all)."""
        meta = {
            k: getattr(self, k)
            for k in (
                "node",
                "dt_s",
                "n_steps",
                "discard_s",
                "settled",
                "settle_change",
                "diverged",
                "diverged_at_s",
                "divergence_reason",
                "solver_wall_s",
                "f_rot_hz",
                "f_vc_hz",
                "b_n",
                "b_n_geometric",
                "bearing_bound",
                "base_rotation",
            )
        }
        if hasattr(path, "write"):  # a file object (the dashboard's download, in memory)
            self._savez(path, meta)
            return
        with atomic_path(path) as tmp:  # an interrupted save leaves the old file or none
            self._savez(tmp, meta)

    def save_csv(self, path: str | os.PathLike) -> None:
        """CSV: a comment line with the parameters (JSON), a header naming each DOF with its unit, then one row a
        sample (``t_s`` first); written whole or not at all."""
        unit = {"phi": "rad", "psi": "rad"}
        header = ["t_s"] + [f"{n}_{unit.get(n.rsplit('.', 1)[-1], 'm')}" for n in self.dof_names]
        with atomic_open(path, "w", newline="") as fh:
            fh.write(f"# rotor_core run: {json.dumps(self.params)}\n")
            csv.writer(fh).writerow(header)
            # one format a row (np.savetxt), not one f-string a value: 35 MB for an 8 s run in ~2 s, not ~6 s
            np.savetxt(fh, np.column_stack([self.t, self.values]), fmt="%.9g", delimiter=",")

    def _savez(self, target, meta: dict) -> None:
        np.savez_compressed(
            target,
            t=self.t,
            values=self.values,
            dof_names=np.array(self.dof_names),
            all_dof_names=np.array(self.all_dof_names),
            static_displacement=self.static_displacement,
            params_json=json.dumps(self.params),
            meta_json=json.dumps(meta),
            **({} if self.base_displacement is None else {"base_displacement": self.base_displacement}),
        )

    @classmethod
    def load(cls, path: str | os.PathLike) -> SimulationResult:
        with np.load(path, allow_pickle=False) as z:
            meta = json.loads(str(z["meta_json"]))
            return cls(
                t=z["t"],
                values=z["values"],
                dof_names=[str(s) for s in z["dof_names"]],
                params=json.loads(str(z["params_json"])),
                static_displacement=z["static_displacement"],
                all_dof_names=[str(s) for s in z["all_dof_names"]],
                base_displacement=z["base_displacement"] if "base_displacement" in z.files else None,
                **meta,
            )
