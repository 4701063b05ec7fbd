"""The dashboard works however it is served: the README's command as written (on a fresh copy of the checkout, in
a new virtual environment), the `panel` console script, ``python -m panel serve`` and scripts/serve.sh (the
container's command, with its own ``--num-threads 2``). Each runs the first view to the end in Chromium and one
study (the Campbell diagram) to the end; the server log carries no traceback. And CI runs the README's test
command, literally."""

import os
import re
import shutil
import subprocess
import sys
import tempfile
import time

import pytest
from browser_helpers import (
    ROOT,
    SERVE_WAYS,
    free_port,
    open_dashboard,
    open_view,
    set_inputs,
    start,
    start_server,
    stop_server,
    wait_status,
)

pytestmark = pytest.mark.browser


def readme_commands() -> tuple[str, str]:
    """(serve, test): the two bash blocks of the README's quick start, in order."""
    text = open(os.path.join(ROOT, "README.md")).read()
    quick = text.split("## Quick start", 1)[1].split("\n## ", 1)[0]
    blocks = re.findall(r"```bash\n(.*?)\n```", quick, re.S)
    assert len(blocks) == 2, f"the quick start should have exactly two commands, has {len(blocks)}"
    return blocks[0].strip(), blocks[1].strip()


def assert_clean_log(path: str) -> None:
    log = open(path).read()
    for bad in ("Traceback", "ModuleNotFoundError", "_pending_writes", "worker lost"):
        assert bad not in log, f"server log has {bad!r}:\n{log[-3000:]}"


def first_view_and_a_study(browser, url: str) -> None:
    page = open_dashboard(browser, url)  # waits until "run 1: done"
    open_view(page, "Campbell")
    set_inputs(page, "campbell", {"n": 5})
    start(page, "campbell")
    wait_status(page, "campbell", (": done,",), timeout_s=120)
    page.close()


def test_ci_runs_the_readme_test_command():
    _, test = readme_commands()
    ci = open(os.path.join(ROOT, ".ci", "run")).read()
    lines = [ln.strip() for ln in ci.splitlines() if ln.strip() and not ln.lstrip().startswith("#")]
    assert test in lines, f"CI does not run the README's test command {test!r}"


@pytest.mark.parametrize("how", SERVE_WAYS)
def test_first_view_and_a_study_run_however_it_is_served(browser, how):
    srv = start_server(how=how)
    try:
        first_view_and_a_study(browser, srv["url"])
        assert_clean_log(srv["proc"].log_path)  # while serving: Bokeh 3.10 logs a traceback for a socket cut at exit
    finally:
        stop_server(srv)


@pytest.mark.slow
def test_the_readme_serve_command_as_written_on_a_fresh_copy(browser):
    """The README's first command, character for character except the port (a free one instead of 5006), run by
    bash in a copy of the tracked files (a fresh clone of this working tree: no .venv, nothing installed)."""
    if shutil.which("git") is None:
        pytest.skip("git is needed to list the checkout's files")
    serve, _ = readme_commands()
    port = free_port()
    command = serve.replace("5006", str(port))
    with tempfile.TemporaryDirectory(prefix="rotor-fresh-") as fresh:
        files = subprocess.run(["git", "ls-files", "-z"], cwd=ROOT, capture_output=True, check=True).stdout
        for rel in filter(None, files.decode().split("\0")):
            if os.path.exists(os.path.join(ROOT, rel)):
                os.makedirs(os.path.dirname(os.path.join(fresh, rel)), exist_ok=True)
                shutil.copy2(os.path.join(ROOT, rel), os.path.join(fresh, rel))
        log = open(os.path.join(fresh, "serve.log"), "w+")
        env = {k: v for k, v in os.environ.items() if k not in ("VIRTUAL_ENV", "PYTHONPATH")}
        path = env.get("PATH", "").split(os.pathsep)
        env["PATH"] = os.pathsep.join(p for p in path if os.path.dirname(sys.executable) != p)  # this .venv off
        proc = subprocess.Popen(
            ["bash", "-c", command], cwd=fresh, stdout=log, stderr=subprocess.STDOUT, env=env, start_new_session=True
        )
        try:
            import urllib.request

            base = f"http://127.0.0.1:{port}"
            t0 = time.time()
            while True:
                assert proc.poll() is None, "the README's command ended:\n" + open(log.name).read()[-3000:]
                assert time.time() - t0 < 900, "not serving after 15 min:\n" + open(log.name).read()[-3000:]
                try:
                    if urllib.request.urlopen(base + "/liveness", timeout=2).status == 200:
                        break
                except OSError:
                    time.sleep(1.0)
            first_view_and_a_study(browser, base + "/dashboard")
            assert_clean_log(log.name)
        finally:
            os.killpg(proc.pid, 15)
            try:
                proc.wait(15)
            except subprocess.TimeoutExpired:
                os.killpg(proc.pid, 9)
