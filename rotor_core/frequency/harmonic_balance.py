"""Multi-frequency harmonic balance of the coupled model, condensed onto its nonlinear link coordinates.

The equations of motion are ``M x'' + (C + Omega G) x' + K x = F(t) + S^T g(S x, t)``: everything linear
(shaft, rings, including the skew ring's circulatory stiffness and the hysteretic ring's massless internal
nodes, supports, bearing damping) is in M, C, G, K; the nonlinear links g (the Hertzian bearings with their
clearance and varying compliance, or any other law) act on the link coordinates u = S x. At a harmonic of
frequency w the linear part is exact: ``X = D(w)^-1 (F + S^T G)`` with ``D(w) = K - w^2 M + i w (C + Omega
G)``, so ``U = U_lin + R G`` with ``R = S D^-1 S^T`` (a few-by-few matrix per harmonic) and ``U_lin = S D^-1 F``.
The unknowns are the harmonics of u alone (4 coordinates for the two bearings); the link force's harmonics G
come from the alternating frequency-time scheme: u on the torus grid (:class:`~.lattice.Lattice`), the
compiled link law evaluated at each grid point (the same law the time integrator calls), and the projection
back. Newton on ``r(U) = U - U_lin - R G(U)`` with the exact Jacobian (the law's tangent through the same
transforms).

The torus angles: theta_base = 2 pi f_base t (the foundation moves as A sin(theta_base)), theta_vc = 2 pi
f_vc t (the cage has turned by theta_vc / N_balls from its initial angle), theta_rot = 2 pi f_rot t (the
unbalance), each present only when its excitation is. A link law sees the shaft angle theta_vc / B_N (it
depends on the cage position only); its time argument is 0 (the laws here do not use it).

Complex convention: a real coordinate ``a cos(w t) + b sin(w t)`` is ``Re(Z e^{i w t})`` with Z = a - i b.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np
import scipy.linalg
import scipy.linalg.lapack

from ..params import RotorParams
from .lattice import Lattice

_gbsv = scipy.linalg.lapack.zgbsv


def default_orders(names: list[str]) -> dict:
    """The lattice orders used when none are given, per frequency present.

    f_base with f_vc (the paper's frequency responses): 16 and 4. The bearing closes once per f_base cycle, so
    f_base's harmonics up to about the 12th carry the response of the 2 kHz shaft modes, while the VC
    modulation needs few sidebands; at 4200 rpm, A = 0.2 mm this puts the midspan p-p within 1 % of the time
    simulation where |k|_1 <= 6 was 2.6 % off (benchmarks/bench_frc.py). The others, not measured to that
    standard, keep the Newton problem near the same size: f_vc alone 8; f_vc with f_rot 4 and 8; all three 8,
    2 and 4."""
    tones = [n for n in names if is_tone(n)]
    if tones:  # foundation tones beside the sine: each its own dimension, few harmonics (not measured to the
        # paper's standard); alone, the first closes the clearance once a cycle as f_base does
        rest = default_orders([n for n in names if not is_tone(n)])
        each = 2 if "f_base" in names else 8
        return {n: rest[n] if n in rest else each for n in names}
    present = set(names)
    if present == {"f_base", "f_vc"}:
        table = {"f_base": 16, "f_vc": 4}
    elif present == {"f_vc"}:
        table = {"f_vc": 8}
    elif present == {"f_vc", "f_rot"}:
        table = {"f_vc": 4, "f_rot": 8}
    else:
        table = {"f_base": 8, "f_vc": 2, "f_rot": 4}
    return {n: table[n] for n in names}


#: the longest common period [s] over which a solution with foundation tones takes its p-p along the time
#: trajectory (HBSolution._trajectory_pp); beyond it the torus's
TRAJECTORY_PERIOD_S = 2.0


def tone_name(i: int) -> str:
    """The lattice's name of the foundation's ``i``-th fixed tone (0-based): f_t1, f_t2, ..."""
    return f"f_t{i + 1}"


def is_tone(name: str) -> bool:
    return name.startswith("f_t") and name[3:].isdigit()


#: the highest harmonic of a shared fundamental a foundation tone is put at (tones at 21.6 and 43.2 Hz: one
#: dimension at 21.6 Hz, harmonics 1 and 2); tones with no such fundamental take a dimension each
MAX_TONE_HARMONIC = 8


def tone_groups(tones) -> list[tuple[float, list]]:
    """The foundation tones as lattice dimensions: ``[(fundamental [Hz], [(tone, harmonic), ...]), ...]``,
    tones whose frequencies are whole multiples (up to :data:`MAX_TONE_HARMONIC`) of one fundamental sharing its
    dimension (a periodic set of tones is one dimension; each incommensurate one adds one: a quasi-periodic
    lattice). Every dimension is a torus angle, so the shared fundamental costs one grid axis, not one per tone
    (two tones of a 5-dimensional lattice on a rotor with unbalance needed 2 GB)."""
    from .lattice import common_period

    groups: list[list] = []
    for tone in sorted(tones, key=lambda t: t.frequency_hz):
        for g in groups:
            freqs = [t.frequency_hz for t in g] + [tone.frequency_hz]
            period = common_period(freqs, 1e3)
            if period is not None and max(f * period for f in freqs) <= MAX_TONE_HARMONIC + 1e-9:
                g.append(tone)
                break
        else:
            groups.append([tone])
    out = []
    for g in groups:
        period = common_period([t.frequency_hz for t in g], 1e3)
        out.append((1.0 / period, [(t, int(round(t.frequency_hz * period))) for t in g]))
    return out


@dataclass
class LinearParts:
    """The linear model at one operating point, per harmonic: how the links' forces and the loads move the
    link coordinates, and (for reconstruction) every DOF."""

    omegas: np.ndarray  # (n_h,) harmonic angular frequencies [rad/s]
    R: np.ndarray  # (n_h, n_u, n_u) complex: link coordinates per unit link force
    U_lin: np.ndarray  # (n_h, n_u) complex: link coordinates from the loads alone
    X_F: np.ndarray  # (n_h, n_dof) complex: every DOF from the loads alone
    X_S: np.ndarray  # (n_h, n_dof, n_u) complex: every DOF per unit link force
    L: tuple  # R acting on real coefficients, per coefficient (see HarmonicBalance._real_operator)
    L_inv: tuple  # R^-1 likewise (Newton's matrix is formed as L^-1 - dG: no product with L)
    c_lin: np.ndarray  # (n_u n_c,) real: U_lin as real coefficients
    base_hz: np.ndarray  # the lattice's base frequencies at this point [Hz]
    speed_rpm: float
    amplitude_m: float


def past(deadline) -> bool:
    """Whether work given ``deadline`` must end now: a ``time.perf_counter()`` instant, a callable that says
    so (a budget or a caller's Stop), or None (never)."""
    if deadline is None:
        return False
    if callable(deadline):
        return bool(deadline())
    return time.perf_counter() > deadline


#: the harmonic balance refuses a lattice whose arrays would take more than this (before allocating any)
MAX_MEMORY_BYTES = 4 * 2**30


def memory_estimate_bytes(n_harmonics: int, n_frequencies: int, n_unknowns: int, grid_points: int = 0) -> float:
    """The largest arrays of a harmonic balance, in bytes: the harmonic pair tables (k_p - k_q and k_p + k_q,
    made with n_frequencies int64 components each), Newton's dense real matrix over the bearing coordinates'
    harmonics (a few copies: the matrix, its factors, the Jacobian) and the torus grid's: the basis and the
    projection (grid points x coefficients each) and the links' forces and tangents at every grid point."""
    pairs = n_harmonics**2 * (2 * n_frequencies * 8 + 2 * 8)
    newton = 3 * (2 * n_harmonics * n_unknowns) ** 2 * 8
    grid = grid_points * (2 * (2 * n_harmonics - 1) + 4 * n_unknowns * (n_unknowns + 1)) * 8
    return float(pairs + newton + grid)


class HarmonicBalance:
    """The model ``p`` in the frequency domain at its operating point (speed, base excitation, unbalance).

    The frequencies present: f_base when A > 0, one per foundation tone in ``tones`` (fixed tones riding on the
    sine: BaseTone, named f_t1, f_t2, ...; each a dimension of the torus, so any set of tones is a lattice, periodic
    or quasi-periodic), f_vc always, f_rot when there is unbalance. ``orders``: the
    truncation per frequency (``{"f_base": 16, "f_vc": 4}``: sum_j |k_j| / H_j <= 1, see :mod:`.lattice`);
    ``order``: one order for every frequency not in ``orders`` (|k|_1 <= order); with neither,
    :func:`default_orders`. ``points``: torus grid points per dimension.
    """

    def __init__(
        self,
        p: RotorParams,
        order: int | None = None,
        points: int | None = None,
        system=None,
        orders: dict | None = None,
        tones: tuple = (),
    ) -> None:
        from ..assembly import build_system
        from ..elements.protocol import stacked_data

        self.p = p
        self.system = s = system or build_system(p)
        self.tones = tuple(t for t in tones if t.amplitude_m > 0)
        self.tone_groups = tone_groups(self.tones)
        self.names = ["f_base"] if p.base_amplitude_m > 0 else []
        self.names += [tone_name(i) for i in range(len(self.tone_groups))]
        self.names.append("f_vc")
        if p.unbalance_kgm > 0:
            self.names.append("f_rot")
        # orders of frequencies this one does not have are ignored (a fixed-foundation reference takes a curve's)
        orders = dict(orders or {})
        unknown = {n for n in orders if n not in ("f_base", "f_vc", "f_rot") and not is_tone(n)}
        if unknown:
            raise ValueError(
                f"orders: frequencies are f_base, f_t1.. (tones), f_vc and f_rot, got {', '.join(sorted(unknown))}"
            )
        fallback = default_orders(self.names) if order is None else dict.fromkeys(self.names, order)
        for i, (_, members) in enumerate(self.tone_groups):  # a dimension holds its tones' highest harmonic
            fallback[tone_name(i)] = max(fallback[tone_name(i)], max(n for _, n in members))
        self.orders = {n: int(orders.get(n, fallback[n])) for n in self.names}
        for i, (f0, members) in enumerate(self.tone_groups):
            top = max(n for _, n in members)
            if self.orders[tone_name(i)] < top:
                raise ValueError(
                    f"orders: {tone_name(i)} (fundamental {f0:g} Hz) holds a tone at its harmonic {top}; its order "
                    f"must be at least {top}, got {self.orders[tone_name(i)]}"
                )
        self.lattice = Lattice(len(self.names), tuple(self.orders.values()), points)
        ks = self.lattice.ks
        need = memory_estimate_bytes(len(ks), len(self.names), s.selection.shape[0], int(np.prod(self.lattice.shape)))
        if need > MAX_MEMORY_BYTES:
            grid = "x".join(map(str, self.lattice.shape))
            raise ValueError(
                f"harmonics: orders {self.orders} give {len(ks):,} harmonics on a {grid} grid, about "
                f"{need / 2**30:.3g} GiB for the harmonic balance (at most {MAX_MEMORY_BYTES / 2**30:g} GiB); use "
                "lower orders or fewer incommensurate frequencies"
            )
        self._i_minus = self.lattice.index(ks[:, None, :] - ks[None, :, :])  # k_p - k_q
        self._i_plus = self.lattice.index(ks[:, None, :] + ks[None, :, :])  # k_p + k_q
        n_h = len(ks)
        self._pair = np.concatenate([[0], n_h + np.arange(n_h - 1), np.arange(1, n_h)])  # a_k <-> b_k
        self.S = s.selection
        self.n_u = self.S.shape[0]
        if self.n_u == 0:
            from ..params import ModelError

            raise ModelError(
                "harmonic balance: the model has no nonlinear bearing to condense onto (its bearings are all linear); "
                "its steady response is linear: use simulate, or modes for its frequencies"
            )
        self.gamma = self.lattice.basis()
        self.proj = self.lattice.projection()
        self.shaft_angles = self.shaft_angles_on(self.lattice)
        self.groups = s.links.compiled_groups()
        self.law_params, self.law_work = stacked_data(self.groups)
        # the DOF matrices are banded in the chain's DOF order
        N = s.circulatory if s.circulatory is not None else 0.0
        self._bw = _half_bandwidth(s.mass + s.damping + s.gyroscopic + s.stiffness + np.abs(N) + self.S.T @ self.S)
        # Without its bearings the shaft floats (K is singular at the mean harmonic): a reference stiffness
        # k_ref on the link coordinates goes into D and comes back out of the link force, g~ = g + k_ref u,
        # an exact rewriting. k_ref: the stiffest direction of the links' tangent at static equilibrium,
        # averaged over their period (the clearance-closed bearing stiffness of modal.closed_clearance_modes).
        from ..statics import static_equilibrium

        has_shaft = any(n.startswith("shaft[") for n in s.dofs.names)
        self.static = static_equilibrium(s) if has_shaft else None  # (a bare test system: start from rest)
        self.r_static = self.S @ self.static.displacement if has_shaft else np.zeros(self.n_u)
        T = s.links.tangent(self.r_static, 0.0, 0.0, averaged=True)
        k = float(np.max(np.linalg.eigvalsh(0.5 * (T + T.T)))) if T.size else 0.0
        self.k_ref = max(k, 1.0) * np.eye(self.n_u)
        self.K_ref = s.stiffness + self.S.T @ self.k_ref @ self.S
        # K_ref, M, C, G in banded storage, once: D(w) for each harmonic is a sum of them (and N, rotating
        # damping's circulatory part, where the model has one: K + Omega N)
        self._banded = [_bands(X, self._bw) for X in (self.K_ref, s.mass, s.damping, s.gyroscopic)]
        self._circulatory_band = None if s.circulatory is None else _bands(s.circulatory, self._bw)
        self._solved = None  # (frequencies and speed, the solves there): see linear_parts

    # ------------------------------------------------------------------ the operating point
    def base_hz(self, f_base_hz: float | None = None, speed_rpm: float | None = None) -> np.ndarray:
        p = self.p
        f_rot = (p.speed_rpm if speed_rpm is None else speed_rpm) / 60.0
        freq = {"f_base": p.base_frequency_hz if f_base_hz is None else f_base_hz, "f_vc": p.b_n_used * f_rot}
        freq["f_rot"] = f_rot
        freq.update({tone_name(i): f0 for i, (f0, _) in enumerate(self.tone_groups)})
        return np.array([freq[n] for n in self.names])

    def motion(self):
        """The foundation tones beside the sine as a BaseMotion (None without), for the time runs that check
        or test a solution: the same motion, the sine added by the run's parameters."""
        from ..base_motion import tones_motion

        return tones_motion(self.tones) if self.tones else None

    def linear_parts(
        self, f_base_hz: float | None = None, amplitude_m: float | None = None, speed_rpm: float | None = None
    ) -> LinearParts:
        """D(w)^-1 applied to the loads and to S^T at every harmonic (banded complex solves).

        The loads are affine in the base amplitude A (gravity and unbalance, plus A times the foundation's
        forcing) and D(w) does not depend on it, so the solves at one set of frequencies and speed are kept
        (the latest) and a call at another A only recombines them: a continuation in A, or the finite
        difference in A of its Jacobian, costs no solve."""
        p = self.p
        base = self.base_hz(f_base_hz, speed_rpm)
        rpm = float(p.speed_rpm if speed_rpm is None else speed_rpm)
        A = p.base_amplitude_m if amplitude_m is None else amplitude_m
        key = (tuple(float(b) for b in base), rpm)
        if self._solved is None or self._solved[0] != key:
            self._solved = (key, self._solve_parts(base, rpm))
        omegas, X_F0, X_F1, X_S, R, L, L_inv = self._solved[1]
        X_F = X_F0 + A * X_F1 if A else X_F0
        U_lin = X_F @ self.S.T
        return LinearParts(omegas, R, U_lin, X_F, X_S, L, L_inv, self._real_vector(U_lin), base, rpm, float(A))

    def _solve_parts(self, base: np.ndarray, rpm: float) -> tuple:
        """The solves behind :meth:`linear_parts` at the base frequencies ``base`` and speed ``rpm``."""
        s = self.system
        omegas = 2 * np.pi * self.lattice.frequencies(base)
        spin = 2 * np.pi * rpm / 60.0
        at_rest = self._loads(base, 0.0, spin)
        per_metre = self._loads(base, 1.0, spin) - at_rest  # the foundation's forcing per metre of amplitude
        n, n_u, n_h = s.n_dof, self.n_u, self.lattice.n_harmonics
        X_F0 = np.empty((n_h, n), complex)
        X_F1 = np.empty((n_h, n), complex)
        X_S = np.empty((n_h, n, n_u), complex)
        rhs = np.hstack([np.zeros((n, 2)), self.S.T]).astype(complex)
        bw = self._bw
        Kb, Mb, Cb, Gb = self._banded
        if self._circulatory_band is not None:
            Kb = Kb + spin * self._circulatory_band
        CGb = Cb + spin * Gb
        ab = np.zeros((3 * bw + 1, n), complex)  # LAPACK gbsv's storage: bw extra rows for the pivoting
        band = ab[bw:]
        for h, w in enumerate(omegas):
            np.multiply(Mb, -w * w, out=band.real)  # D(w) = K + Omega N - w^2 M + i w (C + Omega G), in place
            band.real += Kb
            np.multiply(CGb, w, out=band.imag)
            rhs[:, 0] = at_rest[h]
            rhs[:, 1] = per_metre[h]
            _, _, sol, info = _gbsv(bw, bw, ab, rhs, overwrite_ab=True)
            if info != 0:
                raise np.linalg.LinAlgError(f"harmonic balance: D(w) singular at {w / (2 * np.pi):.6g} Hz")
            X_F0[h], X_F1[h], X_S[h] = sol[:, 0], sol[:, 1], sol[:, 2:]
        R = self.S @ X_S  # (n_h, n_u, n_u), one batched product
        return omegas, X_F0, X_F1, X_S, R, self._real_operator(R), self._real_operator(np.linalg.inv(R))

    def _loads(self, base: np.ndarray, A: float, spin: float) -> np.ndarray:
        """(n_h, n_dof) complex load amplitudes: gravity at the mean, the foundation forcing k y_s + c y_s' at
        f_base (y_s = A sin), the unbalance at f_rot."""
        s = self.system
        ks = self.lattice.ks
        out = np.zeros((len(ks), s.n_dof), complex)
        out[0] = s.gravity_load
        if "f_base" in self.names and A > 0:
            from ..excitation import BaseExcitation

            h = _unit(ks, self.names.index("f_base"))
            motion = BaseExcitation(A, float(base[self.names.index("f_base")]), self.p.base_direction)
            for name, sin_c, cos_c in s.base_load(motion):  # k y_s + c y_s' for y_s = A sin
                out[h, s.dofs.index(name)] += cos_c - 1j * sin_c
        for i, (_, members) in enumerate(self.tone_groups):  # fixed: in every A's loads (the per-metre part is
            from ..excitation import BaseExcitation  # the sine's)

            for tone, n in members:
                h = _unit(ks, self.names.index(tone_name(i)), n)
                turn = np.exp(1j * np.deg2rad(tone.phase_deg))  # u_b = a sin(n theta + phase)
                unit = BaseExcitation(tone.amplitude_m, tone.frequency_hz, tone.direction)
                for name, sin_c, cos_c in s.base_load(unit):
                    out[h, s.dofs.index(name)] += (cos_c - 1j * sin_c) * turn
        if "f_rot" in self.names:
            h = _unit(ks, self.names.index("f_rot"))
            ix, iy = s.unbalance_dofs()
            u = s.unbalance_kgm * spin * spin
            out[h, ix] += u  # U w^2 cos(theta)
            out[h, iy] += -1j * u  # U w^2 sin(theta)
        return out

    def fine_basis(self, max_samples: int = 1 << 13) -> np.ndarray:
        """The lattice's basis on a torus grid twice as fine as the AFT grid in each dimension (at most
        ``max_samples`` points), for maxima and minima: a harmonic sampled there loses at most 1 - cos(pi H_j /
        (2 points_j)) of its amplitude at its peak, 3e-4 for the fundamental, 8% of the (small) highest one.
        :meth:`HBSolution.pp` polishes the extremes it finds."""
        if getattr(self, "_fine", None) is None:
            shape = np.array(self.lattice.shape) * 2
            while np.prod(shape) > max_samples:
                shape = np.maximum(shape // 2, 8)
            axes = [2 * np.pi * np.arange(n) / n for n in shape]
            grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, len(shape))
            self._fine, self._fine_angles = self.lattice.basis(grid), grid
        return self._fine

    # ------------------------------------------------------------------ real coefficients
    def _real_vector(self, Z: np.ndarray) -> np.ndarray:
        """(n_h, n_u) complex -> (n_u, n_c) real [a_0, a_k..., b_k...] flattened coordinate by coordinate."""
        a = Z.real
        b = -Z.imag[1:]
        return np.concatenate([a, b], axis=0).T.reshape(-1)

    def _complex(self, c: np.ndarray) -> np.ndarray:
        """Inverse of :meth:`_real_vector`: (n_h, n_u) complex."""
        n_h = self.lattice.n_harmonics
        C = c.reshape(self.n_u, -1).T
        Z = C[:n_h].astype(complex)
        Z[1:] -= 1j * C[n_h:]
        return Z

    def _real_operator(self, R: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Z -> R Z on real coefficient vectors, per coefficient a: ``(L c)_a = L_same[a] c_a + L_pair[a]
        c_pair(a)`` (the cos and sin coefficients of one harmonic mix; harmonics do not)."""
        n_h = self.lattice.n_harmonics
        ia, ib = np.arange(1, n_h), n_h + np.arange(n_h - 1)
        al, be = R.real, R.imag
        same = np.concatenate([al, al[1:]])  # (n_c, n_u, n_u)
        # (al + i be)(a - i b) = (al a + be b) - i (al b - be a)
        pair = np.zeros_like(same)
        pair[ia], pair[ib] = be[1:], -be[1:]
        return same, pair

    def _apply_L(self, lin: LinearParts, X: np.ndarray, L: tuple | None = None) -> np.ndarray:
        """The linear map L (link coordinates per unit link force, real coefficients), or another of its form
        (``L``: ``lin.L_inv``), on a vector or the columns of a matrix, harmonic by harmonic."""
        n_u, n_c = self.n_u, self.lattice.n_coefficients
        same, pair = lin.L if L is None else L
        Xr = X.reshape(n_u, n_c, -1).transpose(1, 0, 2)  # (n_c, n_u, columns)
        out = same @ Xr + pair @ Xr[self._pair]
        return out.transpose(1, 0, 2).reshape(X.shape)

    def _newton_matrix(self, c: np.ndarray, lin: LinearParts) -> tuple[np.ndarray, tuple]:
        """r at c and the LU factors of L^-1 dr/dc = L^-1 - dG (Newton's step solves it against L^-1 r; forming
        it needs no product with L)."""
        G, dG = self.link_forces(c, True)
        r = c - lin.c_lin - self._apply_L(lin, G)
        n_u, n_c = self.n_u, self.lattice.n_coefficients
        # L^-1 as a matrix: its per-coefficient blocks placed on the diagonal and the cos/sin pairs
        A = -dG.reshape(n_u, n_c, n_u, n_c)
        same, pair = lin.L_inv
        a = np.arange(n_c)
        A[:, a, :, a] += same
        A[:, a, :, self._pair] += pair
        return r, scipy.linalg.lu_factor(A.reshape(n_u * n_c, n_u * n_c), check_finite=False)

    # ------------------------------------------------------------------ the nonlinear part
    def shaft_angles_on(self, lattice: Lattice) -> np.ndarray:
        """The shaft angle [rad] at each point of ``lattice``'s grid (same frequencies as this one's): the cage,
        which the bearing law reads, is at theta_vc / N_balls."""
        return lattice.grid()[:, self.names.index("f_vc")] / self.p.b_n_used

    def grid_forces(self, u: np.ndarray, shaft_angles: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """g(u) and dg/du at every grid point (rows of ``u``, link coordinates [m]; ``shaft_angles`` theirs,
        default this lattice's grid), by the links' compiled laws: the same binding the time integrator calls
        (:mod:`rotor_core.elements.compiled`)."""
        from ..elements.compiled import bind, evaluator_for

        m, n_u = u.shape[0], self.n_u
        g = np.zeros((m, n_u))
        dg = np.zeros((m, n_u, n_u))
        angles = self.shaft_angles if shaft_angles is None else shaft_angles
        evaluate = evaluator_for(bind(self.groups))
        evaluate(np.ascontiguousarray(u), np.ascontiguousarray(angles), self.law_params, self.law_work, g, dg)
        return g, dg

    def link_forces(self, c: np.ndarray, jacobian: bool = True) -> tuple[np.ndarray, np.ndarray | None]:
        """Harmonics of g(u) (real coefficients) and, if asked, their derivative by the coefficients of u."""
        n_u, n_c = self.n_u, self.lattice.n_coefficients
        u = self.gamma @ c.reshape(n_u, n_c).T  # (grid, n_u)
        g, dg = self.grid_forces(u)
        g += u @ self.k_ref.T  # g~ = g + k_ref u (k_ref is in D)
        dg += self.k_ref[None, :, :]
        G = (self.proj @ g).T.reshape(-1)
        if not jacobian:
            return G, None
        return G, self._jacobian(dg)

    def _jacobian(self, dg: np.ndarray) -> np.ndarray:
        """d(harmonics of g)/d(harmonics of u) from the Fourier coefficients of the tangent dg on the grid: the
        grid product proj diag(dg) basis, read at k_p - k_q and k_p + k_q (cos cos = (cos(-) + cos(+)) / 2 and
        its kin), so O(n_c^2) per coordinate pair instead of a grid-sized product."""
        n_u, n_c, n_h = self.n_u, self.lattice.n_coefficients, self.lattice.n_harmonics
        pairs = np.flatnonzero(np.any(dg != 0.0, axis=0).reshape(-1))  # coordinate pairs the links couple
        D = self.lattice.spectrum(dg.reshape(len(dg), n_u * n_u)[:, pairs])
        Dm, Dp = D[self._i_minus], D[self._i_plus]  # (n_h, n_h, pairs)
        blocks = np.empty((n_c, n_c, len(pairs)))
        blocks[:n_h, :n_h] = Dm.real + Dp.real
        blocks[:n_h, n_h:] = (Dm.imag - Dp.imag)[:, 1:]
        blocks[0] *= 0.5  # the mean's row: (1/N) sum, not (2/N)
        blocks[n_h:, :n_h] = -(Dp.imag + Dm.imag)[1:]
        blocks[n_h:, n_h:] = (Dm.real - Dp.real)[1:, 1:]
        J = np.zeros((n_u, n_c, n_u, n_c))
        for q, ij in enumerate(pairs):
            J[ij // n_u, :, ij % n_u, :] = blocks[:, :, q]
        return J.reshape(n_u * n_c, n_u * n_c)

    def residual(self, c: np.ndarray, lin: LinearParts, jacobian: bool = True):
        """r = c - c_lin - L G(c) and dr/dc."""
        G, dG = self.link_forces(c, jacobian)
        r = c - lin.c_lin - self._apply_L(lin, G)
        if not jacobian:
            return r, None
        return r, np.eye(len(c)) - self._apply_L(lin, dG)

    def linear_guess(self, lin: LinearParts) -> np.ndarray:
        """A start: the static link coordinates at the mean, elsewhere the loads' response with the links
        replaced by their tangent at static equilibrium averaged over a ball pass (g~ ~ (k_ref - T) u)."""
        r0 = self.r_static
        T = self.system.links.tangent(r0, 0.0, 0.0, averaged=True)  # -dg/dr
        Z = np.empty((self.lattice.n_harmonics, self.n_u), complex)
        eye = np.eye(self.n_u)
        for h in range(1, self.lattice.n_harmonics):
            Z[h] = np.linalg.solve(eye - lin.R[h] @ (self.k_ref - T), lin.U_lin[h])
        Z[0] = r0
        return self._real_vector(Z)

    def solve(
        self,
        lin: LinearParts,
        guess: np.ndarray | None = None,
        tol: float = 1e-10,
        max_iter: int = 40,
        factor: tuple | None = None,
        deadline=None,
    ) -> HBSolution:
        """Newton from ``guess`` (default :meth:`linear_guess`) with a line search, as a chord method: the
        Jacobian's LU factors are kept while the residual falls fast. ``factor``: factors to start with (a
        neighbouring solution's, :attr:`HBSolution.factor`: a curve's next point needs no new Jacobian to
        start). Converged when the step is below ``tol`` times the clearance (or the linear response).
        ``deadline`` (:func:`past`): looked at each iteration; Newton ends there unconverged."""
        c = self.linear_guess(lin) if guess is None else guess.copy()
        # lengths relative to the clearance, or to the response itself when it is larger (or there is none)
        scale = max(self.system.length_scale_m, float(np.max(np.abs(lin.c_lin))), 1e-12)
        if factor is None:
            r, lu = self._newton_matrix(c, lin)
            fresh = True
        else:
            (r, _), lu, fresh = self.residual(c, lin, jacobian=False), factor, False
        norm = float(np.linalg.norm(r))
        it = 0
        while it < max_iter and not past(deadline):
            it += 1
            step = _damped(scipy.linalg.lu_solve(lu, -self._apply_L(lin, r, lin.L_inv), check_finite=False), scale)
            # backtracking on |r|: a full Newton step across the contact's kink can land farther away
            alpha, small = 1.0, False
            for _ in range(8):
                trial = c + alpha * step
                r_t, _ = self.residual(trial, lin, jacobian=False)
                n_t = float(np.linalg.norm(r_t))
                small = np.max(np.abs(alpha * step)) < tol * scale
                if n_t <= (1 - 1e-4 * alpha) * norm or small:
                    break
                alpha *= 0.5
            else:
                if not fresh:  # the kept Jacobian has gone stale: refresh it and try again from c
                    r, lu = self._newton_matrix(c, lin)
                    fresh = True
                    continue
            c, r = trial, r_t
            if small:
                return HBSolution(self, lin, c, True, it, float(np.max(np.abs(r))) / scale, lu)
            # the chord method: the Jacobian (and its factors) is kept while |r| falls fast, renewed otherwise
            if n_t > 0.5 * norm:
                r, lu = self._newton_matrix(c, lin)
                fresh = True
            else:
                fresh = False
            norm = n_t
        return HBSolution(self, lin, c, False, it, float(np.max(np.abs(r))) / scale, lu)


@dataclass
class HBSolution:
    hb: HarmonicBalance
    lin: LinearParts
    c: np.ndarray  # real coefficients of the link coordinates
    converged: bool
    iterations: int
    residual: float  # max |r| over the length scale (the clearance, or the linear response if larger)
    factor: tuple | None = field(default=None, repr=False)  # the last Jacobian's LU factors (for a neighbour)

    def params(self) -> RotorParams:
        """The model's parameters at this solution's operating point (a curve moves f_base, A or the speed away
        from the HarmonicBalance's own)."""
        values = dict(self.hb.p.values(), speed_rpm=self.lin.speed_rpm, base_amplitude_m=self.lin.amplitude_m)
        if "f_base" in self.hb.names:
            values["base_frequency_hz"] = float(self.lin.base_hz[self.hb.names.index("f_base")])
        return RotorParams(**values)

    def simulation(self, **kw):
        """A time run at this solution's operating point, in its foundation motion (the sine from
        :meth:`params`, the harmonic balance's fixed tones on top): what checks and time-domain verdicts run."""
        from ..simulate import Simulation

        return Simulation(self.params(), base_motion=self.hb.motion(), **kw)

    def link_harmonics(self) -> np.ndarray:
        """(n_h, n_u) complex."""
        return self.hb._complex(self.c)

    def dof_harmonics(self, idx: np.ndarray | None = None) -> np.ndarray:
        """(n_h, n_dof) complex amplitudes of every DOF (or of the DOFs ``idx``): X_F + X_S G."""
        G, _ = self.hb.link_forces(self.c, jacobian=False)
        Gz = self.hb._complex(G)
        if idx is None:
            return self.lin.X_F + np.einsum("hnu,hu->hn", self.lin.X_S, Gz)
        return self.lin.X_F[:, idx] + np.einsum("hnu,hu->hn", self.lin.X_S[:, idx], Gz)

    def signals(self, names: list[str], t: np.ndarray) -> np.ndarray:
        """(len(t), len(names)) the named DOFs along the time trajectory theta_j = 2 pi f_j t."""
        Z = self.dof_harmonics(self.hb.system.dofs.indices(names))
        phase = np.outer(t, self.lin.omegas)
        return np.cos(phase) @ Z.real - np.sin(phase) @ Z.imag

    def pp(self, node: int | None = None) -> tuple:
        """Peak-to-peak (x, y) [m] of a shaft node (default midspan) in the steady state: max - min over the
        torus, which is the p-p over a long time when the frequencies are incommensurate. The grid of
        :meth:`HarmonicBalance.fine_basis` finds the extremes, Newton on the torus angles polishes the best few
        (the sampled extreme alone is up to 0.7% low in x, where the high harmonics are strong)."""
        p = self.hb.p
        j = p.middle_node if node is None else node
        if self.hb.tones:
            line = self._trajectory_pp(j)
            if line is not None:
                return line
        Z = self.dof_harmonics(self.hb.system.dofs.indices([f"shaft[{j}].x", f"shaft[{j}].y"]))
        coefs = self.hb._real_vector(Z).reshape(2, -1)
        both = np.vstack([coefs, -coefs])  # maxima of x, y and of -x, -y (their minima)
        top = _polished(self.hb, both, self.hb.fine_basis() @ both.T)
        return float(top[0] + top[2]), float(top[1] + top[3])

    def _trajectory_pp(self, j: int) -> tuple | None:
        """p-p (x, y) [m] of shaft node ``j`` along the time trajectory over one common period of the base
        frequencies, where they have one up to :data:`TRAJECTORY_PERIOD_S` (None: none). There the trajectory
        is a closed curve on the torus, not dense on it, and the torus's extremes overstate it: a foundation tone
        at f_base / 2 with a 30 degree phase gave 619 um on the torus against 568 um from a time run, 568 along
        the curve. Sampled at 40 points per period of the fastest harmonic. Taken with tones only: the sine's
        own commensurate points (f_base with f_vc) keep their torus p-p, whose y is within 0.01 % of the curve's
        on the paper's machine (its x, a few um of VC modulation, is up to 2x the curve's: CHANGELOG)."""
        from .lattice import common_period

        period = common_period(self.lin.base_hz, TRAJECTORY_PERIOD_S)
        if period is None:
            return None
        top = float(np.max(np.abs(self.lin.omegas))) / (2 * np.pi)
        n = int(min(max(2000, 40 * period * top), 400_000))
        xy = self.signals([f"shaft[{j}].x", f"shaft[{j}].y"], np.linspace(0.0, period, n, endpoint=False))
        return float(np.ptp(xy[:, 0])), float(np.ptp(xy[:, 1]))

    def tones(self, node: int | None = None, min_amplitude_m: float = 1e-9) -> list[dict]:
        """The harmonics of a shaft node, strongest first: each lattice vector ``k``, its frequency |k . f|
        [Hz], its amplitude in x and y [m], and the combination-tone table's own labels (``relation`` such as
        'f_vc - 2 f_base', ``m``, ``n``, ``k_rot``, ``order``; :mod:`rotor_core.analysis.combination`)."""
        from ..analysis.combination import relation_text

        p = self.hb.p
        j = p.middle_node if node is None else node
        idx = self.hb.system.dofs.indices([f"shaft[{j}].x", f"shaft[{j}].y"])
        Z = self.dof_harmonics(idx)
        freqs = self.lin.omegas / (2 * np.pi)
        out = []
        for h in range(1, len(freqs)):
            ax, ay = np.abs(Z[h])
            if max(ax, ay) >= min_amplitude_m:
                k = dict(zip(self.hb.names, (int(v) for v in self.hb.lattice.ks[h])))
                sign = 1 if freqs[h] >= 0 else -1  # the table names each tone with the sign that makes it positive
                m, n, r = (sign * k.get(name, 0) for name in ("f_base", "f_vc", "f_rot"))
                tone_terms = [(sign * v, name) for name, v in k.items() if is_tone(name) and v]
                out.append(
                    dict(
                        k=k,
                        freq_hz=float(abs(freqs[h])),
                        amplitude_x_m=float(ax),
                        amplitude_y_m=float(ay),
                        relation=relation_text(m, n, r, tone_terms),
                        m=m,
                        n=n,
                        k_rot=r,
                        order=abs(m) + abs(n) + abs(r) + sum(abs(c) for c, _ in tone_terms),
                    )
                )
        return sorted(out, key=lambda d: -max(d["amplitude_x_m"], d["amplitude_y_m"]))


# ---------------------------------------------------------------------------------------------- helpers
def _unit(ks: np.ndarray, j: int, n: int = 1) -> int:
    """The row of ``ks`` that is ``n`` times the unit vector of dimension ``j``."""
    e = np.zeros(ks.shape[1], int)
    e[j] = n
    return int(np.flatnonzero((ks == e).all(axis=1))[0])


def _half_bandwidth(A: np.ndarray) -> int:
    i, j = np.nonzero(A)
    return int(np.max(np.abs(i - j))) if len(i) else 0


def _bands(A: np.ndarray, bw: int) -> np.ndarray:
    """A in LAPACK's banded storage (solve_banded's ab) with bw sub- and super-diagonals."""
    n = A.shape[0]
    ab = np.zeros((2 * bw + 1, n), dtype=A.dtype)
    for d in range(-bw, bw + 1):
        diag = np.diagonal(A, d)
        if d >= 0:
            ab[bw - d, d:] = diag
        else:
            ab[bw - d, : n + d] = diag
    return ab


def _polished(hb: HarmonicBalance, c: np.ndarray, samples: np.ndarray, candidates: int = 3) -> np.ndarray:
    """The maxima over the torus of real series: ``c`` (m, n_c) coefficients, ``samples`` (grid, m) their values
    on :meth:`HarmonicBalance.fine_basis`'s grid. Newton on the gradient from each series' ``candidates``
    largest samples at once (a step that does not raise the value is not taken); (m,) maxima."""
    ks = hb.lattice.ks[1:].astype(float)  # (n_h - 1, dims)
    n_h = hb.lattice.n_harmonics
    start = np.argpartition(samples, -candidates, axis=0)[-candidates:].T  # (m, candidates)
    theta = hb._fine_angles[start]  # (m, candidates, dims)
    value = np.take_along_axis(samples.T, start, axis=1)  # (m, candidates)
    a, b = c[:, None, 1:n_h], c[:, None, n_h:]  # (m, 1, n_h - 1)
    for _ in range(6):
        ph = theta @ ks.T  # (m, candidates, n_h - 1)
        cs, sn = np.cos(ph), np.sin(ph)
        grad = (b * cs - a * sn) @ ks  # (m, candidates, dims)
        hess = -np.einsum("mch,hi,hj->mcij", a * cs + b * sn, ks, ks)
        ok = np.linalg.det(hess) != 0
        step = np.zeros_like(theta)
        step[ok] = -np.linalg.solve(hess[ok], grad[ok][..., None])[..., 0]
        trial = theta + step
        ph = trial @ ks.T
        v = c[:, None, 0] + np.sum(a * np.cos(ph) + b * np.sin(ph), axis=-1)
        better = v > value
        theta[better], value[better] = trial[better], v[better]
        if not better.any():
            break
    return np.maximum(value.max(axis=1), samples.max(axis=0))


def _damped(step: np.ndarray, scale: float) -> np.ndarray:
    """Newton steps longer than a clearance are cut to one (the contact law is stiff beyond it)."""
    big = np.max(np.abs(step))
    return step if big <= scale else step * (scale / big)
