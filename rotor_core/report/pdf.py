"""PDF of an offline HTML report, printed by headless Chromium (the browser the test suite already drives).

Why Chromium: the report's plots are Bokeh canvases drawn by JavaScript, so only a browser prints them as they
look; no Python PDF writer renders them. Without Chromium the caller gets a clear ValueError naming what to
install, and the HTML report is still there.
"""

from __future__ import annotations

import os
import shutil
import subprocess
from pathlib import Path

from ..atomic import atomic_path

BROWSERS = ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable")


def find_chromium() -> str | None:
    """The first Chromium-family executable on PATH (or $ROTOR_CHROMIUM)."""
    exe = os.environ.get("ROTOR_CHROMIUM")
    if exe:
        return exe if shutil.which(exe) else None
    return next((shutil.which(b) for b in BROWSERS if shutil.which(b)), None)


def html_to_pdf(html_path: str, pdf_path: str, timeout_s: float = 180.0, render_ms: int = 15000) -> str:
    """Print ``html_path`` to ``pdf_path`` (after ``render_ms`` of virtual time for the plots to draw)."""
    exe = find_chromium()
    if exe is None:
        raise ValueError(
            "a PDF needs Chromium (apt-get install chromium, or set ROTOR_CHROMIUM); the HTML report was written"
        )
    src = Path(html_path).resolve().as_uri()
    with atomic_path(pdf_path) as tmp:  # Chromium writes beside it; the PDF appears only when complete
        os.remove(tmp)
        cmd = [
            exe,
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--no-first-run",
            "--disable-background-networking",
            "--no-pdf-header-footer",
            f"--virtual-time-budget={int(render_ms)}",
            f"--print-to-pdf={os.path.abspath(tmp)}",
            src,
        ]
        proc = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout_s)
        if not os.path.exists(tmp) or os.path.getsize(tmp) == 0:
            raise RuntimeError(f"Chromium did not write {pdf_path}: {proc.stderr.strip()[-300:]}")
    return pdf_path
