"""A harmonic-balance solution checked in the time domain: a Newmark run started from its state.

The run starts at t = 0 from the solution's displacement, velocity and acceleration of every DOF (the torus
angles all 0 there: the foundation at A sin(0), the cage at its initial angle, the unbalance along x, as the
integrator starts), with no imperfection, and the chosen node's motion is compared with the solution's along
the same trajectory. A stable solution stays: the deviation stays at the truncation error. An unstable one is
left: the deviation grows, and its growth rate is fitted (:func:`rotor_core.analysis.growth_rate`).
"""

from __future__ import annotations

import numpy as np

from .harmonic_balance import HBSolution


def newmark_from(sol: HBSolution, duration_s: float = 0.5, node: int | None = None) -> dict:
    """{t, deviation_m, deviation_xy_m, pp_m, bounded, growth_rate_1_s, max_deviation_ratio,
    final_deviation_ratio}: the node's distance from the solution along the run (and its x, y components),
    against the solution's own p-p."""
    from ..analysis import growth_rate
    from ..integrate import Status
    from ..simulate import Simulation

    hb = sol.hb
    p = sol.params()  # the solution's own operating point, not the HarmonicBalance's starting one
    j = p.middle_node if node is None else node
    # its own system: the base excitation and speed live in it
    sim = Simulation(p, record=[f"shaft[{j}].x", f"shaft[{j}].y"])
    Z = sol.dof_harmonics()  # (n_h, n_dof): x(t) = Re(Z e^{i w t})
    w = sol.lin.omegas
    sim.x = Z.real.sum(axis=0)
    sim.v = (-(Z.imag * w[:, None])).sum(axis=0)
    sim.a = (-(Z.real * (w * w)[:, None])).sum(axis=0)
    r0 = hb.S @ sim.x
    sim.link_history = np.vstack([r0, r0, r0])
    chunks = list(sim.stream(duration_s, chunk_s=0.05))
    t = np.concatenate([c.t for c in chunks]) if chunks else np.zeros(0)
    xy = np.vstack([c.values for c in chunks]) if chunks else np.zeros((0, 2))
    ref = sol.signals([f"shaft[{j}].x", f"shaft[{j}].y"], t)
    dev_xy = xy - ref
    dev = np.hypot(*dev_xy.T)
    pp = float(max(np.ptp(ref[:, 0]), np.ptp(ref[:, 1]))) if len(ref) else float("nan")
    bounded = sim.status == Status.OK
    rate = growth_rate(t, dev) if len(t) > 64 else None
    return dict(
        t=t,
        deviation_m=dev,
        deviation_xy_m=dev_xy,
        pp_m=pp,
        bounded=bounded,
        growth_rate_1_s=rate,
        max_deviation_ratio=float(np.max(dev) / pp) if len(dev) and pp > 0 else float("nan"),
        final_deviation_ratio=float(np.max(dev[-len(dev) // 5 :]) / pp) if len(dev) and pp > 0 else float("nan"),
    )
