"""The paper's Fig. 11 sweep (30 base frequencies x 3 amplitudes at 4200 rpm, plus the fixed-foundation
reference) on this machine's cores; target: at most 60 s on 2 cores.

Run: python benchmarks/bench_sweep.py [--workers 2] [--preset paper|passive]
"""

from __future__ import annotations

import argparse
import os
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))


def main():
    import numpy as np

    from rotor_core.sweep import run_sweep

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--workers", type=int, default=os.cpu_count())
    ap.add_argument("--presets", default="paper,passive")
    ap.add_argument("--duration", type=float, default=0.5)
    args = ap.parse_args()
    grid = {"base_frequency_hz": [float(f) for f in np.linspace(10, 300, 30)], "base_amplitude_m": [2e-4, 4e-4, 8e-4]}
    for preset in args.presets.split(","):
        t0 = time.perf_counter()
        res = run_sweep(
            grid, preset=preset, fixed={"speed_rpm": 4200.0}, duration_s=args.duration, workers=args.workers
        )
        wall = time.perf_counter() - t0
        st = res.columns["status"]
        steps = np.nansum(res.columns["n_steps"])
        print(
            f"Fig. 11 sweep, preset {preset}: {len(res)} cases on {args.workers} workers in {wall:.1f} s "
            f"({int((st == 'ok').sum())} ok, {int((st == 'diverged').sum())} diverged, "
            f"{int((st == 'failed').sum())} failed; {steps / 1e6:.1f} M steps, "
            f"{int(np.sum(res.columns['settled'] == 1))} settled) - target 60 s"
        )


if __name__ == "__main__":
    main()
