"""Ctrl-C is honoured by every command: exit 130 within a second, what finished kept (a sweep's finished rows,
saved and marked partial), no fake failed row, no half-written file."""

import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

LONG = {
    "simulate": ["simulate", "--duration", "60", "--discard", "0", "--yes"],
    "runup": ["runup", "--to-rpm", "20000", "--alpha", "20", "--yes"],
    "bifurcation": ["bifurcation", "--amplitude", "2e-4", "--f-base", "10:300:40", "--no-progress"],
    "frc": ["frc", "--amplitude", "2e-4", "--f-base", "10:300:2000", "--check", "0"],
}


def _start(argv, tmp_path):
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    return subprocess.Popen(
        [sys.executable, "-m", "rotor_core", *argv],
        cwd=tmp_path,
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )


def _interrupt(proc, after_s: float) -> tuple[int, float, str]:
    time.sleep(after_s)
    assert proc.poll() is None, proc.communicate()
    t0 = time.perf_counter()
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=30)
    return proc.returncode, time.perf_counter() - t0, err


@pytest.mark.parametrize("command", list(LONG))
def test_ctrl_c_stops_a_command_with_exit_130_within_a_second(command, tmp_path):
    rc, took, err = _interrupt(_start(LONG[command], tmp_path), 6.0)
    assert rc == 130, err
    assert "internal error" not in err and "Traceback" not in err, err
    assert took < 1.5, took  # 1 s asked; the interpreter's own shutdown is in the figure


def test_ctrl_c_during_a_sweep_keeps_its_finished_rows_marked_partial(tmp_path):
    argv = [
        "sweep",
        "--f-base",
        "10:300:200",
        "--duration",
        "0.5",
        "--discard",
        "0",
        "--workers",
        "1",
        "--no-progress",
        "--out",
        "x.npz",
    ]
    rc, took, err = _interrupt(_start(argv, tmp_path), 7.0)
    assert rc == 130 and "interrupted:" in err and "partial" in err, err
    with np.load(tmp_path / "x.npz") as z:
        status = list(z["col_status"])
    assert 0 < len(status) < 201 and not any("SystemError" in str(s) for s in status)
    assert "partial" in str(np.load(tmp_path / "x.npz")["meta_json"])
    assert sorted(os.listdir(tmp_path)) == ["x.csv", "x.npz"]  # no temporary file left
