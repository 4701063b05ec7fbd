"""The dashboard's login, as a Bokeh auth module (``panel serve ... --auth-module app/auth.py``; scripts/serve.sh
adds it when ``ROTOR_BASIC_AUTH`` is set).

Why not Panel's ``--basic-auth``: it puts the password and cookie secret on the server's command line (``ps``),
takes a mistyped users-file path as the password, accepts any cookie secret, never slows repeated failures or
logs them, and a cookie it signed stays valid for its whole lifetime, logout or not. Here:

* secrets come from the environment only: ``ROTOR_BASIC_AUTH`` (a password, or the path of a JSON file of
  ``{"user": "password"}``, which must exist: a value ending in ``.json`` or holding a ``/`` is a path) and
  ``ROTOR_COOKIE_SECRET`` (at least 32 bytes; serve.sh hands it to the server as ``PANEL_COOKIE_SECRET``, which
  signs the cookie);
* each failed login is logged with its address (never the password or the name typed) and answered after
  ``ROTOR_LOGIN_FAIL_DELAY_S`` (1 s; the server's loop is not blocked); ``ROTOR_LOGIN_MAX_FAILURES`` (5) failures
  in a row from one address lock it out for ``ROTOR_LOGIN_LOCKOUT_S`` (300 s);
* a login lasts ``ROTOR_LOGIN_LIFETIME_S`` (8 h): the signed cookie carries a random ticket that the server keeps
  until then, and logout (or a server restart) forgets it, so an old cookie no longer opens the page.
"""

from __future__ import annotations

import asyncio
import hmac
import json
import logging
import os
import secrets
import sys
import time

import tornado.web
from jinja2 import Template

log = logging.getLogger("rotor_dashboard.auth")
ASSETS = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "assets")
MIN_SECRET_BYTES = 32
COOKIE = "rotor_login"


class LoginConfigError(SystemExit):
    """A login setting that cannot work: the server does not start (exit 2, one line on stderr)."""

    def __init__(self, text: str) -> None:
        print(f"login: {text}", file=sys.stderr)
        super().__init__(2)
        self.text = text


def _number(name: str, default: float) -> float:
    text = os.environ.get(name)
    try:
        value = float(text) if text else default
    except ValueError:
        raise LoginConfigError(f"{name}={text!r} is not a number") from None
    if value < 0:
        raise LoginConfigError(f"{name}={text!r} must be >= 0")
    return value


def load_users(spec: str | None = None) -> dict[str, str] | str:
    """The users ({name: password}) or the one password, from ``ROTOR_BASIC_AUTH``."""
    spec = os.environ.get("ROTOR_BASIC_AUTH", "") if spec is None else spec
    if not spec:
        raise LoginConfigError("ROTOR_BASIC_AUTH is empty: set a password or a users file")
    if spec.endswith(".json") or os.sep in spec:
        if not os.path.isfile(spec):
            raise LoginConfigError(f"the users file {spec!r} does not exist (ROTOR_BASIC_AUTH names a file)")
        with open(spec, encoding="utf-8") as fh:
            try:
                users = json.load(fh)
            except json.JSONDecodeError as e:
                raise LoginConfigError(f"the users file {spec!r} is not JSON ({e.msg}, line {e.lineno})") from None
        if not isinstance(users, dict) or not users or not all(isinstance(v, str) and v for v in users.values()):
            raise LoginConfigError(f"the users file {spec!r} must be an object of user: password pairs")
        return users
    return spec


def check_secret(secret: str | None) -> str:
    if not secret or len(secret.encode()) < MIN_SECRET_BYTES:
        raise LoginConfigError(
            f"ROTOR_COOKIE_SECRET must be at least {MIN_SECRET_BYTES} bytes (it signs the login cookie); e.g. "
            "python3 -c 'import secrets; print(secrets.token_hex(32))'"
        )
    return secret


class Gate:
    """Passwords, tickets and failures (one per server process)."""

    def __init__(self, users, lifetime_s: float, delay_s: float, max_failures: int, lockout_s: float) -> None:
        self.users, self.lifetime_s, self.delay_s = users, lifetime_s, delay_s
        self.max_failures, self.lockout_s = max_failures, lockout_s
        self.tickets: dict[str, tuple[str, float]] = {}  # ticket -> (user, expiry on time.time())
        self.failures: dict[str, tuple[int, float]] = {}  # address -> (failures in a row, locked until)

    def valid(self, user: str, password: str) -> bool:
        if isinstance(self.users, dict):
            known = self.users.get(user)
            expected = known if known is not None else secrets.token_hex(16)  # same work for unknown users
            return hmac.compare_digest(password.encode(), expected.encode()) and known is not None
        return hmac.compare_digest(password.encode(), self.users.encode())

    def locked_for(self, address: str) -> float:
        count, until = self.failures.get(address, (0, 0.0))
        return max(0.0, until - time.time())

    def failed(self, address: str) -> int:
        count, until = self.failures.get(address, (0, 0.0))
        count += 1
        until = time.time() + self.lockout_s if count >= self.max_failures else until
        self.failures[address] = (count, until)
        return count

    def succeeded(self, address: str, user: str) -> str:
        self.failures.pop(address, None)
        now = time.time()
        self.tickets = {t: v for t, v in self.tickets.items() if v[1] > now}  # expired ones go
        ticket = secrets.token_urlsafe(32)
        self.tickets[ticket] = (user, now + self.lifetime_s)
        return ticket

    def user_of(self, ticket: str | None) -> str | None:
        entry = self.tickets.get(ticket or "")
        if entry is None or entry[1] <= time.time():
            return None
        return entry[0]


GATE = Gate(
    load_users(),
    lifetime_s=_number("ROTOR_LOGIN_LIFETIME_S", 8 * 3600.0),
    delay_s=_number("ROTOR_LOGIN_FAIL_DELAY_S", 1.0),
    max_failures=int(_number("ROTOR_LOGIN_MAX_FAILURES", 5)),
    lockout_s=_number("ROTOR_LOGIN_LOCKOUT_S", 300.0),
)
check_secret(os.environ.get("PANEL_COOKIE_SECRET") or os.environ.get("ROTOR_COOKIE_SECRET"))

login_url = "/login"
logout_url = "/logout"


def _ticket(handler) -> str | None:
    raw = handler.get_secure_cookie(COOKIE, max_age_days=GATE.lifetime_s / 86400 + 1e-6)
    return raw.decode() if raw else None


def get_user(request_handler):
    return GATE.user_of(_ticket(request_handler))


def _page(name: str, **values) -> str:
    with open(os.path.join(ASSETS, name), encoding="utf-8") as fh:
        return Template(fh.read(), autoescape=True).render(**values)


class LoginHandler(tornado.web.RequestHandler):
    def get(self):
        self.write(_page("login.html", login_endpoint=login_url, errormessage=self.get_argument("error", "")))

    async def post(self):
        address = self.request.remote_ip or "?"
        wait = GATE.locked_for(address)
        if wait > 0:
            log.warning("login refused from %s: locked out for %.0f s more after repeated failures", address, wait)
            self.set_status(429)
            self.write(
                _page(
                    "login.html",
                    login_endpoint=login_url,
                    errormessage=f"Too many failed logins: try again in {wait:.0f} s.",
                )
            )
            return
        user, password = self.get_argument("username", ""), self.get_argument("password", "")
        if GATE.valid(user, password):
            ticket = GATE.succeeded(address, user)
            self.set_secure_cookie(
                COOKIE, ticket, expires_days=GATE.lifetime_s / 86400, httponly=True, samesite="Strict"
            )
            log.info("login from %s", address)
            self.redirect("./")
            return
        count = GATE.failed(address)
        log.warning("login failed from %s (%d in a row)", address, count)
        await asyncio.sleep(GATE.delay_s)  # slows guessing; the loop serves everyone else meanwhile
        self.redirect(f".{login_url}?error=" + tornado.escape.url_escape("Invalid username or password."))


class LogoutHandler(tornado.web.RequestHandler):
    def get(self):
        ticket = _ticket(self)
        if ticket:
            GATE.tickets.pop(ticket, None)  # the cookie no longer opens the page, even if kept
        self.clear_cookie(COOKIE)
        self.write(_page("logout.html", LOGIN_ENDPOINT=login_url))
