"""Speed of the time integrator on the paper's model (issue 7 target: <= 2.0 us per step at NE = 20, 4200 rpm).

Run: python benchmarks/bench_solver.py [--steps-s 1.0] [--repeats 5] [--runup 20]

Prints, all measured in this one run on this machine:
* the current kernel and the v0.1 kernel on the same model and state, best of ``--repeats``, per step and per
  simulated second, and their ratio. The v0.1 kernel is read from git history (commit ``V01``, the last of
  0.1.0) into a temporary package, so the tree keeps no copy of it;
* the effective-stiffness solve both ways (dense inverse product vs banded LU substitution), the reason the
  kernel keeps a dense inverse;
* first-call costs in a fresh process (compiling, then loading the numba cache);
* optionally a run-up's wall time and peak memory with decimated recording.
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

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, ".."))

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
    out = subprocess.run(
        [sys.executable, "-c", FIRST_CALL],
        capture_output=True,
        text=True,
        check=True,
        env=env,
        cwd=os.path.join(HERE, ".."),
    )
    return json.loads(out.stdout.strip().splitlines()[-1])


V01 = "7be00bf"  # rotor_core 0.1.0


def load_v01_kernel(folder: str):
    """rotor_core 0.1.0's integrate.py (and the contact law it imports) from git, as module ``v01.integrate``."""
    import importlib

    pkg = os.path.join(folder, "v01")
    os.makedirs(pkg, exist_ok=True)
    open(os.path.join(pkg, "__init__.py"), "w").close()
    for name in ("integrate", "contact_kernel"):
        text = subprocess.run(
            ["git", "show", f"{V01}:rotor_core/{name}.py"],
            cwd=os.path.join(HERE, ".."),
            capture_output=True,
            text=True,
            check=True,
        ).stdout
        with open(os.path.join(pkg, f"{name}.py"), "w") as fh:
            fh.write(text)
    sys.path.insert(0, folder)
    return importlib.import_module("v01.integrate")


def legacy_runner(sim, old):
    """A callable advancing a copy of sim's state n steps with the v0.1 kernel (same matrices, same law)."""

    s, p = sim.system, sim.params
    bw = old.bandwidth(s.mass, s.damping, s.gyroscopic, s.stiffness)
    bands = [old.to_band(A, bw) for A in (s.mass, s.damping, s.gyroscopic, s.stiffness)]
    b = s.bearings[0]
    nl = np.concatenate(
        [
            [b.n_balls, b.clearance_m, b.contact_stiffness],
            np.cos(2 * np.pi * np.arange(b.n_balls) / b.n_balls),
            np.sin(2 * np.pi * np.arange(b.n_balls) / b.n_balls),
        ]
    )
    L = sim._loads
    x, v, a, hist = sim.x.copy(), sim.v.copy(), sim.a.copy(), sim.link_history.copy()
    state = dict(step=sim.step)

    def run(n):
        rec = np.empty((n // 1000 + 2, 2))
        rec_t = np.empty(n // 1000 + 2)
        st, done, _, _ = old.run_chunk(
            n,
            state["step"],
            sim.dt,
            x,
            v,
            a,
            *bands,
            bw,
            L.constant,
            L.harm_dof,
            L.harm_sin,
            L.harm_cos,
            L.harm_w,
            L.rot_dof,
            L.rot_u,
            *sim._speed[:3],  # v0.1 took omega0, alpha, omega_max
            s.selection,
            b.cage_angle0_rad,
            b.cage_ratio,
            nl,
            hist,
            p.newmark_beta,
            p.newmark_gamma,
            sim.rec_idx,
            1000,
            rec,
            rec_t,
            p.divergence_limit_m,
            sim._newton_tol,
            sim.NEWTON_MAX,
            sim.REFACTOR_TOL,
        )
        state["step"] += done
        return st

    return run


def steady_speed(seconds: float, repeats: int, old, **overrides) -> dict:
    """Best-of-repeats us/step of the current and the v0.1 kernel, interleaved so both see the same load."""
    from rotor_core import RotorParams, Simulation

    p = RotorParams.preset("paper", **overrides)
    sim = Simulation(p, record_every=1000)
    sim.advance(200)  # compiled, caches hot
    legacy = legacy_runner(sim, old)
    legacy(200)
    n = int(round(seconds / sim.dt))
    best_new = best_old = float("inf")
    for _ in range(repeats):
        t0 = time.perf_counter()
        sim.advance(n)
        best_new = min(best_new, time.perf_counter() - t0)
        t0 = time.perf_counter()
        legacy(n)
        best_old = min(best_old, time.perf_counter() - t0)
    return dict(
        steps=n,
        dt_s=sim.dt,
        us_new=best_new / n * 1e6,
        us_old=best_old / n * 1e6,
        s_per_sim_s_new=best_new / seconds,
        s_per_sim_s_old=best_old / seconds,
    )


def linear_solve_comparison(reps: int = 44800) -> dict:
    """us per solve of K_hat x = b for the paper model: dense K_hat^-1 product (the kernel's) vs banded LU."""
    from numba import njit

    from rotor_core import RotorParams, Simulation
    from rotor_core.kernel import _dense_matvec

    p = RotorParams.preset("paper")
    sim = Simulation(p)
    s, h, bw = sim.system, sim.dt, sim._lin.bw
    Kh = s.stiffness + 4 / h**2 * s.mass + 2 / h * (s.damping + p.omega_rad_s * s.gyroscopic)
    n = Kh.shape[0]
    lo, up, dinv = np.zeros((n, bw)), np.zeros((n, bw)), np.zeros(n)
    W = Kh.copy()  # banded LU without pivoting (K_hat is dominated by 4 M / h^2, positive definite)
    for i in range(n):
        dinv[i] = 1.0 / W[i, i]
        for k in range(min(bw, n - i - 1)):
            up[i, k] = W[i, i + 1 + k]
            lo[i, k] = W[i + 1 + k, i] * dinv[i]
        for k in range(min(bw, n - i - 1)):
            W[i + 1 + k, i + 1 : i + 1 + bw] -= lo[i, k] * W[i, i + 1 : i + 1 + bw]

    @njit(fastmath={"reassoc", "contract"})
    def banded(lo, up, dinv, bpad, reps):  # column-oriented forward sweep, row-oriented back sweep
        n, bw = lo.shape
        for _ in range(reps):
            for i in range(n):
                yi = bpad[bw + i]
                for k in range(bw):
                    bpad[bw + i + 1 + k] -= lo[i, k] * yi
            for i in range(n - 1, -1, -1):
                acc = bpad[bw + i]
                for k in range(bw):
                    acc -= up[i, k] * bpad[bw + i + 1 + k]
                bpad[bw + i] = acc * dinv[i]
            bpad[bw] += 1e-300 * bpad[bw + 1]

    @njit(fastmath={"reassoc", "contract"})
    def dense(Kinv, b, out, reps):
        for _ in range(reps):
            _dense_matvec(Kinv, b, out)
            b[0] += 1e-300 * out[1]

    b = np.random.default_rng(0).normal(size=n)
    bpad = np.zeros(n + 3 * bw)
    bpad[bw : bw + n] = b
    check = bpad.copy()
    banded(lo, up, dinv, check, 1)
    err = float(np.max(np.abs(check[bw : bw + n] - np.linalg.solve(Kh, b))) / np.max(np.abs(np.linalg.solve(Kh, b))))
    Kinv, out = np.linalg.inv(Kh), np.zeros(n)
    dense(Kinv, b.copy(), out, 10)
    banded(lo, up, dinv, bpad.copy(), 10)
    best_d = best_b = float("inf")
    for _ in range(3):
        t0 = time.perf_counter()
        dense(Kinv, b.copy(), out, reps)
        best_d = min(best_d, time.perf_counter() - t0)
        t0 = time.perf_counter()
        banded(lo, up, dinv, bpad.copy(), reps)
        best_b = min(best_b, time.perf_counter() - t0)
    return dict(n=n, bw=bw, dense_us=best_d / reps * 1e6, banded_us=best_b / reps * 1e6, banded_rel_err=err)


def runup_memory(seconds: float) -> dict:
    from rotor_core import RotorParams, Simulation

    p = RotorParams.preset(
        "paper", speed_rpm=0.0, angular_accel_rad_s2=105.0, final_speed_rpm=20000.0, unbalance_kgm=1e-5
    )
    sim = Simulation(p, record_every=20)
    n = int(round(seconds / sim.dt))
    t0 = time.perf_counter()
    chunks = [c.values for c in sim.stream(seconds, chunk_s=0.5)]
    wall = time.perf_counter() - t0
    peak_mb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    return dict(
        sim_s=seconds,
        steps=n,
        dt_s=sim.dt,
        wall_s=wall,
        us_per_step=wall / n * 1e6,
        recorded_samples=sum(len(c) for c in chunks),
        peak_rss_mb=peak_mb,
        status=sim.status.name,
    )


def main():
    from rotor_core import single_blas_thread

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps-s", type=float, default=1.0, help="simulated seconds per timing")
    ap.add_argument("--repeats", type=int, default=5, help="timings per kernel (best is reported)")
    ap.add_argument("--runup", type=float, default=0.0, help="also run a run-up this long [s] (paper: 20)")
    ap.add_argument(
        "--ross-us",
        type=float,
        default=21.7,
        help="ROSS lsim us/step for NE = 20 (issue 7 measured 21.7 on this kind of machine)",
    )
    args = ap.parse_args()
    single_blas_thread()
    with tempfile.TemporaryDirectory() as cache:
        for label in ("empty numba cache (compiles)", "second process (loads the cache)"):
            first = fresh_process_first_call(cache)
            print(
                f"{label}: import {first['import_s']:.2f} s, set-up {first['setup_s']:.2f} s, "
                f"first 100 steps {first['first_100_steps_s']:.2f} s"
            )
    old = load_v01_kernel(tempfile.mkdtemp(prefix="rotor_v01_"))
    for label, kw in (
        ("paper model, NE=20, 4200 rpm", {}),
        (
            "with base excitation 2e-4 m at 100 Hz (viscous ring)",
            dict(base_amplitude_m=2e-4, base_frequency_hz=100.0, ring_model="viscous"),
        ),
    ):
        s = steady_speed(args.steps_s, args.repeats, old, **kw)
        print(
            f"{label}: {s['steps']} steps of {s['dt_s'] * 1e6:.2f} us: current kernel {s['us_new']:.2f} us/step "
            f"({s['s_per_sim_s_new']:.3f} s per simulated s), v0.1 kernel {s['us_old']:.2f} us/step "
            f"({s['s_per_sim_s_old']:.3f}); ratio {s['us_old'] / s['us_new']:.2f}x"
        )
        if not kw:
            print(
                f"  vs ROSS lsim {args.ross_us:g} us/step (linear model, NE = 20): "
                f"{args.ross_us / s['us_new']:.1f}x faster"
            )
    ls = linear_solve_comparison()  # noqa
    print(
        f"K_hat solve, n = {ls['n']}, half-bandwidth {ls['bw']}: dense inverse product {ls['dense_us']:.2f} us, "
        f"banded LU substitution {ls['banded_us']:.2f} us (rel. error {ls['banded_rel_err']:.1e})"
    )
    if args.runup > 0:
        r = runup_memory(args.runup)
        print(
            f"run-up 0 -> 20000 rpm at 105 rad/s^2, {r['sim_s']:g} s = {r['steps']} steps: {r['wall_s']:.1f} s "
            f"({r['us_per_step']:.2f} us/step; K_hat^-1 remade every 0.1% of the top speed), "
            f"{r['recorded_samples']} samples kept, peak RSS {r['peak_rss_mb']:.0f} MB, status {r['status']}"
        )


if __name__ == "__main__":
    main()
