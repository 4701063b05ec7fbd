"""What the dashboard's session tests share: waiting on a session's worker without a browser."""

import time


def wait_for(session, cond, timeout=60.0, step_s=0.02):
    """Poll ``session`` (its worker's messages) until ``cond()`` holds; fails after ``timeout`` seconds, saying
    the session's status and alert."""
    t0 = time.time()
    while time.time() - t0 < timeout:
        session.poll()
        if cond():
            return time.time() - t0
        time.sleep(step_s)
    raise AssertionError(f"timed out; status: {session.status!r}, alert: {session.alert_text!r}")
