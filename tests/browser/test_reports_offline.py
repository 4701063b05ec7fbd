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


def test_a_run_report_prints_to_pdf(tmp_path):
    """`simulate --pdf`: the HTML report and its PDF, printed by headless Chromium with the plots drawn."""
    from rotor_core.cli import main

    pdf = tmp_path / "run.pdf"
    rc = main(
        ["simulate", "--preset", "passive", "--f-base", "100", "--amplitude", "2e-4", "--duration", "0.3"]
        + ["--pdf", str(pdf), "--json"]
    )
    assert rc == 0 and pdf.read_bytes()[:5] == b"%PDF-" and pdf.stat().st_size > 50_000
    assert (tmp_path / "run.html").exists()


def test_pdf_without_chromium_is_refused_before_the_run(tmp_path, monkeypatch, capsys):
    from rotor_core.cli import main

    monkeypatch.setenv("ROTOR_CHROMIUM", "no-such-browser")
    assert main(["simulate", "--pdf", str(tmp_path / "x.pdf")]) == 2
    assert "needs Chromium" in capsys.readouterr().err
