"""Cost of a time step against the model's size (issue 18: the paper's machine <= 2 us, the drive line <= 10 us).

Run: python benchmarks/bench_models.py [--seconds 0.2] [--repeats 3]

For each model, its DOFs, bearings (nonlinear links) and half-bandwidth, and the best of ``--repeats`` timed
stretches of ``--seconds`` simulated time, in us per step, all measured in this one run on this machine:

* the paper's machine (92 DOFs, 2 ball bearings; bench_solver.py's case);
* ROSS's example rotor with its bearings swapped for ball bearings in hysteretic rings (tests/data/models);
* the built-in tail-rotor drive line (164 DOFs, 5 ball bearings in hysteretic rings);
* the same drive line with five and ten times as many shaft elements (452 and 812 DOFs), built here in Python.

``--solver dense|banded`` forces the kernel's linear solver (default "auto": the dense inverse below
n ~ 100 + 5 bw, the band above; ``rotor_core.integrate.prefers_band``), to measure the crossover.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from dataclasses import replace

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.join(HERE, "..")
sys.path.insert(0, ROOT)


def refined(model, factor: int):
    """The model with every section's element count times ``factor``, its stations, disks and unbalance moved
    to the same positions (node j of shaft k becomes node factor * j of that shaft)."""
    shafts = tuple(
        replace(s, sections=tuple(replace(x, n_elements=x.n_elements * factor) for x in s.sections))
        for s in model.shafts
    )
    old = model.shaft_node_ranges()
    new = replace(model, shafts=shafts).shaft_node_ranges()

    def node(j):
        k = next(i for i, (a, b) in enumerate(old) if a <= j <= b)
        return new[k][0] + factor * (j - old[k][0])

    return replace(
        model,
        shafts=shafts,
        bearings=tuple(replace(b, node=node(b.node)) for b in model.bearings),
        disks=tuple(replace(d, node=node(d.node)) for d in model.disks),
        unbalances=tuple(replace(u, node=node(u.node)) for u in model.unbalances),
        name=f"{model.name}, elements x{factor}",
    )


def measure(label: str, p, system, seconds: float, repeats: int, solver: str) -> dict:
    from rotor_core import Simulation
    from rotor_core.integrate import bandwidth

    sim = Simulation(p, system=system, record_every=1000, linear_solver=solver)
    sim.advance(200)  # compiled, caches hot
    n = int(round(seconds / sim.dt))
    best = float("inf")
    for _ in range(repeats):
        t0 = time.perf_counter()
        sim.advance(n)
        best = min(best, time.perf_counter() - t0)
    if sim.status != 0:  # a diverged run stops stepping: its time would not be a step's cost
        raise SystemExit(f"{label}: the run stopped ({sim.status!r}); choose an operating point that stays bounded")
    s = system
    return dict(
        model=label,
        dofs=s.n_dof,
        bearings=len(s.links.links),
        half_bandwidth=bandwidth(s.mass, s.damping, s.gyroscopic, s.stiffness),
        solver="banded" if sim._controls.band.lower.shape[0] == s.n_dof else "dense",
        dt_us=sim.dt * 1e6,
        us_per_step=best / n * 1e6,
    )


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=0.2, help="simulated seconds per timed stretch")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--solver", choices=("auto", "dense", "banded"), default="auto")
    args = ap.parse_args()
    from rotor_core import RotorParams
    from rotor_core.assembly import build_model_system, build_system
    from rotor_core.excitation import BaseExcitation, SpeedProfile
    from rotor_core.model.resolve import bind_model, mirrored_values, resolve_model

    rows = []
    paper = RotorParams.preset("paper")  # bench_solver.py's case: 4200 rpm, the VC vibration alone
    rows.append(measure("paper", paper, build_system(paper), args.seconds, args.repeats, args.solver))
    for label, spec, rpm in (
        ("ROSS example on ball bearings", os.path.join(ROOT, "tests/data/models/ross_with_hertz.toml"), 3000.0),
        ("tail-rotor drive line", "tail-rotor-driveline", 4500.0),
    ):
        p = bind_model(RotorParams.preset("paper"), spec)
        p.param.update(speed_rpm=rpm, base_amplitude_m=1e-4, base_frequency_hz=90.0)
        rows.append(measure(label, p, build_system(p), args.seconds, args.repeats, args.solver))
    for factor in (5, 10):
        big = refined(resolve_model("tail-rotor-driveline"), factor)
        p = RotorParams.preset("paper", speed_rpm=4500.0, base_amplitude_m=1e-4, base_frequency_hz=90.0)
        p.param.update(**mirrored_values(big))
        base = BaseExcitation(p.base_amplitude_m, p.base_frequency_hz, p.base_direction)
        system = build_model_system(big, base, SpeedProfile(p.omega_rad_s))
        rows.append(measure(big.name, p, system, args.seconds, args.repeats, args.solver))
    print(
        f"{'model':<40} {'DOFs':>5} {'links':>5} {'bw':>4} {'solver':>7} {'dt [us]':>8} {'us/step':>8} "
        f"{'us/step/DOF':>11}"
    )
    for r in rows:
        print(
            f"{r['model']:<40} {r['dofs']:>5} {r['bearings']:>5} {r['half_bandwidth']:>4} {r['solver']:>7} "
            f"{r['dt_us']:>8.2f} {r['us_per_step']:>8.2f} {r['us_per_step'] / r['dofs']:>11.4f}"
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
