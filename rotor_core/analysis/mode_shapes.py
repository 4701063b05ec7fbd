"""Mode shapes as an engineer reads them (issue 38 item 2, command line and JSON): each mode's deflection along
the shaft in both planes, its whirl orbit at every station, and where its strain energy is.

From a mode's eigenvector v (complex: x(t) = Re(v e^{lambda t})), normalised so that the largest orbit's
semi-major axis is 1 and its phase is 0 there. At each shaft node the orbit is an ellipse: semi-major ``a_f +
a_b`` and semi-minor ``|a_f - a_b|`` with ``a_f = |X + i Y| / 2`` its forward circle and ``a_b = |X - i Y| / 2``
its backward one; the node whirls forward where ``a_f > a_b``. The strain energy ``Re(v^H K_e v) / 2`` of each
element's stiffness (the rotor: shafts and couplings; each bearing: its law's tangent about static equilibrium;
each ring; each support's springs) as a share of their sum says what the mode is: a bending mode strains the
shaft, a rigid-body mode on soft supports strains the bearings or rings.
"""

from __future__ import annotations

import numpy as np


def _kind(element) -> str:
    from ..elements import Shaft, Support

    if isinstance(element, Shaft):
        return "rotor"
    if isinstance(element, Support):
        return "support"
    name = type(element).__name__.lower()
    return "bearing" if "bearing" in name else "ring" if "ring" in name else name  # "bearing" holds "ring"


def element_stiffnesses(system, lin) -> list[tuple[str, np.ndarray]]:
    """(label, stiffness on every DOF) of each element: the rotor (shafts and couplings), and each station's
    bearing (its linear part, and a nonlinear law's tangent about static equilibrium), ring and support, named by
    the station."""
    names = {st.key: st.name for st in system.model.bearings} if system.model is not None else {}
    n = system.n_dof
    out = []
    for e in system.elements:
        K = np.zeros((n, n))
        for b in e.blocks():
            if b.stiffness is not None:
                idx = system.dofs.indices(b.dofs)
                K[np.ix_(idx, idx)] += b.stiffness
        key = getattr(e, "side", None)
        kind = _kind(e)
        out.append((kind if key is None else f"{kind} at {names.get(key, key)}", K))
    S = system.selection
    for k, (link, sl) in enumerate(zip(system.links.links, system.links.slices)):
        T = np.zeros_like(lin.bearing_stiffness)
        T[sl, sl] = lin.bearing_stiffness[sl, sl]
        key = getattr(link, "side", None)
        out.append((f"bearing at {names.get(key, key)}" if key is not None else f"link {k}", S.T @ T @ S))
    return out


def _merged(parts: list[tuple[str, float]]) -> dict:
    out: dict = {}
    for label, e in parts:
        out[label] = out.get(label, 0.0) + e
    return out


def energy_shares(parts: list, V: np.ndarray) -> list[dict]:
    """Each column of ``V`` (mode shapes)'s strain energy Re(v^H K_e v) / 2 by element, as shares of their sum
    (those above 1e-6 of it); all columns at once, a product a part."""
    energies = [(label, 0.5 * np.real(np.einsum("ij,ij->j", np.conj(V), K @ V))) for label, K in parts]
    out = []
    for j in range(V.shape[1]):
        e = {k: max(float(v), 0.0) for k, v in _merged([(label, col[j]) for label, col in energies]).items()}
        total = sum(e.values()) or 1.0
        out.append({label: x / total for label, x in e.items() if x > 1e-6 * total})
    return out


def mode_shape(system, lin, modes, index: int, parts: list | None = None) -> dict:
    """Mode ``index`` of ``modes`` as a shape: per shaft node (``node_z_m``), the normalised complex x and y,
    the orbit's semi-major and semi-minor axes and whirl; the strain energy shares by element. ``parts``: the
    elements' stiffnesses (:func:`element_stiffnesses`), to make once for many modes of one system."""
    d = system.dofs
    v = modes.shapes[:, index]
    X, Y = v[d.shaft_indices("x")], v[d.shaft_indices("y")]
    a_f, a_b = 0.5 * np.abs(X + 1j * Y), 0.5 * np.abs(X - 1j * Y)
    semi = a_f + a_b
    k = int(np.argmax(semi))
    scale = semi[k] * np.exp(1j * np.angle(X[k] if abs(X[k]) >= abs(Y[k]) else Y[k]))
    if scale == 0:
        scale = 1.0
    X, Y = X / scale, Y / scale
    a_f, a_b = a_f / abs(scale), a_b / abs(scale)
    parts = element_stiffnesses(system, lin) if parts is None else parts
    shares = energy_shares(parts, v[:, None])[0]
    return dict(
        index=int(index),
        freq_hz=float(modes.frequencies_hz[index]),
        damping_ratio=float(modes.damping_ratios[index]),
        whirl=modes.whirl[index],
        node_z_m=[float(z) for z in system.shaft.node_z_m],
        x_re=X.real.tolist(),
        x_im=X.imag.tolist(),
        y_re=Y.real.tolist(),
        y_im=Y.imag.tolist(),
        semi_major=(a_f + a_b).tolist(),
        semi_minor=np.abs(a_f - a_b).tolist(),
        node_whirl=[
            "forward" if f > b * (1 + 1e-6) else "backward" if b > f * (1 + 1e-6) else "planar"
            for f, b in zip(a_f, a_b)
        ],
        strain_energy_share=shares,
    )


def vibrating_shapes(system, lin, modes, n: int) -> list[dict]:
    """The first ``n`` vibration modes' shapes (rigid, overdamped and relaxation modes left out)."""
    from ..modal import NON_VIBRATING

    vib = [i for i, w in enumerate(modes.whirl) if w not in NON_VIBRATING]
    parts = element_stiffnesses(system, lin)
    return [mode_shape(system, lin, modes, i, parts) for i in vib[:n]]


def shape_text(shape: dict) -> str:
    """Two lines: the shape's semi-major axis along the shaft (node by node, largest 1) and its energy shares."""
    along = " ".join(f"{a:.2f}" for a in shape["semi_major"])
    shares = ", ".join(
        f"{k} {100 * v:.1f}%" for k, v in sorted(shape["strain_energy_share"].items(), key=lambda kv: -kv[1])
    )
    return f"    orbit size along the shaft (node 0 ->): {along}\n    strain energy: {shares}"
