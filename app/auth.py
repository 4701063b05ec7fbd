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
  ``ROTOR_LOGIN_FAIL_DELAY_S`` (1 s; the server's loop is not blocked). Failures count per account *and* address:
  from the ``ROTOR_LOGIN_MAX_FAILURES``-th (5) in a row on, that account may not be tried from that address for a
  backoff that doubles with each further failure, from 2 x the delay up to ``ROTOR_LOGIN_LOCKOUT_S`` (300 s). An
  attempt inside the backoff is answered 429 with the seconds left, unchecked; after it, the right password is
  taken at once. So a guesser slows only its own tries: the same account from another address, and another
  account from the same address (every user behind a reverse proxy shares its address unless the proxy's headers
  are read), log in as usual;
* behind a reverse proxy, ``ROTOR_BEHIND_PROXY=1`` makes serve.sh pass ``--use-xheaders``: the client's address
  and scheme come from the proxy's ``X-Forwarded-For``/``X-Real-Ip`` and ``X-Forwarded-Proto`` (the proxy must
  set them, overwriting what a client sent; without a proxy they would be the client's to forge, so it is off);
* the cookie is ``Secure`` when the page is served over TLS (directly or, with the proxy's headers, by the proxy),
  ``HttpOnly`` and ``SameSite=Strict`` always;
* a password must have at least 12 characters, 5 of them distinct, and the cookie secret at least 32 bytes with
  10 distinct characters (``secrets.token_hex(32)`` has 16): a one-character password or 32 x 'a' stops the server
  before it starts;
* a login lasts ``ROTOR_LOGIN_LIFETIME_S`` (8 h): the signed cookie carries a random ticket that the server keeps
  until then, and logout (or a server restart) forgets it, so an old cookie no longer opens the page.
"""

from __future__ import annotations

import asyncio
import hmac
import json
import logging
import math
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


MIN_PASSWORD_CHARS, MIN_PASSWORD_DISTINCT = 12, 5
MIN_SECRET_DISTINCT = 10


def check_password(password: str, whose: str) -> str:
    if len(password) < MIN_PASSWORD_CHARS or len(set(password)) < MIN_PASSWORD_DISTINCT:
        raise LoginConfigError(
            f"{whose} must have at least {MIN_PASSWORD_CHARS} characters, {MIN_PASSWORD_DISTINCT} of them distinct "
            f"(it has {len(password)}, {len(set(password))} distinct)"
        )
    return password


def check_secret(secret: str | None) -> str:
    if not secret or len(secret.encode()) < MIN_SECRET_BYTES or len(set(secret)) < MIN_SECRET_DISTINCT:
        raise LoginConfigError(
            f"ROTOR_COOKIE_SECRET must be at least {MIN_SECRET_BYTES} bytes with {MIN_SECRET_DISTINCT} distinct "
            "characters (it signs the login cookie); e.g. python3 -c 'import secrets; print(secrets.token_hex(32))'"
        )
    return secret


class Gate:
    """Passwords, tickets and failures (one per server process). Failures are kept per (account, address)."""

    def __init__(self, users, lifetime_s: float, delay_s: float, max_failures: int, lockout_s: float) -> None:
        self.users, self.lifetime_s, self.delay_s = users, lifetime_s, delay_s
        self.max_failures, self.lockout_s = max(1, max_failures), lockout_s
        self.tickets: dict[str, tuple[str, float]] = {}  # ticket -> (user, expiry on time.time())
        self.failures: dict[tuple[str, str], tuple[int, float]] = {}  # (user, address) -> (in a row, wait until)

    def valid(self, user: str, password: str) -> bool:
        if isinstance(self.users, dict):
            known = self.users.get(user)
            expected = known if known is not None else secrets.token_hex(16)  # same work for unknown users
            return hmac.compare_digest(password.encode(), expected.encode()) and known is not None
        return hmac.compare_digest(password.encode(), self.users.encode())

    @staticmethod
    def _key(user: str, address: str) -> tuple[str, str]:
        return (user[:200], address)

    def backoff_s(self, count: int) -> float:
        """The wait after ``count`` failures in a row: none before max_failures, then doubling from 2 x the
        answer's delay, capped at the lockout."""
        if count < self.max_failures:
            return 0.0
        return min(self.lockout_s, max(self.delay_s, 0.05) * 2.0 ** (count - self.max_failures + 1))

    def locked_for(self, user: str, address: str) -> float:
        count, until = self.failures.get(self._key(user, address), (0, 0.0))
        return max(0.0, until - time.time())

    def failed(self, user: str, address: str) -> int:
        key = self._key(user, address)
        count, _ = self.failures.get(key, (0, 0.0))
        count += 1
        backoff = self.backoff_s(count)  # counted from the failure's answer, which comes after delay_s
        self.failures[key] = (count, time.time() + self.delay_s + backoff if backoff else 0.0)
        if len(self.failures) > 100_000:  # a flood of names: forget the oldest half, not the memory
            for k in list(self.failures)[: len(self.failures) // 2]:
                del self.failures[k]
        return count

    def succeeded(self, address: str, user: str) -> str:
        self.failures.pop(self._key(user, address), None)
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


def checked_users(users):
    if isinstance(users, dict):
        for name, password in users.items():
            check_password(password, f"the password of {name[:40]!r} in the users file")
    else:
        check_password(users, "the password in ROTOR_BASIC_AUTH")
    return users


GATE = Gate(
    checked_users(load_users()),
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
        user, password = self.get_argument("username", ""), self.get_argument("password", "")
        wait = GATE.locked_for(user, address)
        if wait > 0:
            log.warning("login refused from %s: that account backs off %.1f s more after failures", address, wait)
            self.set_status(429)
            self.write(
                _page(
                    "login.html",
                    login_endpoint=login_url,
                    errormessage=f"Too many failed logins for this account from here: try again in {math.ceil(wait)} s",
                )
            )
            return
        if GATE.valid(user, password):
            ticket = GATE.succeeded(address, user)
            self.set_secure_cookie(
                COOKIE,
                ticket,
                expires_days=GATE.lifetime_s / 86400,
                httponly=True,
                samesite="Strict",
                secure=self.request.protocol == "https",  # with --use-xheaders, the proxy's scheme
            )
            log.info("login from %s", address)
            self.redirect("./")
            return
        count = GATE.failed(user, address)
        log.warning("login failed from %s (%d in a row for that account)", address, count)
        await asyncio.sleep(GATE.delay_s)  # slows guessing; the loop serves everyone else meanwhile
        self.redirect(f".{login_url}?error=" + tornado.escape.url_escape("Invalid username or password."))


class LogoutHandler(tornado.web.RequestHandler):
    def get(self):
        ticket = _ticket(self)
        if ticket:
            GATE.tickets.pop(ticket, None)  # the cookie no longer opens the page, even if kept
        self.clear_cookie(COOKIE)
        self.write(_page("logout.html", LOGIN_ENDPOINT=login_url))
