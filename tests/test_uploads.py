"""The server's store of uploads (issue 35): checked before written, bounded per session and per server, gone with
the session and with the server, and no server path in what a session downloads."""

import os
import signal
import subprocess
import sys
import tempfile
import textwrap
import time
from pathlib import Path

import pytest
from rotor_dashboard import uploads
from rotor_dashboard.machines import store_upload
from rotor_dashboard.uploads import QuotaError, UploadStore, public, scrub_text, sweep_stale
from test_hostile_files import model_text


@pytest.fixture
def fresh_store(tmp_path, monkeypatch):
    s = UploadStore(temp=tmp_path)
    monkeypatch.setattr(uploads, "_store", s)
    yield s
    s.close()


def _files(folder: Path) -> list[Path]:
    return [p for p in folder.rglob("*") if p.is_file()] if folder.exists() else []


@pytest.mark.parametrize(
    "data",
    [
        b"a = " + b"[" * 5000 + b"]" * 5000,
        model_text(support_mass="1e300").encode(),
        model_text(elements=301).encode(),
        b'extends = "/etc/passwd"\n',
        b"\xff\xfe not text",
    ],
    ids=["deep", "1e300-kg", "301-elements", "extends-a-server-file", "not-utf8"],
)
def test_a_refused_model_file_leaves_nothing_on_the_server(data, fresh_store):
    with pytest.raises(ValueError) as e:
        store_upload(data, "fan.toml", "s1")
    assert "\n" not in str(e.value) and len(str(e.value)) < 400
    assert _files(fresh_store.root) == []


def test_an_accepted_model_is_stored_once_in_its_session_and_goes_with_it(fresh_store):
    path, model = store_upload(model_text().encode(), "fan.toml", "s1")
    again, _ = store_upload(model_text().encode(), "fan.toml", "s1")
    assert path == again and Path(path).read_text() == model_text() and model.source == "fan.toml"
    assert Path(path).is_relative_to(fresh_store.folder("s1"))
    fresh_store.drop("s1")
    assert not Path(path).exists() and not fresh_store.folder("s1").exists()


def test_quotas_per_session_and_per_server(fresh_store, monkeypatch):
    monkeypatch.setattr(uploads, "MAX_SESSION_FILES", 3)
    monkeypatch.setattr(uploads, "MAX_SESSION_BYTES", 1000)
    monkeypatch.setattr(uploads, "MAX_SERVER_BYTES", 1500)
    for k in range(3):
        fresh_store.put("a", f"f{k}", b"x" * 100)
    with pytest.raises(QuotaError, match="3 files"):
        fresh_store.put("a", "f3", b"x")
    with pytest.raises(QuotaError, match="1 kB"):
        fresh_store.put("b", "big", b"x" * 1001)
    fresh_store.put("b", "f0", b"x" * 900)
    with pytest.raises(QuotaError, match="this server holds"):
        fresh_store.put("c", "f0", b"x" * 400)
    assert len(_files(fresh_store.root)) == 4  # the refused ones were never written
    fresh_store.drop("a")
    fresh_store.put("c", "f0", b"x" * 400)  # room again once a session has gone


def test_a_killed_servers_store_is_swept_and_a_live_ones_kept(tmp_path):
    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()
    stale = tmp_path / f"{uploads.PREFIX}{dead.pid}-abc"
    live = tmp_path / f"{uploads.PREFIX}{os.getppid()}-def"
    for folder in (stale, live):
        (folder / "s").mkdir(parents=True)
        (folder / "s" / "f.toml").write_text("x")
    assert sweep_stale(tmp_path) == [stale]
    assert not stale.exists() and live.exists()


@pytest.mark.parametrize("how", ["exit", "sigterm"])
def test_the_store_goes_when_the_server_stops(how, tmp_path):
    script = textwrap.dedent(
        """
        import sys, time
        from rotor_dashboard.uploads import store
        path = store().put("s", "f.toml", b"x")
        print(path, flush=True)
        if sys.argv[1] == "sigterm":
            time.sleep(60)
        sys.stdin.readline()  # exit when told
        """
    )
    proc = subprocess.Popen(
        [sys.executable, "-c", script, how], stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True
    )
    path = Path(proc.stdout.readline().strip())
    assert path.exists()
    if how == "sigterm":
        proc.send_signal(signal.SIGTERM)
    else:
        proc.stdin.write("\n")
        proc.stdin.flush()
    rc = proc.wait(timeout=30)
    assert rc == (-signal.SIGTERM if how == "sigterm" else 0)
    deadline = time.time() + 5
    while path.parent.parent.exists() and time.time() < deadline:
        time.sleep(0.05)
    assert not path.parent.parent.exists(), "the server's store outlived it"


def test_no_server_path_in_what_a_session_downloads():
    temp = tempfile.gettempdir()
    server = f"{temp}/rotor-uploads-123-xyz/0123abcd/4567/fan.toml"
    values = {"model": server, "spec": {"motion": {"record_path": f"{temp}/rotor-uploads-1-a/s/records/r.npz"}}}
    assert public(values) == {"model": "fan.toml", "spec": {"motion": {"record_path": "r.npz"}}}
    assert public({"model": "tail-rotor-driveline", "n": [1, 2]}) == {"model": "tail-rotor-driveline", "n": [1, 2]}
    html = f'<p>Model "fan" (digest 1, {server})</p><td>{server}</td>'
    assert scrub_text(html) == '<p>Model "fan" (digest 1, fan.toml)</p><td>fan.toml</td>'
