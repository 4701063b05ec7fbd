"""Stability verdicts against perturbed time runs, case by case (issue 19's "done when").

For each case: the harmonic-balance steady state (natural continuation onto the value, the frc study's way), its
verdict by the frc default (``hill+monodromy``: the monodromy matrix where the base frequencies have a short
common period, Hill's method on the torus elsewhere; where the twin runs below contradict Hill's verdict, the
orbit's Lyapunov exponent, as ``frc --check`` does) and by Hill's method alone at its default orders, beside
the growth rate of a 1 nm random perturbation between twin Newmark runs from that state
(``frequency.check.perturbed_growth``, 2 s, seed 0). Printed per case: both verdicts' rates, the runs' rate and
frequency, whether the default's sign agrees with the runs, and, where either grows faster than 2 1/s, the
default's rate error against them; where the point is periodic but its monodromy was above the default's step
cap, that monodromy too. The cases are the issue's (the paper's skew ring at Rayleigh 1 % and 2 %;
the passive ring with unbalance over speed; f_base = f_vc / 2) and the drive-line model's 60 Hz point, where
the ladder does not settle.

Run by hand: ``python benchmarks/bench_verdicts.py`` (about 3 minutes on one core; ``--only NAME`` for some).
"""

from __future__ import annotations

import argparse
import time


def cases() -> dict:
    """name -> (RotorParams keywords, the swept variable, its value)."""
    skew = dict(speed_rpm=4200.0, base_amplitude_m=2e-4, imperfection_m=0.0)
    out = {}
    for xi, freqs in ((0.01, (10.0, 80.0, 150.0)), (0.02, (30.0, 100.0, 150.0, 250.0))):
        for f in freqs:
            out[f"skew ring, Rayleigh {xi:.0%}, {f:g} Hz"] = (
                dict(skew, preset="paper", rayleigh_xi1=xi, rayleigh_xi2=xi),
                "f_base",
                f,
            )
    out["skew ring, Rayleigh 1%, 112 Hz (f_vc / 2)"] = (dict(skew, preset="paper"), "f_base", 112.0)
    out["passive ring, 0.5 mm, 100 Hz"] = (dict(skew, preset="passive", base_amplitude_m=5e-4), "f_base", 100.0)
    for rpm in (1900.0, 2000.0, 2100.0):
        out[f"passive ring, unbalance 1e-5 kg m, {rpm:g} rpm"] = (
            dict(preset="passive", speed_rpm=rpm, unbalance_kgm=1e-5, base_amplitude_m=0.0),
            "speed",
            rpm,
        )
    out["drive line, 4500 rpm, 0.1 mm, 60 Hz"] = (
        dict(model="tail-rotor-driveline", speed_rpm=4500.0, base_amplitude_m=1e-4),
        "f_base",
        60.0,
    )
    return out


def main() -> None:
    from rotor_core import RotorParams
    from rotor_core.frequency import HarmonicBalance, hill_stability
    from rotor_core.frequency.check import perturbed_growth
    from rotor_core.frequency.continuation import stability, sweep
    from rotor_core.frequency.shooting import lyapunov_stability, monodromy_stability
    from rotor_core.model.resolve import bind_model
    from rotor_core.threads import single_blas_thread

    ap = argparse.ArgumentParser()
    ap.add_argument("--only", help="cases whose name contains this")
    ap.add_argument("--duration", type=float, default=2.0, help="the twin runs' length [s]")
    args = ap.parse_args()
    single_blas_thread()
    signs, rates, n = 0, [], 0
    for name, (kw, variable, value) in cases().items():
        if args.only and args.only not in name:
            continue
        kw = dict(kw)
        preset, model = kw.pop("preset", None), kw.pop("model", None)
        if model:
            p = bind_model(RotorParams(), model)
            p.param.update(**kw)
        else:
            p = RotorParams.preset(preset, **kw)
        if variable == "f_base":
            p = RotorParams(**dict(p.values(), base_frequency_hz=value))
        t0 = time.perf_counter()
        sol = sweep(HarmonicBalance(p), variable, [value]).points[-1].solution
        if not sol.converged:
            print(f"{name}: the harmonic balance did not converge")
            continue
        t1 = time.perf_counter()
        st = stability(sol, "hill+monodromy")
        t2 = time.perf_counter()
        hill = st.get("hill") or hill_stability(sol)
        run = perturbed_growth(sol, duration_s=args.duration, amplitude_m=1e-9, seed=0)
        rate = run["growth_rate_1_s"]
        by = "monodromy" if st["method"] == "monodromy" else "Hill"
        if rate is not None and st["method"] != "monodromy" and (rate > 0) == bool(st["stable"]):
            # frc's default with its check: runs that contradict Hill call for the orbit's Lyapunov exponent
            t3 = time.perf_counter()
            ly = lyapunov_stability(sol)
            if ly["stable"] is not None:
                st, by = ly, f"Lyapunov, called by the runs, {time.perf_counter() - t3:.1f} s; Hill beside"
                t2 += time.perf_counter() - t3
        line = (
            f"{name}: default ({by}, {t2 - t1:.1f} s) {'stable' if st['stable'] else 'UNSTABLE'} "
            f"{st['growth_rate_1_s']:+.3g} 1/s; Hill alone {hill['growth_rate_1_s']:+.3g} 1/s at "
            f"{hill['mode_hz']:.4g} Hz; twin runs "
        )
        if rate is None:
            print(line + "no fit")
            continue
        n += 1
        agree = (rate > 0) == (not st["stable"])
        signs += agree
        line += f"{rate:+.3g} 1/s at {run['freq_hz']:.4g} Hz; sign {'agrees' if agree else 'DIFFERS'}"
        if max(rate, st["growth_rate_1_s"]) > 2.0:  # either grows faster than 2 1/s: the rates are compared
            err = st["growth_rate_1_s"] / rate - 1.0
            rates.append(abs(err))
            line += f", rate {err:+.1%}"
        print(line + f" ({time.perf_counter() - t0:.1f} s in all)", flush=True)
        reason = (st.get("monodromy") or {}).get("reason", "")
        if "allowed here" in reason:  # periodic, but above the default's step cap: the monodromy beside, uncapped
            t3 = time.perf_counter()
            m = monodromy_stability(sol)
            print(
                f"    its monodromy (not the default: {reason.split(', above')[0]}): {m['growth_rate_1_s']:+.3g} 1/s "
                f"(half steps {m['growth_rate_half_steps_1_s']:+.3g}), {time.perf_counter() - t3:.1f} s",
                flush=True,
            )
    if n:
        print(
            f"{signs} of {n} signs agree; of the {len(rates)} where either grows faster than 2 1/s, "
            f"{sum(r <= 0.15 for r in rates)} within 15 % in rate" + (f" (worst {max(rates):.1%})" if rates else "")
        )


if __name__ == "__main__":
    main()
