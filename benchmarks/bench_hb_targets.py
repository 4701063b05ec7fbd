"""Issue 36 item 4's four speed figures, measured as the command line runs them (the frc study, one core), each
printed beside its target with whether it is met:

1. the paper's 200-point curve (passive ring, 4200 rpm, A = 0.2 mm, 10-300 Hz) with its final verdicts, against
   the time simulations of the same points (the report's case runner, 0.5 s each; ``--sim-points`` of them timed
   and scaled): at least 20x faster;
2. the paper's 60-point default curve (``frc --preset paper --amplitude 2e-4 --f-base 10:300:60``: the default
   ``hill+monodromy`` verdicts) in 20 s or less;
3. the drive line (4500 rpm, 0.1 mm, 60-80 Hz) under 1 s a point with its verdict: the whole curve's seconds a
   point, and the pace after its first point (which is solved from rest);
4. a three-bearing model like the issue's fan (``tests/data/models/overhung_fan.toml``, 0.1 mm, 20-300 Hz), 57
   points in under 60 s.

The page's drive-line curve (issue 36's fifth figure) is the frequency-response view's, measured in the browser
suite, not here. Run by hand: ``python benchmarks/bench_hb_targets.py`` (about 5 minutes; ``--quick`` for fewer
points on the long sides).
"""

from __future__ import annotations

import argparse
import time


def curve(p, start: float, stop: float, n: int, stability: str) -> tuple[float, dict]:
    from rotor_core.studies import run_to_end
    from rotor_core.studies.frc import FrcSpec

    t0 = time.perf_counter()
    result = run_to_end(p, FrcSpec(start=start, stop=stop, n=n, stability=stability, checks=0))
    return time.perf_counter() - t0, result


def met(ok: bool) -> str:
    return "met" if ok else "NOT met"


def main() -> None:
    import numpy as np

    from rotor_core import RotorParams
    from rotor_core.model.resolve import bind_model
    from rotor_core.studies.paper import run_trace_case
    from rotor_core.threads import single_blas_thread

    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true", help="fewer points on the long sides (figures scaled)")
    ap.add_argument("--sim-points", type=int, default=20, help="time simulations timed for figure 1")
    args = ap.parse_args()
    single_blas_thread()

    n200 = 60 if args.quick else 200
    op = dict(speed_rpm=4200.0, base_amplitude_m=2e-4, base_frequency_hz=10.0)
    passive = RotorParams.preset("passive", **op)
    curve(passive, 10.0, 20.0, 2, "hill")  # compiled code loaded once, outside the figures
    wall, result = curve(passive, 10.0, 300.0, n200, "hill+monodromy")
    values = np.linspace(10.0, 300.0, n200)
    picks = values[:: max(1, n200 // args.sim_points)][: args.sim_points]
    t0 = time.perf_counter()
    for f in picks:
        payload = dict(key=0, preset="passive", overrides=dict(op, base_frequency_hz=float(f)), duration_s=0.5)
        run_trace_case(dict(payload, traces=False))
    sims = (time.perf_counter() - t0) * n200 / len(picks)
    ratio = sims / wall
    print(
        f"1. paper, passive ring, {n200}-point curve with its final verdicts: {wall:.1f} s; the time simulations of "
        f"the same points {sims:.1f} s (from {len(picks)}): {ratio:.1f}x (target 20x: {met(ratio >= 20)})"
    )

    paper = RotorParams.preset("paper", **op)
    wall, result = curve(paper, 10.0, 300.0, 60, "hill+monodromy")
    meta = result["meta"]
    print(
        f"2. paper's ring, the 60-point default curve: {wall:.1f} s (curve {meta['curve_s']:.1f} s, verdicts "
        f"{meta['stability_s']:.1f} s; target 20 s: {met(wall <= 20)})"
    )

    line = bind_model(RotorParams(), "tail-rotor-driveline")
    line.param.update(speed_rpm=4500.0, base_amplitude_m=1e-4)
    n_line = 3 if args.quick else 6
    t_first = []

    def seen_first(e) -> None:
        if getattr(e, "rows", None) and not t_first:
            t_first.append(time.perf_counter())

    from rotor_core.studies import run_to_end
    from rotor_core.studies.frc import FrcSpec

    t0 = time.perf_counter()
    result = run_to_end(
        line, FrcSpec(start=60.0, stop=80.0, n=n_line, stability="hill+monodromy", checks=0), on_event=seen_first
    )
    wall = time.perf_counter() - t0
    after = (t0 + wall - t_first[0]) / max(n_line - 1, 1) if t_first else float("nan")
    print(
        f"3. drive line, 60-80 Hz in {n_line} points with verdicts: {wall / n_line:.2f} s a point over the curve, "
        f"{after:.2f} s a point after the first ({t_first[0] - t0:.1f} s, solved from rest) "
        f"(target 1 s a point: {met(wall / n_line <= 1)})"
    )

    fan = bind_model(RotorParams(), "tests/data/models/overhung_fan.toml")
    fan.param.update(base_amplitude_m=1e-4)
    n_fan = 20 if args.quick else 57
    wall, result = curve(fan, 20.0, 300.0, n_fan, "hill+monodromy")
    done = sum(r["converged"] for r in result["rows"])
    scaled = wall * 57 / n_fan
    print(
        f"4. the fan (3 bearings), 20-300 Hz in {n_fan} points: {wall:.1f} s ({done} converged; 57 points: "
        f"{scaled:.1f} s; target 60 s: {met(scaled <= 60)})"
    )


if __name__ == "__main__":
    main()
