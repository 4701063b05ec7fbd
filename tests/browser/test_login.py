"""The login holds up, through scripts/serve.sh (the container's command): settings that cannot work stop the
server before it starts; failed logins are slowed, logged with their address and locked out; logout ends the
cookie's use; the password and cookie secret are never on the server's command line."""

import http.client
import json
import os
import subprocess
import sys
import time
import urllib.parse

import psutil
import pytest
from browser_helpers import ROOT, start_server, stop_server

pytestmark = pytest.mark.browser

PASSWORD = "a-long-engineering-password"
SECRET = "0123456789abcdef0123456789abcdef-cookie"
LOGIN_ENV = {
    "ROTOR_BASIC_AUTH": PASSWORD,
    "ROTOR_COOKIE_SECRET": SECRET,
    "ROTOR_LOGIN_FAIL_DELAY_S": "0.4",
    "ROTOR_LOGIN_MAX_FAILURES": "5",
    "ROTOR_LOGIN_LOCKOUT_S": "60",
}
#: clients as a reverse proxy names them (documentation addresses: header values only, no traffic goes there)
GUESSER, ENGINEER = "192.0.2.7", "198.51.100.23"


def _request(base: str, method: str, path: str, body: dict | None = None, cookie: str | None = None):
    u = urllib.parse.urlparse(base)
    conn = http.client.HTTPConnection(u.hostname, u.port, timeout=20)
    headers = {"Content-Type": "application/x-www-form-urlencoded"} if body else {}
    if cookie:
        headers["Cookie"] = cookie
    conn.request(method, path, urllib.parse.urlencode(body) if body else None, headers)
    r = conn.getresponse()
    out = (r.status, r.getheader("Location") or "", r.getheader("Set-Cookie") or "", r.read().decode(errors="replace"))
    conn.close()
    return out


@pytest.mark.parametrize(
    "env,says",
    [
        ({"ROTOR_BASIC_AUTH": PASSWORD, "ROTOR_COOKIE_SECRET": "x"}, "at least 32 bytes"),
        ({"ROTOR_BASIC_AUTH": PASSWORD, "ROTOR_COOKIE_SECRET": "a" * 32}, "10 distinct characters"),
        ({"ROTOR_BASIC_AUTH": "x", "ROTOR_COOKIE_SECRET": SECRET}, "at least 12 characters"),
        ({"ROTOR_BASIC_AUTH": "/no/such/users.json", "ROTOR_COOKIE_SECRET": SECRET}, "does not exist"),
        ({"ROTOR_BEHIND_PROXY": "yes"}, "must be 1 or 0"),
    ],
    ids=["one-character-secret", "32-a-secret", "one-character-password", "missing-users-file", "proxy-typo"],
)
def test_login_settings_that_cannot_work_stop_the_server_before_it_starts(env, says):
    env = dict(os.environ, **env, ALLOWED_ORIGIN="127.0.0.1:1", PORT="1", ADDRESS="127.0.0.1", PYTHON=sys.executable)
    r = subprocess.run(["sh", "scripts/serve.sh"], cwd=ROOT, env=env, capture_output=True, text=True, timeout=60)
    assert r.returncode == 2 and says in r.stderr, r.stderr


def test_failed_logins_are_slowed_logged_and_locked_out_and_logout_ends_the_cookie(tmp_path):
    users = tmp_path / "users.json"
    users.write_text(json.dumps({"engineer": PASSWORD}))
    srv = start_server(env=dict(LOGIN_ENV, ROTOR_BASIC_AUTH=str(users)), script=True)
    base = srv["base"]
    try:
        cmdline = " ".join(psutil.Process(srv["proc"].pid).cmdline())
        assert PASSWORD not in cmdline and SECRET not in cmdline and "--auth-module" in cmdline
        status, where, _, _ = _request(base, "GET", "/dashboard")
        assert status == 302 and "/login" in where
        times = []
        for _ in range(5):
            t0 = time.perf_counter()
            status, where, cookie, _ = _request(base, "POST", "/login", dict(username="engineer", password="guess"))
            times.append(time.perf_counter() - t0)
            assert status == 302 and "error=" in where and "rotor_login" not in cookie
        assert min(times) >= 0.4, times  # each failure answered after the stated delay
        t_locked = time.perf_counter()
        status, _, cookie, body = _request(base, "POST", "/login", dict(username="engineer", password=PASSWORD))
        assert status == 429 and "Too many failed logins" in body and "rotor_login" not in cookie  # backing off
        log = open(srv["proc"].log_path).read()
        assert log.count("login failed from 127.0.0.1") == 5 and "backs off" in log and "guess" not in log
        # the backoff after the 5th failure is 2 x 0.4 s: past it the right password is taken at once
        time.sleep(max(0.0, 1.0 - (time.perf_counter() - t_locked)))
        status, _, cookie, _ = _request(base, "POST", "/login", dict(username="engineer", password=PASSWORD))
        assert status == 302 and "rotor_login=" in cookie, status
    finally:
        stop_server(srv)
    srv = start_server(env=LOGIN_ENV, script=True)
    base = srv["base"]
    try:
        status, where, set_cookie, _ = _request(base, "POST", "/login", dict(username="any", password=PASSWORD))
        assert status == 302 and "rotor_login=" in set_cookie and "HttpOnly" in set_cookie
        assert "expires=" in set_cookie.lower()  # a stated lifetime, not a browser-session default
        cookie = set_cookie.split(";", 1)[0]
        status, _, _, body = _request(base, "GET", "/dashboard", cookie=cookie)
        assert status == 200 and "login" not in body[:2000].lower()
        assert _request(base, "GET", "/logout", cookie=cookie)[0] == 200
        status, where, _, _ = _request(base, "GET", "/dashboard", cookie=cookie)  # the old cookie, kept
        assert status == 302 and "/login" in where
        assert _request(base, "GET", "/liveness")[0] == 200  # the health check stays open
    finally:
        stop_server(srv)


def _login(base, user, password, client=None, scheme=None):
    """A POST /login as the proxy passes it on (X-Forwarded-For, X-Forwarded-Proto) when ``client`` is given."""
    u = urllib.parse.urlparse(base)
    conn = http.client.HTTPConnection(u.hostname, u.port, timeout=20)
    headers = {"Content-Type": "application/x-www-form-urlencoded"}
    if client:
        headers["X-Forwarded-For"] = client
    if scheme:
        headers["X-Forwarded-Proto"] = scheme
    conn.request("POST", "/login", urllib.parse.urlencode(dict(username=user, password=password)), headers)
    r = conn.getresponse()
    out = (r.status, r.getheader("Set-Cookie") or "")
    r.read()
    conn.close()
    return out


def test_behind_a_proxy_a_guesser_cannot_lock_out_the_right_password(tmp_path):
    """Every client behind a reverse proxy comes from the proxy's address. With ROTOR_BEHIND_PROXY=1 (serve.sh's
    --use-xheaders) failures count per account and client: a guesser's ten tries slow only its own,
    the engineer logs in at once from another address, and another account from the guesser's address too; the
    cookie is Secure when the proxy says the page is served over TLS."""
    users = tmp_path / "users.json"
    users.write_text(json.dumps({"engineer": PASSWORD, "colleague": PASSWORD + "-2"}))
    env = dict(LOGIN_ENV, ROTOR_BASIC_AUTH=str(users), ROTOR_BEHIND_PROXY="1")
    srv = start_server(env=env, script=True)
    base = srv["base"]
    try:
        for _ in range(10):
            _login(base, "engineer", "guess", client=GUESSER)
        assert _login(base, "engineer", PASSWORD, client=GUESSER)[0] == 429  # the guesser's own tries back off
        status, cookie = _login(base, "engineer", PASSWORD, client=ENGINEER, scheme="https")
        assert status == 302 and "rotor_login=" in cookie and "Secure" in cookie, cookie
        status, cookie = _login(base, "colleague", PASSWORD + "-2", client=GUESSER)
        assert status == 302 and "rotor_login=" in cookie and "Secure" not in cookie  # plain http: no Secure
        log = open(srv["proc"].log_path).read()
        # five failures counted; the five tries inside the backoff were refused unchecked
        assert log.count(f"login failed from {GUESSER}") == 5 and log.count(f"login refused from {GUESSER}") == 6
    finally:
        stop_server(srv)
