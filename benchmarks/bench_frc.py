"""Harmonic balance against time simulation for the frequency-response curve, side by side (issue 11).

The recommended passive (hysteretic) ring at 4200 rpm, A = 0.2 mm, Rayleigh 1%, imperfection 10 nm, B_N 3.2, one
core (BLAS on one thread):

- accuracy: at 20 f_base values over 10-300 Hz, the midspan p-p (y) by the time simulation's settled steady
  state (the report's case runner) and by the harmonic balance (default orders, natural continuation);
- convergence: the 200-point curve's peak at the default orders and at each order + 2;
- speed: the 200-point curve (solutions; then p-p; then Hill's-method stability at every point) against the time
  simulations of the same 200 values, in this process: the curve three times, each run followed by a third of
  the simulations (the curve's figure is the median of its runs); Hill's method on the real form of its matrix
  (the default) and on the complex matrix, in alternate halves of the curve.

Run by hand: ``python benchmarks/bench_frc.py`` (about 7 minutes, run alone; ``--sim-points 20`` skips the long side).
"""

from __future__ import annotations

import argparse
import time

import numpy as np


def main() -> None:
    from rotor_core import RotorParams
    from rotor_core.frequency import HarmonicBalance, default_orders, hill_stability
    from rotor_core.frequency.continuation import sweep
    from rotor_core.studies.paper import run_trace_case
    from rotor_core.threads import single_blas_thread

    ap = argparse.ArgumentParser()
    ap.add_argument("--points", type=int, default=20, help="values compared for accuracy")
    ap.add_argument("--curve-points", type=int, default=200)
    ap.add_argument("--sim-points", type=int, default=200, help="time simulations timed against the curve")
    ap.add_argument("--repeats", type=int, default=3, help="curve runs, each beside a share of the simulations")
    ap.add_argument("--orders", help="lattice orders to measure, e.g. f_base=14,f_vc=4 (default: default_orders)")
    args = ap.parse_args()
    single_blas_thread()
    op = dict(speed_rpm=4200.0, base_amplitude_m=2e-4, base_frequency_hz=10.0)
    p = RotorParams.preset("passive", **op)
    orders = default_orders(["f_base", "f_vc"])
    if args.orders:
        orders = {k: int(v) for k, v in (item.split("=") for item in args.orders.split(","))}
    higher = {k: v + 2 for k, v in orders.items()}
    HarmonicBalance(p, order=2).solve(HarmonicBalance(p, order=2).linear_parts())  # compile the grid driver

    def sim(f: float) -> dict:
        payload = dict(key=0, preset="passive", overrides=dict(op, base_frequency_hz=float(f)), duration_s=0.5)
        return run_trace_case(dict(payload, traces=False))

    values = np.linspace(10.0, 300.0, args.points)
    curve20 = sweep(HarmonicBalance(p, orders=orders), "f_base", values)
    sims20 = [sim(f) for f in values]
    print(f"orders {orders}; {args.points} values for accuracy")
    print(f"{'f_base':>7} {'time p-p y [um]':>16} {'HB p-p y [um]':>14} {'diff %':>7} {'settled':>8}")
    errs = []
    for f, pt, s in zip(values, curve20.points, sims20):
        hb_pp = pt.solution.pp()[1]
        err = 100 * (hb_pp - s["pp_y_m"]) / s["pp_y_m"]
        errs.append(abs(err))
        print(f"{f:7.1f} {s['pp_y_m'] * 1e6:16.2f} {hb_pp * 1e6:14.2f} {err:7.2f} {str(s['settled']):>8}")
    within = sum(e <= 2.0 for e in errs)
    print(f"max |diff| {max(errs):.2f}% (median {np.median(errs):.2f}%); {within} of {len(errs)} within 2%")

    dense = np.linspace(10.0, 300.0, args.curve_points)
    n_sim = min(args.sim_points, len(dense))
    sim_values = dense[:: max(1, len(dense) // n_sim)][:n_sim]
    # side by side: the curve (solutions, then p-p) and a share of the time simulations in turn (--repeats times),
    # so that a few seconds' slowdown of this shared machine lands on one repeat of the short side, not on all
    # of it; the harmonic balance's figure is the median of its runs, the simulations' the sum of theirs
    curve_runs, pp_runs, sim_s = [], [], 0.0
    for block in np.array_split(sim_values, args.repeats):
        t0 = time.perf_counter()
        curve = sweep(HarmonicBalance(p, orders=orders), "f_base", dense)
        curve_runs.append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        pps = [pt.solution.pp()[1] for pt in curve.points]
        pp_runs.append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        for f in block:
            sim(f)
        sim_s += time.perf_counter() - t0
    sim_s *= len(dense) / len(sim_values)
    hb_runs = [a + b for a, b in zip(curve_runs, pp_runs)]
    k = int(np.argsort(hb_runs)[len(hb_runs) // 2])
    curve_s, pp_s, hb_s = curve_runs[k], pp_runs[k], hb_runs[k]
    # Hill at every point, the real form (the default) and the complex matrix as it is, alternated in halves of
    # the curve so that a slowdown of the machine does not land on one of them alone
    stab_s = complex_s = 0.0
    stab, stab_c = [], []
    for half in np.array_split(np.arange(len(curve.points)), 2):
        t0 = time.perf_counter()
        stab += [hill_stability(curve.points[i].solution) for i in half]
        stab_s += time.perf_counter() - t0
        t0 = time.perf_counter()
        stab_c += [hill_stability(curve.points[i].solution, real_form=False) for i in half]
        complex_s += time.perf_counter() - t0
    same = sum(a["stable"] == b["stable"] for a, b in zip(stab, stab_c))
    worst = max(abs(a["growth_rate_1_s"] - b["growth_rate_1_s"]) for a, b in zip(stab, stab_c))
    forms = sorted({s["eigenproblem"] for s in stab})
    up = sweep(HarmonicBalance(p, orders=higher), "f_base", dense)
    peak, peak2 = max(pps), max(pt.solution.pp()[1] for pt in up.points)
    print(
        f"curve peak: orders {orders} {peak * 1e6:.2f} um, orders {higher} {peak2 * 1e6:.2f} um "
        f"({100 * (peak2 - peak) / peak:+.2f}%)"
    )
    unstable = [pt.value for pt, s in zip(curve.points, stab) if not s["stable"]]
    print(
        f"{len(dense)}-point curve: solutions {curve_s:.1f} s, p-p {pp_s:.1f} s, Hill stability {stab_s:.1f} s "
        f"({stab_s / len(dense) * 1e3:.0f} ms a point, {'/'.join(forms)}; unstable points: {len(unstable)}); "
        f"jumps {[round(f['value'], 1) for f in curve.folds]}"
    )
    print(
        f"Hill on the complex matrix as it is: {complex_s:.1f} s ({complex_s / stab_s:.2f}x the real form's); "
        f"verdicts the same at {same} of {len(stab)} points, growth rates within {worst:.1e} 1/s"
    )
    print(
        f"time simulation of the same {len(dense)} values: {sim_s:.1f} s"
        + (f" (from {len(sim_values)} of them)" if len(sim_values) < len(dense) else "")
        + f"; harmonic balance {hb_s:.1f} s without stability (median of "
        + ", ".join(f"{h:.1f}" for h in hb_runs)
        + f" s; {sim_s / hb_s:.1f}x), "
        f"{hb_s + stab_s:.1f} s with Hill stability at every point ({sim_s / (hb_s + stab_s):.1f}x)"
    )


if __name__ == "__main__":
    main()
