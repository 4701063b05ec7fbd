"""The studies report (issue: reproduce) opens fully offline in headless Chromium."""

import subprocess
import sys

import pytest  # noqa: E402

pytestmark = pytest.mark.browser


def test_reproduce_report_opens_offline(browser, tmp_path):
    out = tmp_path / "rep"
    subprocess.run(
        [
            sys.executable,
            "-m",
            "rotor_core",
            "reproduce",
            "--quick",
            "--only",
            "fig6,fig9",
            "--out",
            str(out),
            "--no-progress",
        ],
        check=True,
        timeout=600,
    )
    ctx = browser.new_context()
    page = ctx.new_page()
    errors, external, failed = [], [], []
    page.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
    page.on("requestfailed", lambda r: failed.append(r.url))
    page.route(
        "**/*",
        lambda route: (
            route.continue_()
            if route.request.url.startswith("file:")
            else (external.append(route.request.url), route.abort())
        ),
    )
    page.goto((out / "report.html").as_uri())
    page.wait_for_timeout(2000)
    assert external == [] and failed == [] and errors == []
    assert page.locator("canvas").count() > 5
    assert (out / "report_data.json").stat().st_size > 1000
    ctx.close()
