"""The page fits the window it is shown in (issue 17, item 5): at 1280, 1600 and 1920 px every view is no wider
than the window (no sideways scrolling) and fills the width beside the sidebar. A row of fixed-width study
inputs once made the page 2439 px wide at every window width; the screenshots are kept for a reader to look at
(``ROTOR_SCREENSHOTS`` names their folder, else pytest's temporary one)."""

import os

import pytest
from browser_helpers import open_dashboard, open_view
from rotor_dashboard.studies import VIEWS

pytestmark = pytest.mark.browser

WIDTHS = (1280, 1600, 1920)
SIDEBAR_PX = 340  # app/dashboard.py's sidebar width

#: each tab's name and its view's element (app/dashboard.py, app/study_views.py)
VIEW_NAMES = {name: f".w-view-{kind or 'run'}" for name, kind in VIEWS.items()}
PAGE_WIDTH_JS = "() => [document.documentElement.scrollWidth, window.innerWidth]"


def _view_width(page, css: str) -> float:
    box = page.locator(css).first.bounding_box()
    return box["width"] if box else 0.0


def test_every_view_fits_the_window_and_fills_it(server, browser, tmp_path):
    shots = os.environ.get("ROTOR_SCREENSHOTS") or str(tmp_path)
    os.makedirs(shots, exist_ok=True)
    page = open_dashboard(browser, server["url"])
    seen = []
    for width in WIDTHS:
        page.set_viewport_size({"width": width, "height": 1000})
        for name, css in VIEW_NAMES.items():
            open_view(page, name)
            page.wait_for_timeout(700)  # the layout settles after the resize and the tab switch
            content, window = page.evaluate(PAGE_WIDTH_JS)
            view = _view_width(page, css)
            page.screenshot(path=os.path.join(shots, f"{width}px-{css[8:]}.png"))
            seen.append((width, name, content, round(view)))
            assert content <= window, f"{name} at {width} px: the page is {content} px wide (sideways scrolling)"
            # beside a 340 px sidebar; margins and the scroll bar take some tens of pixels
            assert view >= 0.9 * (width - SIDEBAR_PX), f"{name} at {width} px fills {view:.0f} px only"
    print("width, view, page width, view width:", seen, "screenshots in", shots)
    page.close()
