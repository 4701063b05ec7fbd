"""The studies report (issue: reproduce) opens fully offline in headless Chromium."""

import subprocess
import sys

import pytest  # noqa: E402
from browser_helpers import open_offline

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
    seen = open_offline(browser, out / "report.html", 2000)
    assert seen["external"] == [] and seen["failed"] == [] and seen["errors"] == []
    assert seen["canvases"] > 5
    assert (out / "report_data.json").stat().st_size > 1000
