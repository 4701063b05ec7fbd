"""Which machine a set of parameters runs: ``RotorParams.model`` names it.

``"paper"`` is the paper's machine built from the knobs themselves (:func:`~.paper.paper_model`). Any other
value is a built-in model's name (:data:`~.builtin.NAMES`) or a model file's path (a model file or a ROSS
``Rotor.save()`` file): the machine is then the file's, and the knobs that describe the paper's machine (the
shaft, bearing, ring and support groups, and gravity) are not used. :func:`bind_model` sets the knobs that
mirror the model (its node count, largest clearance, B_N, gravity), so that what is derived from the parameters
(the time step, the midspan node, the divergence bound, f_vc) is the model's, takes the file's ``[operating]``
speed and foundation sine where it states them, and takes the model's unbalance as the operating point's
(``--unbalance`` may change its amount: the unbalance force comes from the parameters, at the model's unbalance
node); the command line refuses a paper knob given beside a model (:data:`MODEL_KNOBS`).
"""

from __future__ import annotations

from pathlib import Path

from ..errors import ModelError
from ..limits import MAX_NODES
from ..param_fields import FIELDS
from .builtin import FILES, NAMES
from .schema import RotorModel

PAPER = "paper"

#: knobs that describe the paper's machine: a model file gives these itself
MODEL_KNOBS = frozenset(name for name, f in FIELDS.items() if f.group in ("shaft", "bearings", "rings", "supports")) | {
    "gravity_m_s2"
}

#: knobs set from a model (mirrored_values): they describe it in what the solvers derive
MIRRORED = ("n_elements", "clearance_m", "b_n", "gravity_m_s2", "rotor_damping_frame")

_cache: dict = {}


def model_path(spec: str) -> Path:
    """The file a model name or path stands for (a built-in's own file, or the path)."""
    return FILES[spec] if spec in FILES else Path(spec)


def resolve_model(spec: str) -> RotorModel:
    """The description ``spec`` names (not "paper": that one is built from the knobs). Read once per file
    version (path, size and modification time)."""
    from .files import load_model

    if spec == PAPER:
        raise ValueError("the paper's model is built from the parameters: use paper_model(p)")
    path = model_path(spec)
    if spec not in FILES and not path.is_file():
        raise ModelError(f"model {spec!r}: not a built-in model ({', '.join(NAMES)}) and not a file")
    stat = path.stat()
    key = (str(path.resolve()), stat.st_size, stat.st_mtime_ns)
    if key not in _cache:
        model = load_model(path)
        if spec in FILES:
            from dataclasses import replace

            model = replace(model, source=f"built-in {spec}")
        _cache[key] = model
    return _cache[key]


def mirrored_values(model: RotorModel) -> dict:
    """The knob values that mirror a model, so that what the solvers derive from the parameters is the
    model's (``RotorParams.check`` holds them equal)."""
    balls = [b.law for b in model.bearings if hasattr(b.law, "b_n")]  # laws with a clearance and a VC tone
    n_elements = model.n_nodes - 1  # shaft elements and the couplings' links: RotorParams.n_elements' bounds
    if not 2 <= n_elements <= MAX_NODES - 1:
        raise ModelError(f"model {model.name!r}: {model.n_nodes} nodes; the solvers take 3 to {MAX_NODES}")
    return dict(
        n_elements=n_elements,  # the midspan node is n_elements // 2
        # the divergence bound and the Newton and settling scales count in the largest clearance
        clearance_m=max((b.clearance_m for b in balls), default=0.0),
        b_n=max((b.b_n for b in balls), default=None),  # the time step resolves the fastest VC tone
        gravity_m_s2=model.gravity_m_s2,
        rotor_damping_frame=model.damping.frame,  # what alpha M damps (the shaken foundation's frame or inertial)
    )


def bind_model(p, spec: str):
    """``p`` set to run the machine ``spec`` names: its mirror knobs set, and its unbalance (amount and node)
    the model's, which the command line's ``--unbalance`` may then change ("paper" leaves ``p`` as it is)."""
    if spec == PAPER:
        p.model = spec
        return p
    model = resolve_model(spec)
    unbalance = model.unbalances[0] if model.unbalances else None
    p.param.update(
        model=spec,
        unbalance_kgm=unbalance.amount_kgm if unbalance else 0.0,
        unbalance_node=unbalance.node if unbalance else None,
        **mirrored_values(model),
        **model.operating.knobs(),  # the file's own operating point, where it states one
    )
    return p


def speed_text(p) -> str:
    """Where the speed a result is at came from, in words: the model file's [operating] speed, or the default
    (the paper's) where a model states none; "" where it was given (a flag, a slider)."""
    if p.model == PAPER:
        return ""
    stated = resolve_model(p.model).operating.speed_rpm
    if stated is not None and stated == p.speed_rpm:
        return "the model's operating speed"
    if stated is None and p.speed_rpm == type(p).param["speed_rpm"].default:
        return "the default, the paper's: the model file states no [operating] speed_rpm"
    return ""


def check_bound(p) -> None:
    """Refuse parameters whose mirror knobs are not their model's (set ``model`` with :func:`bind_model`)."""
    if p.model == PAPER:
        return
    model = resolve_model(p.model)  # checked when it was read
    for name, value in mirrored_values(model).items():
        if getattr(p, name) != value:
            raise ModelError(
                f"{name} = {getattr(p, name)!r} but model {p.model!r} has {value!r}: a model's {name} is its "
                "file's (set the model with rotor_core.model.resolve.bind_model, or --model)"
            )
    if p.unbalance_node is not None and p.unbalance_node >= model.n_nodes:
        raise ModelError(
            f"unbalance_node {p.unbalance_node} is not a node of model {p.model!r} (0..{model.n_nodes - 1})"
        )


def vc_ratio(p) -> float | None:
    """B_N, the VC line's slope on a Campbell diagram, or None where the machine has no ball bearing (no VC
    tone: a rigid- or linear-bearing model, which before drew the paper's geometric 3.085 as its VC line)."""
    if p.model != PAPER and p.b_n is None:
        return None
    return p.b_n_used


def machine_text(values) -> str:
    """A few words naming the machine a result is of: "ring skew" (the paper's) or "model 'name' (digest)"."""
    get = values.get if isinstance(values, dict) else (lambda k, d=None: getattr(values, k, d))
    spec = get("model", PAPER) or PAPER
    if spec == PAPER:
        return f"ring {get('ring_model')}"
    m = resolve_model(spec)
    return f"model {m.name!r} ({m.digest()})"


def ring_label(values: dict) -> str:
    """The ring law a result names: the paper's knob, or a model's rings' laws ("hysteretic", "no ring")."""
    if values.get("model", PAPER) == PAPER:
        return values["ring_model"]
    laws = sorted({b.ring.law for b in resolve_model(values["model"]).bearings if b.ring is not None})
    return "/".join(laws) if laws else "no ring"


def bearing_nodes(values: dict) -> list[int]:
    """The shaft nodes carrying bearings: the paper's two ends, or a model's stations' nodes."""
    if values.get("model", PAPER) == PAPER:
        return [0, values["n_elements"]]
    return list(dict.fromkeys(b.node for b in resolve_model(values["model"]).bearings))


def unused_knobs(values: dict) -> frozenset:
    """The knobs a result's parameters hold that its machine does not use (a model's: the paper's)."""
    return frozenset() if values.get("model", PAPER) == PAPER else MODEL_KNOBS - set(MIRRORED)


def damping_text(model: RotorModel) -> str:
    """The rotor's stated damping in words: its stationary (Rayleigh) part, then any rotating damping."""
    d = model.damping
    if d.kind == "rayleigh_ratios":
        text = "Rayleigh " + "/".join(f"{100 * x:g}%" for x in d.xi) + " at " + "/".join(f"{f:g}" for f in d.at_hz)
        text += f" Hz ({d.frame} frame)"
    elif d.kind == "rayleigh":
        text = f"Rayleigh alpha {d.alpha_1_s:g} 1/s, beta {d.beta_s:g} s ({d.frame} frame)"
    else:
        text = "no rotor damping"
    rotating = rotating_damping_text(model)
    return f"{text}, {rotating}" if rotating else text


def rotating_damping_text(model: RotorModel) -> str:
    """The damping stated to spin with the rotor (sections' beta_r, couplings' rotating dampers), or ""."""
    parts = []
    betas = sorted({sec.rotating_beta_s for sh in model.shafts for sec in sh.sections if sec.rotating_beta_s > 0})
    if betas:
        parts.append("beta_r " + "/".join(f"{b:g}" for b in betas) + " s on shaft sections")
    for c in model.couplings:
        if c.rotating_lateral_damping_ns_m > 0 or c.rotating_angular_damping_nms_rad > 0:
            parts.append(
                f"{c.rotating_lateral_damping_ns_m:g} N s/m, {c.rotating_angular_damping_nms_rad:g} N m s/rad in "
                f"coupling {c.name!r}"
            )
    return ("rotating damping " + "; ".join(parts)) if parts else ""


def model_assumptions(v: dict) -> dict:
    """:func:`rotor_core.params.assumptions` for a model: the model (name, digest), its rings' laws, its stated
    rotor damping, and the run's imperfection, B_N and divergence bound."""
    m = resolve_model(v["model"])
    rings = sorted({b.ring.law for b in m.bearings if b.ring is not None})
    return dict(
        rotor_model=dict(name=m.name, digest=m.digest()),
        ring_laws=rings,
        rotor_damping=damping_text(m),
        imperfection_m=v.get("imperfection_m", 0.0),
        b_n=v["b_n"],
        divergence_clearances=v.get("divergence_clearances"),
    )


def model_assumption_text(a: dict) -> str:
    rings = ("/".join(a["ring_laws"]) + " rings") if a["ring_laws"] else "no rings"
    b_n = "none" if a["b_n"] is None else f"{a['b_n']:g}"
    return (
        f"model {a['rotor_model']['name']!r} ({a['rotor_model']['digest']}), {rings}, {a['rotor_damping']}, "
        f"imperfection {a['imperfection_m'] * 1e9:g} nm, B_N {b_n}"
    )


def system_model(p) -> RotorModel:
    """The description ``p`` runs."""
    from .paper import paper_model

    return paper_model(p) if p.model == PAPER else resolve_model(p.model)
