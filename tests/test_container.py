"""The container recipe stays buildable and pinned (no Docker engine runs here, so it is checked, not built):
a full-version base image, every COPY source present, and the lock pinning every dependency the app
installs, with the versions this suite runs on Python 3.11."""

import re
import sys
from importlib.metadata import requires, version
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DOCKERFILE = (ROOT / "Dockerfile").read_text()
LOCK = {
    m.group(1).lower().replace("_", "-"): m.group(2)
    for m in re.finditer(r"^([A-Za-z0-9_.-]+)==(\S+)$", (ROOT / "requirements/constraints.txt").read_text(), re.M)
}


def test_base_image_is_pinned_to_a_full_version():
    m = re.search(r"^FROM python:(\d+)\.(\d+)\.(\d+)-slim-\w+$", DOCKERFILE, re.M)
    assert m, "FROM must name python:X.Y.Z-slim-<debian>"
    lock_python = re.search(r"Python (\d+\.\d+\.\d+)", (ROOT / "requirements/constraints.txt").read_text())
    assert lock_python and lock_python.group(1) == ".".join(m.groups())  # the lock was made on that Python


def test_every_copied_path_exists_and_the_command_is_the_serve_script():
    for line in re.findall(r"^COPY (.+) \S+$", DOCKERFILE, re.M):
        for src in line.split():
            assert (ROOT / src).exists(), src
    assert 'CMD ["sh", "scripts/serve.sh"]' in DOCKERFILE and "-c requirements/constraints.txt" in DOCKERFILE


def test_the_lock_pins_every_app_dependency():
    deps = [r for r in requires("rotor-core") if "extra ==" not in r or 'extra == "app"' in r]
    for req in deps:
        name = re.match(r"[A-Za-z0-9_.-]+", req).group(0).lower().replace("_", "-")
        assert name in LOCK, f"{name} is not in requirements/constraints.txt (run scripts/lock.sh)"


@pytest.mark.skipif(sys.version_info[:2] != (3, 11), reason="the lock is for the container's Python 3.11")
def test_the_suite_runs_the_locked_versions_of_the_core_libraries():
    for name in ("numpy", "scipy", "numba", "param", "panel", "bokeh"):
        assert version(name) == LOCK[name], f"{name}: installed {version(name)}, locked {LOCK[name]}"


def test_every_package_of_the_checkout_is_installed():
    """pyproject lists its packages by hand (app/ installs as rotor_dashboard): a new subpackage left off the list
    would be missing from a non-editable install (the container's), not from the checkout the tests run in."""
    import tomllib

    conf = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]
    app = ROOT / "app"
    found = {".".join(p.parent.relative_to(ROOT).parts) for p in (ROOT / "rotor_core").rglob("__init__.py")} | {
        ".".join(("rotor_dashboard", *p.parent.relative_to(app).parts)) for p in app.rglob("__init__.py")
    }
    assert set(conf["packages"]) == found
    assert conf["package-dir"]["rotor_dashboard"] == "app" and (ROOT / "app" / "__init__.py").exists()


def test_every_serving_command_bounds_browser_messages_to_what_an_upload_needs():
    """The README's command, scripts/serve.sh and the browser suite's server all set the websocket message limit
    the session states, and it lets the largest upload the page allows through (base64, 4/3, plus its envelope)."""
    pytest.importorskip("panel")
    from rotor_dashboard.session import MAX_UPLOAD_BYTES, WEBSOCKET_MAX_MESSAGE_BYTES

    flag = f"--websocket-max-message-size {WEBSOCKET_MAX_MESSAGE_BYTES}"
    readme = (ROOT / "README.md").read_text()
    serve = next(line for line in readme.splitlines() if "/panel serve app/dashboard.py" in line)
    assert flag in serve
    assert flag in (ROOT / "scripts/serve.sh").read_text().replace("\\\n  ", "")
    helpers = (ROOT / "tests/browser/browser_helpers.py").read_text()
    assert '"--websocket-max-message-size",\n            str(WEBSOCKET_MAX_MESSAGE_BYTES)' in helpers
    assert 4 / 3 * MAX_UPLOAD_BYTES + 64_000 < WEBSOCKET_MAX_MESSAGE_BYTES < 20_000_000
