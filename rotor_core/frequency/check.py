"""A harmonic-balance solution checked in the time domain: Newmark runs started from its state.

:func:`perturbed_growth` (what ``frc --check`` runs) measures the growth of a small perturbation: twin runs from
the solution's state, one as it is and one perturbed, and the distance between them at every bearing (shaft
relative to outer ring) and at midspan. :func:`newmark_from` compares one run with the solution itself.

The run starts at t = 0 from the solution's displacement, velocity and acceleration of every DOF (the torus
angles all 0 there: the foundation at A sin(0), the cage at its initial angle, the unbalance along x, as the
integrator starts), with no imperfection, and the chosen node's motion is compared with the solution's along
the same trajectory. A stable solution stays: the deviation stays at the truncation error. An unstable one is
left: the deviation grows, and its growth rate is fitted (:func:`rotor_core.analysis.growth_rate`).
"""

from __future__ import annotations

import numpy as np

from .harmonic_balance import HBSolution

#: a decaying distance reaches the runs' numerical floor (measured: about 4e-13 of the orbit's p-p, the paper's
#: skew ring at 30 Hz, Rayleigh 2 %, where it decays at about -15 1/s and flattens at 2e-16 m after 1 s); the fit
#: ends before the distance falls below this share of the p-p, else it fits the floor's wander (+0.7 1/s there)
FLOOR_REL = 1e-10


def newmark_from(sol: HBSolution, duration_s: float = 0.5, node: int | None = None) -> dict:
    """{t, deviation_m, deviation_xy_m, pp_m, bounded, growth_rate_1_s, max_deviation_ratio,
    final_deviation_ratio}: the node's distance from the solution along the run (and its x, y components),
    against the solution's own p-p."""
    from ..analysis import growth_rate
    from ..integrate import Status

    p = sol.params()  # the solution's own operating point, not the HarmonicBalance's starting one
    j = p.middle_node if node is None else node
    # its own system: the base excitation and speed live in it
    sim = sol.simulation(record=[f"shaft[{j}].x", f"shaft[{j}].y"])
    _start(sim, sol)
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


def _start(sim, sol: HBSolution, offset: np.ndarray | None = None) -> None:
    """Put ``sim`` on the solution's state at t = 0 (plus ``offset`` [m] on the displacements)."""
    Z = sol.dof_harmonics()
    w = sol.lin.omegas
    sim.x = Z.real.sum(axis=0) + (0.0 if offset is None else offset)
    sim.v = (-(Z.imag * w[:, None])).sum(axis=0)
    sim.a = (-(Z.real * (w * w)[:, None])).sum(axis=0)
    r0 = sol.hb.S @ sim.x
    sim.link_history = np.vstack([r0, r0, r0])


def perturbed_growth(
    sol: HBSolution,
    duration_s: float = 2.0,
    amplitude_m: float = 1e-9,
    seed: int = 0,
    linear_limit: float = 1e-2,
    floor_rel: float = FLOOR_REL,
) -> dict:
    """The growth rate of a small perturbation of the steady state, measured by time integration.

    Two Newmark runs start on the solution's state: one as it is, one with every DOF the motion reaches offset by
    ``amplitude_m`` times a standard normal draw (``seed``; a random offset reaches every mode, where an
    antisymmetric tilt never reaches the symmetric ones of a symmetric machine) plus an antisymmetric tilt of the
    same size. Their distance (the largest over every bearing's relative x, y and the midspan x, y) follows the
    linearised dynamics about the orbit while it is small, whatever the harmonic balance's own truncation error.
    The rate is fitted to the log of its envelope (10 ms maxima) over the linear range's second half (or from the
    envelope's minimum, if later): the range runs from 0.1 s (past the initial offset's fast decay) to where the
    distance first exceeds ``linear_limit`` times the orbit's p-p (past that the growth saturates) or the run
    ends, or, for a decaying one, to where it falls below ``floor_rel`` times the p-p (past that it is round-off,
    :data:`FLOOR_REL`). Returns {growth_rate_1_s, freq_hz (the distance's dominant frequency over the fit),
    fit_from_s, fit_to_s, saturated (the limit was reached), floor_reached (the fit stopped at the floor), t,
    distance_m, pp_m, bounded, perturbation_m, seed}."""
    from ..analysis.spectrum import amplitude_spectrum
    from ..integrate import Status
    from ..simulate import imperfection_shape

    p = sol.params()
    reach = np.abs(sol.dof_harmonics()).max(axis=0) > 0  # DOFs the motion reaches (not clamped ones)
    runs = []
    for k in range(2):
        sim = sol.simulation(record="all")
        offset = None
        if k:
            rng = np.random.default_rng(seed)
            offset = amplitude_m * (rng.standard_normal(len(sim.x)) * reach + imperfection_shape(sim.system))
        _start(sim, sol, offset)
        chunks = list(sim.stream(duration_s, chunk_s=0.05))
        runs.append((np.concatenate([c.t for c in chunks]), np.vstack([c.values for c in chunks]), sim))
    (t, a, sim), (tb, b, simb) = runs
    n = min(len(t), len(tb))
    t = t[:n]
    diff = (b[:n] - a[:n]).T  # (dof, time)
    j = p.middle_node
    names = sim.dof_names
    watched = np.vstack([sol.hb.S @ diff, diff[[names.index(f"shaft[{j}].x"), names.index(f"shaft[{j}].y")]]])
    distance = np.max(np.abs(watched), axis=0)
    ref = sol.signals([f"shaft[{j}].x", f"shaft[{j}].y"], t)
    pp = float(max(np.ptp(ref[:, 0]), np.ptp(ref[:, 1]))) if len(ref) else float("nan")
    bounded = sim.status == Status.OK and simb.status == Status.OK
    width = max(1, int(round(0.01 / float(np.median(np.diff(t)))))) if n > 1 else 1
    m = n // width
    env_t = t[: m * width].reshape(m, width).mean(axis=1)
    env = distance[: m * width].reshape(m, width).max(axis=1)
    # the unperturbed run leaves an unstable orbit too (seeded by the truncation error): the linear range ends
    # when the distance reaches the limit or that run's departure from the orbit has grown tenfold past it
    own = np.max(np.abs(a[:n][:, [names.index(f"shaft[{j}].x"), names.index(f"shaft[{j}].y")]] - ref), axis=1)
    own_env = own[: m * width].reshape(m, width).max(axis=1)
    first = max(1, int(np.searchsorted(env_t, 0.1)))
    own_limit = max(linear_limit * pp, 10 * float(np.max(own_env[:first])))  # above its truncation-error level
    over = np.flatnonzero((env > linear_limit * pp) | (own_env > own_limit))
    stop = int(over[0]) if len(over) else m
    start = int(np.searchsorted(env_t, min(0.1, 0.5 * duration_s)))
    floor = np.flatnonzero(env[start:stop] < floor_rel * pp)
    if len(floor):
        stop = start + int(floor[0])
    # the second half of the linear range (where the least stable exponent has outgrown the others), or from the
    # envelope's minimum when that comes later (a growing mode seeded below the decaying ones)
    if stop - start >= 10:
        low = start + int(np.argmin(env[start:stop]))
        grows = env[stop - 1] > 3 * env[low]
        start = max(start + (stop - start) // 2, low if grows else start)
        start = min(start, stop - 5)
    rate = freq = None
    if stop - start >= 5 and np.all(env[start:stop] > 0):
        rate = float(np.polyfit(env_t[start:stop], np.log(env[start:stop]), 1)[0])
        seg = slice(start * width, stop * width)
        row = int(np.argmax(np.max(np.abs(watched[:, seg]), axis=1)))
        f, amp = amplitude_spectrum(t[seg], watched[row, seg])
        freq = float(f[1 + int(np.argmax(amp[1:]))]) if len(f) > 1 else None
    return dict(
        growth_rate_1_s=rate,
        freq_hz=freq,
        fit_from_s=float(env_t[start]) if start < m else None,
        fit_to_s=float(env_t[stop - 1]) if 0 < stop <= m else None,
        saturated=bool(len(over)),
        floor_reached=bool(len(floor)),
        t=t,
        distance_m=distance,
        pp_m=pp,
        bounded=bounded,
        perturbation_m=amplitude_m,
        seed=seed,
    )
