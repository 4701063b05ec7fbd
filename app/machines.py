"""The machines a dashboard session can run besides the built-in ones: model files uploaded to it and its
bearing-panel edits, each kept as a file on this server so its workers read it as they read any model file.

* An upload is a model file or a ROSS ``Rotor.save()`` file (TOML), refused before any work when it is too large,
  not UTF-8 TOML, names another file on the server (``extends`` may name a built-in model only: an upload must
  not make the server read its own files), fails the model's checks, or has more shaft elements than a page may
  run; it is checked whole in memory before it is written (:mod:`rotor_dashboard.uploads`: a refused file leaves
  nothing, and the session's folder goes with the session). It is stored under its content's hash (the same file
  twice is one machine) with the name it was uploaded as, so an edit of it can ``extends`` it by that name.
* An edit is a model file that ``extends`` the edited machine's file and replaces the edited stations whole
  (:mod:`rotor_core.model.writer`): it has its own name and digest, which every result cites, and its download
  runs from the command line beside the file it extends (a built-in by its name, an upload by its file name).
* Neither can travel in a shared link (a link names a built-in model or nothing): the page says so.
"""

from __future__ import annotations

import hashlib
from dataclasses import replace
from pathlib import Path

from rotor_core.model.builtin import FILES
from rotor_core.model.files import model_from_bytes
from rotor_core.model.schema import BearingStation, ModelFileError, RotorModel
from rotor_core.model.writer import extension_text

from .loop import on_loop
from .session_settings import OPERATING_POINT
from .uploads import safe_stem, store

#: an uploaded model file above this is refused (the drive line's file is 7 kB; ROSS's example 20 kB)
MAX_MODEL_BYTES = 300_000


def _safe_name(name: str) -> str:
    return safe_stem(name, "model") + ".toml"


def store_upload(data: bytes, filename: str, session: str) -> tuple[str, RotorModel]:
    """An uploaded model file checked in memory (its size here; the model's own checks, the solvers' element limit
    among them), then stored in the session's folder under its content's hash:
    (its path on this server, its model). A refused file leaves nothing behind."""
    if len(data) > MAX_MODEL_BYTES:
        raise ModelFileError(
            f"model file: {len(data):,} bytes, above the {MAX_MODEL_BYTES // 1000:,} kB a model file may have here"
        )
    model = model_from_bytes(data, _safe_name(filename))
    path = store().put(session, f"{hashlib.sha256(data).hexdigest()[:16]}/{_safe_name(filename)}", data)
    return str(path), model


def store_edit(
    base_spec: str, base: RotorModel, stations: list[BearingStation], changes: list[str], session: str
) -> str:
    """The file of ``base`` (the machine ``base_spec`` names: a built-in's name or a stored file) with
    ``stations`` in place of its own of the same names; ``changes`` are stated in its notes. Its path (in the
    session's folder: beside the upload it extends, or in ``edits/``)."""
    if base_spec in FILES:
        extends, folder = base_spec, "edits"
    else:
        extends, folder = Path(base_spec).name, Path(base_spec).parent.name
    notes = "Edited in the dashboard: " + "; ".join(changes) + "."
    text = extension_text(extends, f"{base.name}, edited", stations, notes)
    stem = Path(extends).stem if base_spec not in FILES else extends
    name = f"{stem}-edited-{hashlib.sha256(text.encode()).hexdigest()[:12]}.toml"
    return str(store().put(session, f"{folder}/{name}", text.encode()))


#: the fields the bearing panel edits, per part of a station: (part, field, label, unit)
EDITABLE = {
    "ball": (
        ("clearance_m", "clearance", "m"),
        ("contact_stiffness_n_m15", "contact stiffness", "N/m^1.5"),
        ("damping_ns_m", "damping", "N s/m"),
    ),
    "linear": (("kxx", "kxx", "N/m"), ("kyy", "kyy", "N/m"), ("cxx", "cxx", "N s/m"), ("cyy", "cyy", "N s/m")),
    "rigid": (("stiffness_n_m", "penalty stiffness", "N/m"),),
    "ring": (("stiffness_n_m", "stiffness", "N/m"), ("loss_factor", "loss factor", "-")),
    "support": (("mass_kg", "mass", "kg"), ("stiffness_n_m", "stiffness", "N/m"), ("damping_ns_m", "damping", "N s/m")),
    "station": (("outer_ring_mass_kg", "outer ring mass", "kg"),),
}


def edited_station(
    station: BearingStation, part: str, field: str, value: float, index: int | None = None
) -> BearingStation:
    """``station`` with one field changed: ``part`` "station", the law's kind ("ball"), "ring" or "support";
    ``index`` 0 or 1 picks x or y of an (x, y) pair."""
    if part == "station":
        return replace(station, **{field: value})
    target = station.law if part == station.law.kind else getattr(station, part)
    if target is None:
        raise ModelFileError(f"bearings ({station.name!r}).{part}: the station has none to edit")
    if index is not None:
        pair = list(getattr(target, field))
        pair[index] = value
        value = tuple(pair)
    changed = replace(target, **{field: value})
    return replace(station, **{"law" if part == station.law.kind else part: changed})


NODE_CHOICES = {"midspan": None, "left bearing": 0, "right bearing": -1}  # the paper's machine's


class MachineChoice:
    """The session's machine (mixed into :class:`~rotor_dashboard.session.DashboardSession`, whose ``machine``,
    ``rotor``, ``orbit_node`` and status parameters it sets): a built-in, an upload or an edit of either, the
    nodes an orbit can be drawn at, and the bearing panel's edits."""

    #: the unedited machine the edits in force apply to, and the edited stations by name
    _edit_base: str | None = None
    _edits: dict | None = None
    _edit_changes: list | None = None
    _keep_operating_point = False

    def machine_name(self) -> str:
        """How messages name the machine in force."""
        from rotor_core.model.resolve import PAPER, resolve_model

        return "the paper's machine" if self.machine == PAPER else f"model '{resolve_model(self.machine).name}'"

    def machine_shareable(self) -> bool:
        """A link can carry the machine (a built-in's name; not an upload or an edit, which live on this server)."""
        from rotor_core.model.builtin import NAMES

        return self.machine in NAMES

    def _add_machine(self, label: str, path: str) -> None:
        """``path`` offered in the machine selector as ``label`` (an older entry of that label replaced)."""
        names = (
            {k: v for k, v in self.param.machine.names.items() if k != label}
            if self.param.machine.names
            else {m: m for m in self.param.machine.objects}
        )
        names[label] = path
        self.param.machine.objects = names

    def _on_machine(self, event) -> None:
        """Another machine at the operating point in force: a model (its mirrors and its unbalance, unless this is
        an edit of the machine in force, which keeps the page's), or the paper's again (the preset's knobs)."""
        import param

        from rotor_core import RotorParams
        from rotor_core.model.resolve import MIRRORED, PAPER, bind_model, resolve_model

        edit = self._keep_operating_point
        if not edit:
            self._edit_base, self._edits, self._edit_changes = None, None, None
        # an edit keeps the page's operating point whole; another machine takes its file's [operating] table
        kept = {k: getattr(self.rotor, k) for k in ("unbalance_kgm", "unbalance_node", *OPERATING_POINT)}
        shaken = ""
        job = self.job
        with param.parameterized.batch_call_watchers(self.rotor):
            if event.new == PAPER:
                base = RotorParams.preset(self.preset)
                self.rotor.param.update(model=PAPER, unbalance_node=None, **{k: getattr(base, k) for k in MIRRORED})
            else:
                bind_model(self.rotor, event.new)
                if edit:
                    self.rotor.param.update(**kept)
                model = resolve_model(event.new)
                if self.rotor.base_amplitude_m > 0 and not any(st.support is not None for st in model.bearings):
                    self.rotor.base_amplitude_m = 0.0
                    shaken = (
                        "; it has no supports, so the foundation cannot shake it (its bearings act on a fixed "
                        "ground): base amplitude set to 0"
                    )
        choices = self.node_choices()
        self.param.orbit_node.objects = choices
        if not (edit and self.orbit_node in choices):
            self.orbit_node = "midspan"
        if self.job == job:  # else the run a changed knob started says what it runs
            stated = {} if edit or event.new == PAPER else resolve_model(event.new).operating.knobs()
            where = (
                "operating point from its file's [operating] table ("
                + ", ".join(f"{k} {v:g}" if isinstance(v, float) else f"{k} {v}" for k, v in stated.items())
                + ")"
                if stated
                else "operating point kept"
            )
            self.status = f"{self.machine_name()}" + ("; edited" if edit else "") + f"; {where}{shaken}"
        if shaken:  # stays at the top of the page: the operating point shown is not the one asked for
            self.link_notice = f"{self.machine_name()}{shaken}."
        if self.auto_run and self.view == "single run" and self.job == job:  # (a changed knob started one)
            self.start_run()

    def node_choices(self) -> list[str]:
        """The nodes the orbit can be drawn at: the paper's midspan and bearings; a model's midspan, each
        bearing, disk and coupling by name, and every node (RotorModel.named_nodes)."""
        from rotor_core.model.resolve import PAPER, resolve_model

        if self.machine == PAPER:
            return list(NODE_CHOICES)
        return ["midspan", *resolve_model(self.machine).named_nodes()]

    def node_index(self) -> int:
        from rotor_core.model.resolve import PAPER, resolve_model

        if self.machine != PAPER and self.orbit_node != "midspan":
            return resolve_model(self.machine).named_nodes()[self.orbit_node]
        n = NODE_CHOICES[self.orbit_node]
        return self.rotor.middle_node if n is None else (self.rotor.n_elements if n == -1 else n)

    @on_loop
    def load_model_file(self, data: bytes, filename: str) -> str | None:
        """An uploaded model file as the machine (checked as a whole first); the reason if refused."""
        try:
            path, model = store_upload(data, filename, self.session_key)
        except (ModelFileError, ValueError, OSError) as e:  # OSError: this server could not store it
            self.input_error = str(e)
            self.link_notice = f"The uploaded model file was refused: {e}. The page keeps {self.machine_name()}."
            return self.input_error
        self.input_error = ""
        self.link_notice = ""
        self._add_machine(f"upload: {model.name}", path)
        self.machine = path
        return None

    @on_loop
    def edit_bearing(self, name: str, part: str, field: str, value: float, index: int | None = None) -> str | None:
        """One field of the bearing station ``name`` changed (see :func:`edited_station`): the machine becomes an
        edit of the unedited one (a model file extending its file), checked as a whole first; the reason if
        refused (the machine in force is kept)."""
        import math

        from rotor_core.model.resolve import PAPER, resolve_model

        try:
            if self.machine == PAPER:
                raise ModelFileError("the paper's machine is edited with its own parameters (advanced section)")
            if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
                raise ModelFileError(f"{name} {part}.{field}: must be a finite number, got {value!r}")
            base_spec = self._edit_base or self.machine
            base = resolve_model(base_spec)
            edits = dict(self._edits or {})
            station = edits.get(name) or next((b for b in base.bearings if b.name == name), None)
            if station is None:
                raise ModelFileError(f"no bearing named {name!r} in {base.name!r}")
            edits[name] = edited_station(station, part, field, float(value), index)
            axis = "" if index is None else ".xy"[index + 1]
            changes = [c for c in (self._edit_changes or []) if not c.startswith(f"{name} {part}.{field}{axis} ")]
            changes.append(f"{name} {part}.{field}{axis} = {float(value):g}")
            path = store_edit(base_spec, base, [edits[k] for k in edits], changes, self.session_key)
            model = resolve_model(path)  # the whole edited model checked (a ring without a support, a bad value)
        except (ModelFileError, ValueError, OSError) as e:
            self.input_error = str(e)
            self.status = f"edit refused: {e}"
            self.edit_refusals += 1  # the bearing panel shows the values in force again
            return self.input_error
        self.input_error = ""
        self._edit_base, self._edits, self._edit_changes = base_spec, edits, changes
        self._add_machine(f"{base.name}, edited", path)
        self._keep_operating_point = True
        try:
            self.machine = path
        finally:
            self._keep_operating_point = False
        self.status = f"model '{model.name}': " + "; ".join(changes)
        return None

    def machine_file(self) -> str | None:
        """The file of the machine in force (None for the paper's, which its parameters describe)."""
        from rotor_core.model.resolve import PAPER, model_path

        return None if self.machine == PAPER else str(model_path(self.machine))
