"""Bifurcation diagram over f_base: each steady run's Poincare samples (once per base period) stacked against
f_base, each run classified by :func:`rotor_core.analysis.classify` (periodic with its period, quasi-periodic,
chaotic) or reported as diverged with its growth rate. What the paper calls "chaotic" by eye, tested.

The cases of the bifurcation study (:mod:`rotor_core.studies.bifurcation`), which runs them:

>>> from rotor_core import RotorParams
>>> from rotor_core.studies import run_to_end, study_spec
>>> p = RotorParams.preset("passive", base_amplitude_m=2e-4)
>>> d = run_to_end(p, study_spec("bifurcation", 112.0, 112.0, 1, duration_s=1.0))
>>> d["rows"][0]["kind"], d["rows"][0]["period"]   # f_vc = 224 Hz = 2 f_base: period 1
('periodic', 1)
"""

from __future__ import annotations

import numpy as np

from .params import RotorParams


def run_poincare_case(payload: dict) -> dict:
    """One steady run at one f_base (picklable, for the worker pool): its Poincare section and its kind."""
    from .analysis import classify, poincare_samples, steady_state
    from .simulate import Simulation
    from .threads import single_blas_thread

    single_blas_thread()
    p = RotorParams(**payload["values"])
    node = p.middle_node if payload.get("node") is None else payload["node"]
    out = dict(f_base_hz=p.base_frequency_hz)
    try:
        motion = None
        if payload.get("motion"):  # a foundation motion on top of the swept sine (rotor_core.environment)
            from .environment import study_motion

            motion = study_motion(payload["motion"], p, payload["duration_s"], "bifurcation", steady=True)
        sim = Simulation(p, node=node, base_motion=motion)
        r = sim.run(duration_s=payload["duration_s"], max_discard_s=payload.get("max_discard_s", 8.0))
    except ValueError as e:
        return dict(out, kind="failed", error=str(e), diverged=False)
    st = steady_state(r)
    if not r.diverged:
        x, y = r.orbit()
        t = r.t
        px, py = poincare_samples(t, x, y, p.base_frequency_hz)
        scale = max(st.pp_x_m, st.pp_y_m, 1e-3 * p.clearance_m)
        kind = classify(px, py, scale=scale)
        if kind["kind"] == "too short" and kind.get("needed"):
            # not periodic: record enough base periods for the 0-1 test (a short record fakes chaos)
            more = sim.advance_time((kind["needed"] - len(px) + 2) / p.base_frequency_hz)
            if not sim.finished_badly:
                t = np.concatenate([t, more.t])
                x = np.concatenate([x, more.values[:, 0]])
                y = np.concatenate([y, more.values[:, 1]])
                px, py = poincare_samples(t, x, y, p.base_frequency_hz)
                kind = classify(px, py, scale=scale)
    if r.diverged or sim.finished_badly:
        return dict(
            out,
            kind="diverged",
            diverged=True,
            diverged_at_s=r.diverged_at_s if r.diverged else sim.failed_at_s,
            growth_rate_1_s=st.growth_rate_1_s,
            growth_frequency_hz=st.growth_frequency_hz,
            period=None,
            k_01=None,
            poincare_x_m=[],
            poincare_y_m=[],
        )
    return dict(
        out,
        **kind,
        diverged=False,
        settled=r.settled,
        record_s=float(t[-1] - t[0]),
        pp_x_m=st.pp_x_m,
        pp_y_m=st.pp_y_m,
        poincare_x_m=px.tolist(),
        poincare_y_m=py.tolist(),
    )


def poincare_payloads(
    p: RotorParams,
    f_base_hz: list[float],
    duration_s: float,
    node: int | None = None,
    max_discard_s: float = 8.0,
    motion: dict | None = None,
) -> list[dict]:
    """One :func:`run_poincare_case` payload per f_base, the rest of ``p`` as it is; ``motion``: a foundation
    motion described as :func:`rotor_core.environment.motion_from_spec` takes it, on top of the swept sine."""
    return [
        dict(
            values=dict(p.values(), base_frequency_hz=float(f)),
            duration_s=duration_s,
            node=node,
            max_discard_s=max_discard_s,
            **({"motion": dict(motion)} if motion else {}),
        )
        for f in f_base_hz
    ]
