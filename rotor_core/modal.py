"""Linear modal analysis: eigenvalues of ``M X'' + (C + Omega G) X' + K X = 0``, whirl, stability, Campbell.

The coupled model is linearised about its static equilibrium under gravity, with each bearing replaced by its
Hertz tangent stiffness averaged over one ball pass (the loaded balls change as the cage turns, so the
instantaneous tangent is time-varying; its mean is what a linear model can carry).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from .params import RotorParams

from dataclasses import asdict, dataclass, field

import numpy as np
import scipy.linalg

from .assembly import CoupledSystem, build_system, speed_stiffness
from .elements.shaft import shaft_from_params
from .model.resolve import ring_label, vc_ratio
from .statics import StaticState, link_tangent, static_equilibrium


@dataclass
class Modes:
    frequencies_hz: np.ndarray  # damped natural frequencies, ascending, one per whirl-pair member
    damping_ratios: np.ndarray  # -Re(lambda) / |lambda|; negative: the mode grows
    # "forward" | "backward" | "planar" (no clear direction) | "standstill" (at rest, symmetric C and K);
    # "rigid" listed first, "overdamped" and "relaxation" after the vibration modes
    whirl: list
    eigenvalues: np.ndarray  # lambda [1/s], Im >= 0
    shapes: np.ndarray  # displacement part of the eigenvectors, columns
    speed_rpm: float
    warnings: list = field(default_factory=list)  # computed sentences on the eigenproblem's conditioning

    @property
    def stable(self) -> bool:
        """No eigenvalue with a positive real part (beyond round-off: :meth:`unstable_modes`)."""
        return not self.unstable_modes()

    def unstable_modes(self) -> list[int]:
        """Modes whose real part is positive beyond round-off: above 1e-9 of their own |lambda| and above 1e-12
        of the largest (an eigenvalue's absolute error is about machine precision times the largest). Before,
        1e-9 of the largest alone: on a light shaft against a 1e12 N/m penalty (|lambda| up to 9e10 1/s) a
        forward whirl growing at +1.3 1/s was called stable."""
        lam = self.eigenvalues
        scale = max(float(np.max(np.abs(lam))), 1.0)
        floor = np.maximum(1e-9 * np.abs(lam), 1e-12 * scale)
        return [int(i) for i in np.flatnonzero(lam.real > floor)]

    def unstable(self) -> list[dict]:
        """The growing modes: frequency, damping ratio, whirl and growth rate Re(lambda) [1/s]."""
        return [
            dict(
                freq_hz=float(self.frequencies_hz[i]),
                damping_ratio=float(self.damping_ratios[i]),
                whirl=self.whirl[i],
                growth_rate_1_s=float(self.eigenvalues[i].real),
            )
            for i in self.unstable_modes()
        ]

    def to_dict(self, n: int | None = None) -> dict:
        k = slice(None) if n is None else slice(0, n)
        return dict(
            speed_rpm=self.speed_rpm,
            frequencies_hz=self.frequencies_hz[k].tolist(),
            damping_ratios=self.damping_ratios[k].tolist(),
            whirl=list(self.whirl[k]),
            stable=self.stable,
            **({"warnings": list(self.warnings)} if self.warnings else {}),
        )


def _whirl(shape: np.ndarray, x_idx: np.ndarray, y_idx: np.ndarray) -> str:
    """Direction of the orbit traced by x = Re(X e^{iwt}), y = Re(Y e^{iwt}) at the translational DOFs.

    Its angular momentum x y' - y x' averages to -w Im(conj(X) Y): positive means turning from +X towards +Y,
    with the spin (forward whirl). Orbits whose area is under 0.1% of their size count as planar.
    """
    X, Y = shape[x_idx], shape[y_idx]
    h = -np.sum(np.imag(np.conj(X) * Y))
    norm = np.sum(np.abs(X) ** 2 + np.abs(Y) ** 2)
    if norm == 0 or abs(h) < 1e-3 * norm:
        return "planar"
    return "forward" if h > 0 else "backward"


RIGID_SHIFT_RAD_S = 2 * np.pi * 0.01
RIGID_STRAIN = 1e-8  # strain_fraction below which a mode strains nothing: a rigid-body mode
KIND_ORDER = {"rigid": 0, None: 1, "overdamped": 2, "relaxation": 3}  # rigid-body modes (0 Hz) at the top
NON_VIBRATING = ("rigid", "overdamped", "relaxation")  # the whirl labels of modes that do not vibrate


def strain_fraction(K: np.ndarray, shapes: np.ndarray) -> np.ndarray:
    """Per column v of ``shapes``: |v^H K v| / (|v|^T |K| |v|), the strain energy against the largest it could
    be from K's entries. Round-off (about 1e-13) for a mode in K's null space (rigid), 1e-3 or more for one
    that bends anything, however stiff other parts of K are (a 1e12 N/m penalty spring that does not move
    adds to both)."""
    num = np.abs(np.einsum("ij,ik,kj->j", shapes.conj(), K, shapes))
    den = np.einsum("ij,ik,kj->j", np.abs(shapes), np.abs(K), np.abs(shapes))
    return np.where(den > 0, num / np.where(den > 0, den, 1.0), 0.0)


def modes_of(
    M: np.ndarray,
    C: np.ndarray,
    K: np.ndarray,
    x_idx: np.ndarray,
    y_idx: np.ndarray,
    speed_rpm: float = 0.0,
    rotating_damping: bool = False,
) -> Modes:
    """Modes of M X'' + C X' + K X = 0 from the first-order (state-space) eigenproblem.

    ``rotating_damping``: the system has damping that spins with the shaft. A motion it damps past critical in
    the rotating frame (a real root there, -sigma) is seen from the fixed frame at the spin frequency,
    -sigma +- i Omega: such roots are listed with the overdamped ones, not as vibration modes at the running
    speed's frequency.

    A singular K (free-free: rigid-body modes) makes zero a defective eigenvalue, which LAPACK resolves only
    to sqrt(round-off) (about 1 Hz here). So K is shifted by sigma^2 M (sigma = 0.01 Hz): the rigid modes move
    to +-i sigma, distinct and well conditioned, and are reported as 0 Hz; elastic modes move by a relative
    sigma^2 / (2 omega^2), below 1e-9 for any mode above 1 Hz.
    """
    n = M.shape[0]
    massless = ~np.any(M != 0.0, axis=1)
    if massless.any():
        lam, vec = _state_space_with_massless(M, C, K, massless)
        singular = False
    else:
        Minv = scipy.linalg.solve(M, np.eye(n), assume_a="sym")
        singular = np.linalg.matrix_rank(Minv @ K) < n
        Ks = K + RIGID_SHIFT_RAD_S**2 * M if singular else K
        A = np.zeros((2 * n, 2 * n))
        A[:n, n:] = np.eye(n)
        A[n:, :n] = -Minv @ Ks
        A[n:, n:] = -Minv @ C
        lam, vec = scipy.linalg.eig(A)
    v = vec[:n]
    strain = strain_fraction(K, v)
    # A rigid-body mode is one that strains nothing (its eigenvector in K's null space), whatever its
    # eigenvalue's size next to the others': before, |lambda| under 1e-7 of the largest was taken as one, so a
    # light shaft on 1e12 N/m penalty bearings lost its 10.7 Hz bending mode to "rigid".
    rigid = strain < RIGID_STRAIN
    osc = (~rigid) & (lam.imag > 1e-9 * np.abs(lam))
    real_modes = (~rigid) & (np.abs(lam.imag) <= 1e-9 * np.abs(lam))
    # A pair damped past 0.99 of critical (near-equal real roots LAPACK returns with a trace of imaginary
    # part) vibrates no more than a real pair: listed with the overdamped roots.
    heavy = osc & (-lam.real > 0.99 * np.abs(lam))
    spin = speed_rpm * 2 * np.pi / 60
    turning = lam - 1j * spin  # the root seen from the rotating frame
    # heavily damped in the fixed frame too (zeta > 0.5): a lightly damped mode at its 1X critical also has
    # Im(lambda) = Omega, and is a vibration mode
    rotating_heavy = (
        osc & (-turning.real > 0.99 * np.abs(turning)) & (-lam.real > 0.5 * np.abs(lam))
        if rotating_damping and spin > 0
        else None
    )
    relax = np.zeros_like(osc)
    if massless.any():
        # Massless DOFs (a ring's internal nodes) add first-order relaxation modes: real eigenvalues, one each,
        # not in pairs (and near-degenerate ones, left and right ring alike, may come as a pair with a trace of
        # imaginary part). Listed singly as "relaxation", after the vibration modes.
        relax = real_modes | heavy
        real_modes = np.zeros_like(real_modes)
        heavy = np.zeros_like(heavy)
    if rotating_heavy is not None:
        heavy = heavy | (rotating_heavy & ~relax)
    osc = osc & ~relax & ~heavy
    sel_lam, sel_vec, kinds = [], [], []
    for i in np.flatnonzero(osc):
        sel_lam.append(lam[i])
        sel_vec.append(v[:, i])
        kinds.append(None)
    for i in np.flatnonzero(heavy):
        sel_lam.append(lam[i])
        sel_vec.append(v[:, i])
        kinds.append("overdamped")
    for j in np.flatnonzero(relax):
        sel_lam.append(complex(lam[j].real, 0.0))
        sel_vec.append(v[:, j])
        kinds.append("relaxation")
    # Real (overdamped) eigenvalues and rigid-body zeros come without partners: two make one mode.
    # (a rigid mode shifted to +-i sigma is a conjugate pair: its upper member stands for it)
    singles = (
        (real_modes, "overdamped", 2),
        (rigid & (lam.imag == 0), "rigid", 2),
        (rigid & (lam.imag > 0), "rigid", 1),
    )
    for mask, kind, step in singles:
        idx = np.flatnonzero(mask)
        idx = idx[np.argsort(np.abs(lam[idx]))]
        for j in idx[::step]:
            sel_lam.append(complex(0.0, 0.0) if kind == "rigid" else lam[j])
            sel_vec.append(v[:, j])
            kinds.append(kind)
    sel_lam = np.array(sel_lam)
    freqs = sel_lam.imag / (2 * np.pi)
    absl = np.abs(sel_lam)
    zeta = np.where(absl > 0, -sel_lam.real / np.where(absl > 0, absl, 1.0), 0.0)
    # the rigid-body modes, then the vibration modes, the overdamped roots and the relaxation poles
    group = np.array([KIND_ORDER[k] for k in kinds], dtype=int)
    order = np.lexsort((zeta, freqs, group))
    shapes = np.array(sel_vec).T[:, order] if sel_vec else np.zeros((n, 0))
    # At rest with symmetric C and K (no spin, no circulatory term) nothing tells forward from backward: an
    # isotropic pair is one mode's two halves, and the whirl LAPACK's pick shows is arbitrary. A circulatory
    # term (the paper's skew ring) does tell them apart at rest.
    at_rest = (
        speed_rpm == 0.0
        and np.allclose(C, C.T, rtol=0, atol=1e-12 * np.abs(C).max(initial=0.0))
        and (np.allclose(K, K.T, rtol=0, atol=1e-12 * np.abs(K).max(initial=0.0)))
    )
    whirl = []
    for k, i in enumerate(order):
        if kinds[i] is not None:
            whirl.append(kinds[i])
        elif at_rest:
            whirl.append("standstill")
        else:
            whirl.append(_whirl(shapes[:, k], x_idx, y_idx))
    modes = Modes(freqs[order], zeta[order], whirl, sel_lam[order], shapes, speed_rpm)
    modes.warnings = conditioning_warnings(modes)
    return modes


def conditioning_warnings(modes: Modes) -> list[str]:
    """A sentence when the eigenproblem spans so many decades that its slowest vibration modes may be
    inaccurate: eigenvalues lambda^2 of M^-1 K carry an absolute error of about eps max|lambda|^2, so the
    slowest mode's frequency is good to about eps (max|lambda| / min|lambda|)^2 / 2 relative (a backward
    stable solver's bound; balancing often does better)."""
    vib = [i for i, w in enumerate(modes.whirl) if w not in NON_VIBRATING]
    absl = np.abs(modes.eigenvalues)
    if not vib or absl.max() == 0.0:
        return []
    slow = min(vib, key=lambda i: absl[i])
    span = float(absl.max() / absl[slow])
    bound = np.finfo(float).eps * span**2 / 2
    if bound < 1e-6:
        return []
    return [
        f"the eigenproblem spans {span:.2g}x in |lambda| ({absl[slow]:.4g} to {absl.max():.4g} 1/s): the slowest "
        f"vibration mode ({modes.frequencies_hz[slow]:.4g} Hz) is good to about {bound:.1g} relative at worst "
        "(a penalty or very stiff spring against a light part: check with a softer one)"
    ]


def _state_space_with_massless(M: np.ndarray, C: np.ndarray, K: np.ndarray, massless: np.ndarray):
    """Eigenvalues and displacement eigenvectors when some DOFs (f) have no mass (a ring's internal nodes), from
    the state matrix of :func:`state_space` (no infinite eigenvalues). Each massless DOF adds one first-order
    (relaxation) mode."""
    A, _, out = state_space(M, C, K)
    lam, vec = scipy.linalg.eig(A)
    return lam, out @ vec


def state_space(M: np.ndarray, C: np.ndarray, K: np.ndarray):
    """``z' = A z + B F`` and ``x = out z`` for ``M x'' + C x' + K x = F``: (A, B, out).

    Massive DOFs (m) carry displacement and velocity; massless ones (f, a ring's internal nodes) are first
    order, ``C_ff x_f' = F_f - (K_fm x_m + K_ff x_f + C_fm x_m')``, so the state is ``z = (x_m, x_f, x_m')``
    (2 n_m + n_f) and ``x_f'`` is eliminated from the massive rows."""
    n = M.shape[0]
    massless = ~np.any(M != 0.0, axis=1)
    m, f = np.flatnonzero(~massless), np.flatnonzero(massless)
    nm, nf = len(m), len(f)
    sub = lambda X, r, c: X[np.ix_(r, c)]  # noqa: E731
    Cffi = scipy.linalg.solve(sub(C, f, f), np.eye(nf)) if nf else np.zeros((0, 0))
    Cmf = sub(C, m, f)
    Minv = scipy.linalg.solve(sub(M, m, m), np.eye(nm), assume_a="sym")
    N = 2 * nm + nf
    A = np.zeros((N, N))
    B = np.zeros((N, n))
    xm, xf, vm = slice(0, nm), slice(nm, nm + nf), slice(nm + nf, N)
    A[xm, vm] = np.eye(nm)
    A[xf, xm] = -Cffi @ sub(K, f, m)
    A[xf, xf] = -Cffi @ sub(K, f, f)
    A[xf, vm] = -Cffi @ sub(C, f, m)
    A[vm, xm] = -Minv @ (sub(K, m, m) + Cmf @ A[xf, xm])
    A[vm, xf] = -Minv @ (sub(K, m, f) + Cmf @ A[xf, xf])
    A[vm, vm] = -Minv @ (sub(C, m, m) + Cmf @ A[xf, vm])
    B[xf, f] = Cffi
    B[vm, m] = Minv
    B[vm, f] = -Minv @ Cmf @ Cffi
    out = np.zeros((n, N))
    out[m, np.arange(nm)] = 1.0
    out[f, nm + np.arange(nf)] = 1.0
    return A, B, out


@dataclass
class LinearisedSystem:
    mass: np.ndarray
    damping: np.ndarray
    stiffness: np.ndarray  # structure + averaged bearing tangent
    gyroscopic: np.ndarray
    bearing_stiffness: np.ndarray  # 4x4 averaged tangent, (left x, y, right x, y)
    static: StaticState
    circulatory: np.ndarray | None = None  # rotating damping's N, per unit spin (None: none)

    def stiffness_at(self, omega_rad_s: float) -> np.ndarray:
        """``K + Omega N`` at spin speed Omega [rad/s]."""
        return speed_stiffness(self.stiffness, self.circulatory, omega_rad_s)


def linearise(system: CoupledSystem, static: StaticState | None = None) -> LinearisedSystem:
    static = static or static_equilibrium(system)
    T = link_tangent(system, static.displacement, averaged=True)
    S = system.selection
    return LinearisedSystem(
        system.mass, system.damping, system.stiffness + S.T @ T @ S, system.gyroscopic, T, static, system.circulatory
    )


def coupled_modes(
    p: RotorParams,
    speed_rpm: float | None = None,
    system: CoupledSystem | None = None,
    lin: LinearisedSystem | None = None,
) -> Modes:
    """Modes of the whole coupled system linearised about static equilibrium, at speed_rpm (default p's)."""
    system = system or build_system(p)
    return modes_at(system, p.speed_rpm if speed_rpm is None else speed_rpm, lin)


def modes_at(system: CoupledSystem, speed_rpm: float, lin: LinearisedSystem | None = None) -> Modes:
    """Modes of any model's system at a speed [rpm], linearised about its static equilibrium (speed-tabulated
    bearings enter at the coefficients the system was built with: see :func:`model_modes`)."""
    lin = lin or linearise(system)
    omega = speed_rpm * 2 * np.pi / 60
    d = system.dofs
    return modes_of(
        lin.mass,
        lin.damping + omega * lin.gyroscopic,
        lin.stiffness_at(omega),
        d.shaft_indices("x"),
        d.shaft_indices("y"),
        speed_rpm,
        rotating_damping=lin.circulatory is not None,
    )


def _speed_tabulated(system: CoupledSystem) -> bool:
    model = system.model
    return model is not None and any(getattr(b.law, "speed_dependent", False) for b in model.bearings)


def model_modes(model, speed_rpm: float) -> Modes:
    """Modes of a :class:`~rotor_core.model.schema.RotorModel` at a speed [rpm]: its system built with the
    bearings' coefficients at that speed, linearised about static equilibrium under the model's gravity at that
    speed (rotating damping moves it)."""
    from .assembly import build_model_system
    from .excitation import SpeedProfile

    omega = speed_rpm * 2 * np.pi / 60
    system = build_model_system(model, speed=SpeedProfile(omega), coefficient_speed_rad_s=omega)
    return modes_at(system, speed_rpm)


def shaft_modes(p: RotorParams, end_stiffness: float = 0.0, speed_rpm: float | None = None) -> Modes:
    """The bare shaft (no rings, no gravity, no damping) on isotropic springs K [N/m] at its end nodes."""
    sh = shaft_from_params(p)
    K = sh.stiffness.copy()
    last = 4 * p.n_elements
    for i in (0, 1, last, last + 1):
        K[i, i] += end_stiffness
    rpm = p.speed_rpm if speed_rpm is None else speed_rpm
    x_idx = np.arange(0, sh.n_dof, 4)
    return modes_of(sh.mass, rpm * 2 * np.pi / 60 * sh.gyroscopic, K, x_idx, x_idx + 1, rpm)


@dataclass
class CampbellDiagram:
    """Modes against speed: arrays are (speeds, modes); crossings where a mode meets 1X and B_N x speed."""

    speeds_rpm: np.ndarray
    frequencies_hz: np.ndarray
    damping_ratios: np.ndarray
    whirl: list  # per speed, per mode
    stable: np.ndarray  # about the static equilibrium, per speed
    b_n: float | None  # the VC line's slope; None without ball bearings
    closed_clearance_stable: np.ndarray | None = None
    closed_clearance_min_zeta: np.ndarray | None = None
    crossings_1x: list = field(default_factory=list)
    crossings_vc: list = field(default_factory=list)

    def to_dict(self) -> dict:
        out = {}
        for k, v in asdict(self).items():
            out[k] = v.tolist() if isinstance(v, np.ndarray) else v
        return out


def speed_modes(
    p: RotorParams, speed_rpm: float, system: CoupledSystem, lin: LinearisedSystem
) -> tuple[Modes, CoupledSystem, LinearisedSystem]:
    """The modes at ``speed_rpm`` with the system and linearisation they are of: ``system``'s own, or where its
    bearings are tabulated against speed, the system rebuilt at that speed (its own coefficients and statics)."""
    if _speed_tabulated(system):
        from .assembly import build_model_system

        at = build_model_system(system.model, coefficient_speed_rad_s=speed_rpm * 2 * np.pi / 60)
        lin_at = linearise(at)
        return modes_at(at, speed_rpm, lin_at), at, lin_at
    return coupled_modes(p, speed_rpm, system, lin), system, lin


def campbell(
    p: RotorParams,
    speeds_rpm: np.ndarray,
    n_modes: int = 8,
    system: CoupledSystem | None = None,
    lin: LinearisedSystem | None = None,
) -> CampbellDiagram:
    """Frequencies, damping ratios and whirl of the first n_modes at each speed (about static equilibrium).

    The static equilibrium and bearing linearisation do not depend on speed (gravity only), so they are
    computed once (or passed in); a model with bearings tabulated against speed is rebuilt at each speed.
    """
    system = system or build_system(p)
    lin = lin or linearise(system)
    rows = [speed_modes(p, s, system, lin)[0] for s in speeds_rpm]
    return CampbellDiagram(
        speeds_rpm=np.asarray(speeds_rpm, float),
        frequencies_hz=np.array([m.frequencies_hz[:n_modes] for m in rows]),
        damping_ratios=np.array([m.damping_ratios[:n_modes] for m in rows]),
        whirl=[m.whirl[:n_modes] for m in rows],
        stable=np.array([m.stable for m in rows]),
        b_n=vc_ratio(p),
    )


def closed_clearance_modes(
    p: RotorParams,
    speed_rpm: float | None = None,
    system: CoupledSystem | None = None,
    lin: LinearisedSystem | None = None,
) -> tuple[Modes, float]:
    """Modes with both bearings isotropic at the stiffest direction of their averaged static tangent.

    At static equilibrium under gravity only the bottom balls touch, so the bearings are stiff in Y and soft in
    X, and the modes are nearly planar. Large vibration (base excitation near resonance) closes the clearance
    all round and the bearings act stiff in every direction; this linearisation shows what the ring model does
    then (the paper's skew ring: backward-whirl modes with negative damping). Returns (modes, k_bearing [N/m]).
    """
    system = system or build_system(p)
    lin = lin or linearise(system)
    T = lin.bearing_stiffness
    k_b = float(max((np.linalg.eigvalsh(T[i : i + 2, i : i + 2]).max() for i in range(0, T.shape[0], 2)), default=0.0))
    S = system.selection
    rpm = p.speed_rpm if speed_rpm is None else speed_rpm
    d = system.dofs
    K = system.stiffness_at(rpm * 2 * np.pi / 60) + k_b * S.T @ S
    return modes_of(
        system.mass,
        system.damping + rpm * 2 * np.pi / 60 * system.gyroscopic,
        K,
        d.shaft_indices("x"),
        d.shaft_indices("y"),
        rpm,
        rotating_damping=system.circulatory is not None,
    ), k_b


def campbell_analysis(
    p: RotorParams,
    speeds_rpm: np.ndarray,
    n_modes: int = 8,
    system: CoupledSystem | None = None,
    lin: LinearisedSystem | None = None,
) -> CampbellDiagram:
    """Campbell diagram with its verdicts: :func:`campbell`, plus the least damping ratio with the clearance
    closed at each speed, and the critical speeds where the modes meet 1X and the VC line (B_N x speed)."""
    from .analysis import campbell_crossings

    system = system or build_system(p)
    lin = lin or linearise(system)
    camp = campbell(p, speeds_rpm, n_modes, system, lin)
    cc = [closed_clearance_modes(p, s, system, lin)[0] for s in speeds_rpm]
    camp.closed_clearance_stable = np.array([m.stable for m in cc])
    camp.closed_clearance_min_zeta = np.array([float(np.min(m.damping_ratios)) for m in cc])
    camp.crossings_1x = campbell_crossings(camp.speeds_rpm, camp.frequencies_hz, 1.0, camp.whirl)
    b_n = vc_ratio(p)  # no VC line without ball bearings
    camp.crossings_vc = [] if b_n is None else campbell_crossings(camp.speeds_rpm, camp.frequencies_hz, b_n, camp.whirl)
    return camp


@dataclass
class ModalSummary:
    """The coupled system's modes about static equilibrium and with the clearance closed, with their verdicts."""

    modes: Modes
    closed_clearance: Modes
    closed_clearance_k_n_m: float  # isotropic bearing stiffness of the closed-clearance linearisation
    rayleigh: dict
    b_n: float
    b_n_geometric: float
    ring_model: str
    rayleigh_xi: tuple  # (xi1, xi2), the rotor damping assumption every verdict rests on

    @property
    def first_natural_hz(self) -> float | None:
        flexible = self.modes.frequencies_hz[self.modes.frequencies_hz > 1.0]
        return float(flexible[0]) if len(flexible) else None

    @property
    def closed_clearance_unstable(self) -> list[dict]:
        """Growing modes with the clearance closed: frequency, damping ratio, whirl and growth rate Re(lambda)."""
        return self.closed_clearance.unstable()

    def predicted_growth(self, freq_hz: float | None) -> dict | None:
        """The unstable closed-clearance mode nearest ``freq_hz`` (the frequency a run grows at), or None."""
        unstable = self.closed_clearance_unstable
        if not unstable or freq_hz is None:
            return None
        return min(unstable, key=lambda u: abs(u["freq_hz"] - freq_hz))

    def flexible(self, n: int) -> list[dict]:
        """The first n modes above 1 Hz: {freq_hz, damping_ratio, whirl}."""
        m = self.modes
        idx = [i for i, f in enumerate(m.frequencies_hz) if f > 1.0][:n]
        return [
            dict(freq_hz=float(m.frequencies_hz[i]), damping_ratio=float(m.damping_ratios[i]), whirl=m.whirl[i])
            for i in idx
        ]

    def to_dict(self, n: int | None = None) -> dict:
        """The ``modes --json`` form."""
        out = self.modes.to_dict(n)
        out.update(
            model="coupled, linearised about static equilibrium (bearing tangent averaged over a ball pass)",
            first_natural_hz=self.first_natural_hz,
            ring_model=self.ring_model,
            b_n=self.b_n,
            b_n_geometric=self.b_n_geometric,
            rayleigh=dict(self.rayleigh),
            rayleigh_xi=list(self.rayleigh_xi),
            closed_clearance=dict(
                self.closed_clearance.to_dict(n),
                bearing_stiffness_n_m=self.closed_clearance_k_n_m,
                unstable_modes=self.closed_clearance_unstable,
            ),
        )
        return out


def critical_rayleigh_xi(
    p: RotorParams,
    system: CoupledSystem | None = None,
    lin: LinearisedSystem | None = None,
    xi_max: float = 0.5,
    tol: float = 1e-4,
) -> float | None:
    """The smallest common Rayleigh ratio xi1 = xi2 at which every closed-clearance mode is stable (bisection to
    ``tol``): 0.0 when stable without rotor damping, None when still unstable at ``xi_max``. The static state
    and bearing linearisation do not depend on damping, so they are computed once.

    On a model (``p.model`` not the paper's) the ratios replace the model's own at the two frequencies its file
    states them at (:func:`rayleigh_frequencies_hz`); a model that states its damping another way raises
    :class:`~rotor_core.params.ModelError`."""
    system = system or build_system(p)
    lin = lin or linearise(system)
    if system.model is not None and p.model != "paper":
        from dataclasses import replace

        from .assembly import build_model_system
        from .model.schema import RotorDamping

        at_hz = rayleigh_frequencies_hz(system.model)

        def damped(xi: float) -> CoupledSystem:
            model = replace(system.model, damping=RotorDamping("rayleigh_ratios", xi=(xi, xi), at_hz=at_hz))
            return build_model_system(model, system.base, system.speed)

    else:

        def damped(xi: float) -> CoupledSystem:
            return build_system(type(p)(**dict(p.values(), rayleigh_xi1=xi, rayleigh_xi2=xi)))

    def stable(xi: float) -> bool:
        return closed_clearance_modes(p, system=damped(xi), lin=lin)[0].stable

    if stable(0.0):
        return 0.0
    if not stable(xi_max):
        return None
    lo, hi = 0.0, xi_max
    while hi - lo > tol:
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if stable(mid) else (mid, hi)
    return hi


def rayleigh_frequencies_hz(model) -> tuple[float, float]:
    """The two frequencies [Hz] a model states its Rayleigh ratios at (what a critical ratio is measured at);
    a model whose damping is stated as alpha/beta or none has none, and :class:`~rotor_core.params.ModelError`
    says so."""
    from .params import ModelError

    if model.damping.kind != "rayleigh_ratios":
        raise ModelError(
            f"critical Rayleigh ratio: model {model.name!r} states its damping as {model.damping.kind!r}, not as "
            "ratios at two frequencies, so there are no frequencies to state a ratio at (write "
            '[damping] kind = "rayleigh_ratios" with xi and at_hz in a file that extends it)'
        )
    return tuple(model.damping.at_hz)


def modal_summary(
    p: RotorParams, system: CoupledSystem | None = None, static: StaticState | None = None
) -> ModalSummary:
    """Modes about the static equilibrium (one static solve, or the one given) and with the clearance closed."""
    system = system or build_system(p)
    lin = linearise(system, static)
    cc, k_b = closed_clearance_modes(p, system=system, lin=lin)
    return ModalSummary(
        coupled_modes(p, system=system, lin=lin),
        cc,
        k_b,
        dict(system.rayleigh),
        p.b_n_used,
        p.b_n_geometric,
        ring_label(p.values()),
        (p.rayleigh_xi1, p.rayleigh_xi2),
    )
