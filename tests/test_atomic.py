"""Outputs are whole or absent: a write interrupted by Ctrl-C or a full disk leaves the old file (or none) and no
temporary file beside it; a completed write replaces the old file with the usual permissions."""

import errno
import os

import numpy as np
import pytest

from rotor_core.atomic import atomic_open, atomic_path


def _interrupting_savez(exc):
    real = np.savez_compressed

    def savez(path, **arrays):  # writes part of the file, then fails as a full disk or a Ctrl-C would
        real(path, **arrays)
        with open(path if str(path).endswith(".npz") else f"{path}.npz", "r+b") as fh:
            fh.truncate(100)
        raise exc

    return savez


@pytest.mark.parametrize("exc", [KeyboardInterrupt(), OSError(errno.ENOSPC, "No space left on device")])
def test_an_interrupted_result_save_leaves_the_old_file_and_no_partial_one(tmp_path, monkeypatch, exc):
    from rotor_core import RotorParams, Simulation
    from rotor_core.results import SimulationResult

    result = Simulation(RotorParams.preset("passive")).run(duration_s=0.01, discard_s=0.0)
    path = tmp_path / "run.npz"
    result.save(path)
    before = path.read_bytes()
    monkeypatch.setattr(np, "savez_compressed", _interrupting_savez(exc))
    with pytest.raises(type(exc)):
        result.save(path)
    assert path.read_bytes() == before and os.listdir(tmp_path) == ["run.npz"]
    assert SimulationResult.load(path).n_steps == result.n_steps


def test_a_completed_write_replaces_the_file_with_the_usual_permissions(tmp_path):
    path = tmp_path / "out.json"
    path.write_text("old")
    with atomic_open(path) as fh:
        fh.write("new")
        assert path.read_text() == "old"  # not there until complete
    assert path.read_text() == "new" and os.listdir(tmp_path) == ["out.json"]
    umask = os.umask(0)
    os.umask(umask)
    assert path.stat().st_mode & 0o777 == 0o666 & ~umask
    with pytest.raises(RuntimeError), atomic_path(tmp_path / "never.npz") as tmp:
        assert tmp.endswith(".npz")
        raise RuntimeError("fails before completion")
    assert os.listdir(tmp_path) == ["out.json"]
