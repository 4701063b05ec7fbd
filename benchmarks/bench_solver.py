"""Speed of the time integrator on the paper's model (issue: <= 3 us per step at NE = 20, 4200 rpm).

Run: python benchmarks/bench_solver.py [--steps-s 1.0] [--runup]
Prints per-step and per-simulated-second figures for the first call in a fresh process (which loads or
compiles the numba kernel) and for later calls, plus a run-up's peak memory with decimated recording.
"""
from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

FIRST_CALL = r"""
import time, json
t0 = time.perf_counter()
from rotor_core import RotorParams, Simulation
t1 = time.perf_counter()
sim = Simulation(RotorParams.preset("paper"))
t2 = time.perf_counter()
sim.advance(100)
t3 = time.perf_counter()
print(json.dumps(dict(import_s=t1 - t0, setup_s=t2 - t1, first_100_steps_s=t3 - t2)))
"""


def fresh_process_first_call(cache_dir: str) -> dict:
    env = dict(os.environ, NUMBA_CACHE_DIR=cache_dir)
    root = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
    out = subprocess.run([sys.executable, "-c", FIRST_CALL], capture_output=True, text=True, check=True, env=env,
                         cwd=root)
    return json.loads(out.stdout.strip().splitlines()[-1])


def steady_speed(seconds: float, repeats: int = 3, **overrides) -> dict:
    from rotor_core import RotorParams, Simulation
    p = RotorParams.preset("paper", **overrides)
    best = None
    for _ in range(repeats):
        sim = Simulation(p)
        sim.advance(200)                      # warm (compiled, caches hot)
        n = int(round(seconds / sim.dt))
        t0 = time.perf_counter()
        sim.advance(n)
        wall = time.perf_counter() - t0
        best = wall if best is None else min(best, wall)
    return dict(steps=n, dt_s=sim.dt, wall_s=best, us_per_step=best / n * 1e6, s_per_sim_s=best / seconds)


def runup_memory(seconds: float) -> dict:
    from rotor_core import RotorParams, Simulation
    p = RotorParams.preset("paper", speed_rpm=0.0, angular_accel_rad_s2=105.0, final_speed_rpm=20000.0,
                           unbalance_kgm=1e-5)
    sim = Simulation(p, record_every=20)
    n = int(round(seconds / sim.dt))
    t0 = time.perf_counter()
    chunks = [c.values for c in sim.stream(seconds, chunk_s=0.5)]
    wall = time.perf_counter() - t0
    peak_mb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    return dict(sim_s=seconds, steps=n, dt_s=sim.dt, wall_s=wall, us_per_step=wall / n * 1e6,
                recorded_samples=sum(len(c) for c in chunks), peak_rss_mb=peak_mb, status=sim.status)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps-s", type=float, default=1.0, help="simulated seconds for the speed figure")
    ap.add_argument("--runup", type=float, default=0.0, help="also run a run-up this long [s] (paper: 20)")
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as cache:
        for label in ("empty numba cache (compiles)", "second process (loads the cache)"):
            first = fresh_process_first_call(cache)
            print(f"{label}: import {first['import_s']:.2f} s, set-up {first['setup_s']:.2f} s, "
                  f"first 100 steps {first['first_100_steps_s']:.2f} s")
    s = steady_speed(args.steps_s)
    print(f"paper model, NE=20, 4200 rpm, {args.steps_s:g} s simulated = {s['steps']} steps of "
          f"{s['dt_s'] * 1e6:.2f} us: {s['wall_s']:.3f} s -> {s['us_per_step']:.2f} us/step, "
          f"{s['s_per_sim_s']:.3f} s per simulated second (target 3 us/step, 0.15 s per simulated s)")
    b = steady_speed(args.steps_s, base_amplitude_m=2e-4, base_frequency_hz=100.0, ring_model="viscous")
    print(f"with base excitation 2e-4 m at 100 Hz (viscous ring): {b['us_per_step']:.2f} us/step, "
          f"{b['s_per_sim_s']:.3f} s per simulated second")
    ross_us = 20.0   # ROSS: ~1 s for 50,000 steps of a linear model of this shaft (issue text)
    print(f"vs ROSS's ~{ross_us:.0f} us/step (linear): {ross_us / s['us_per_step']:.1f}x faster")
    if args.runup > 0:
        r = runup_memory(args.runup)
        print(f"run-up 0 -> 20000 rpm at 105 rad/s^2, {r['sim_s']:g} s = {r['steps']} steps: {r['wall_s']:.1f} s "
              f"({r['us_per_step']:.2f} us/step; K_hat^-1 remade every 0.1% of the top speed), {r['recorded_samples']} samples kept, "
              f"peak RSS {r['peak_rss_mb']:.0f} MB, status {r['status']}")


if __name__ == "__main__":
    main()
