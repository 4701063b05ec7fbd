"""Harmonic balance against time simulation for the frequency-response curve, side by side (issue 11).

The recommended passive (hysteretic) ring at 4200 rpm, A = 0.2 mm, Rayleigh 1%, imperfection 10 nm, B_N 3.2:
20 f_base values over 10-300 Hz, each by the time simulation's settled steady state (the report's case
runner, one process) and by the harmonic balance (``--order``, natural continuation over the same 20 values and
over 200); prints the midspan p-p of both, their difference, the curve's peak at ``--order`` and at order + 2,
and the wall times. Run by hand: ``python benchmarks/bench_frc.py`` (about 2 minutes on one core).
"""

from __future__ import annotations

import argparse
import time

import numpy as np


def main() -> None:
    from rotor_core import RotorParams
    from rotor_core.frequency import HarmonicBalance
    from rotor_core.frequency.continuation import sweep
    from rotor_core.studies import run_trace_case
    from rotor_core.threads import single_blas_thread

    ap = argparse.ArgumentParser()
    ap.add_argument("--order", type=int, default=6)
    ap.add_argument("--points", type=int, default=20)
    args = ap.parse_args()
    single_blas_thread()
    op = dict(speed_rpm=4200.0, base_amplitude_m=2e-4, base_frequency_hz=10.0)
    p = RotorParams.preset("passive", **op)
    values = np.linspace(10.0, 300.0, args.points)
    HarmonicBalance(p, order=2).solve(HarmonicBalance(p, order=2).linear_parts())  # compile the grid driver

    t0 = time.perf_counter()
    hb = HarmonicBalance(p, order=args.order)
    curve = sweep(hb, "f_base", values)
    hb_s = time.perf_counter() - t0
    t0 = time.perf_counter()
    dense = sweep(HarmonicBalance(p, order=args.order), "f_base", np.linspace(10.0, 300.0, 200))
    dense_s = time.perf_counter() - t0
    higher = sweep(HarmonicBalance(p, order=args.order + 2), "f_base", np.linspace(10.0, 300.0, 200))

    t0 = time.perf_counter()
    sims = [
        run_trace_case(
            dict(key=i, preset="passive", overrides=dict(op, base_frequency_hz=float(f)), duration_s=0.5, traces=False)
        )
        for i, f in enumerate(values)
    ]
    sim_s = time.perf_counter() - t0

    print(f"{'f_base':>7} {'time p-p y [um]':>16} {'HB p-p y [um]':>14} {'diff %':>7} {'settled':>8}")
    errs = []
    for f, pt, sim in zip(values, curve.points, sims):
        hb_pp = pt.solution.pp()[1]
        err = 100 * (hb_pp - sim["pp_y_m"]) / sim["pp_y_m"]
        errs.append(abs(err))
        print(f"{f:7.1f} {sim['pp_y_m'] * 1e6:16.2f} {hb_pp * 1e6:14.2f} {err:7.2f} {str(sim['settled']):>8}")
    peak = max(pt.solution.pp()[1] for pt in dense.points)
    peak2 = max(pt.solution.pp()[1] for pt in higher.points)
    print(f"max |diff| {max(errs):.2f}% (median {np.median(errs):.2f}%) over {len(values)} values, order {args.order}")
    print(
        f"curve peak: order {args.order} {peak * 1e6:.2f} um, order {args.order + 2} {peak2 * 1e6:.2f} um "
        f"({100 * (peak2 - peak) / peak:+.2f}%)"
    )
    print(
        f"wall: time simulation {sim_s:.1f} s for {len(values)} cases; harmonic balance {hb_s:.1f} s for the same "
        f"{len(values)} ({sim_s / hb_s:.0f}x), {dense_s:.1f} s for 200 points; folds (jumps) {dense.folds}"
    )


if __name__ == "__main__":
    main()
