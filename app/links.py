"""What a shared link carries: the query that opens this view again, and a link's values applied
with every refusal said (a link never runs script: each value is checked as the parameter it names).

A part of :class:`rotor_dashboard.session.DashboardSession` (one job a file; the session class puts them
together), written against the session's attributes."""

from __future__ import annotations

import numpy as np
import param
from panel.io.location import Location
from panel.util import edit_readonly, parse_query

from .loop import on_loop
from .session_settings import (
    LIVE_PARAMS,
    MAX_LINK_VALUE,
    OPERATING_POINT,
    SHARED_SESSION,
    shared_fields,
    shown_value,
)
from .studies import VIEWS, StudyStore


def _bounded_search(query: str) -> str:
    """``?`` and the query's pairs whose name and value are at most :data:`MAX_LINK_VALUE` long ('' if none)."""
    from urllib.parse import parse_qsl, urlencode

    kept = [
        (k, v)
        for k, v in parse_qsl(query.lstrip("?"), keep_blank_values=True)
        if len(k) <= MAX_LINK_VALUE and len(v) <= MAX_LINK_VALUE
    ]
    return "?" + urlencode(kept) if kept else ""


class BoundedLocation(Location):
    """Panel's Location whose query is parsed only within the link bound: the browser reports its own address on
    load (still holding a refused value), and Panel parses the query again on every change of it."""

    @property
    def query_params(self) -> dict:
        return parse_query(_bounded_search(self.search))


def link_location(request):
    """The page's Location (Panel's address bar) for ``request`` (a Bokeh request proxy), from its address with
    every query value longer than :data:`MAX_LINK_VALUE` left out, or None where there is no request. Panel's own
    (made when a page is served) parses each value of the query first, and a value of 5000 digits raised Python's
    4300-digit integer limit there, before any of this page's code ran: the page never built. The values left out
    are refused by :meth:`SharedLink.apply_query`, which says so."""
    from urllib.parse import urlsplit

    if request is None or not getattr(request, "uri", None):
        return None
    parts = urlsplit(request.uri)
    search = _bounded_search(parts.query)
    protocol, host = f"{request.protocol}:", str(request.host or "")
    hostname, _, port = host.rpartition(":") if host.rsplit(":", 1)[-1].isdigit() else (host, "", "")
    location = BoundedLocation()
    with edit_readonly(location):
        location.param.update(
            href=f"{protocol}//{host}{parts.path}{search}",
            protocol=protocol,
            hostname=hostname,
            port=port,
            pathname=parts.path,
            search=search,
            hash="",
        )
    return location


class SharedLink:
    def show_in_address_bar(self, location) -> None:
        """Keep the browser's address bar on this view's share link (Panel's ``Location``, no reload): a reload
        or a bookmark opens the same view. Only written, never read back from here: a link's values come in
        once, through :meth:`apply_query`, where each is checked and a refusal said."""
        location.reload = False
        self._location = location
        self.param.watch(lambda e: self.show_location(), ["share_query"])
        self.show_location()

    @on_loop
    def show_location(self) -> None:
        if self._location.search != self.share_query:
            self._location.search = self.share_query

    def _update_share(self) -> None:
        from urllib.parse import urlencode

        values = {k: getattr(self.rotor, k) for k in LIVE_PARAMS}
        values.update({k: getattr(self, k) for k in SHARED_SESSION})
        if not self.machine_shareable():  # an upload or an edit lives on this server only: the page says so
            del values["machine"], values["orbit_node"]
        kind = VIEWS.get(self.view)
        if kind:  # a study view: its range too
            store = self.studies[kind]
            values.update({f"{kind}.{k}": getattr(store, k) for k in shared_fields(kind)})
        self.share_query = "?" + urlencode({k: f"{v:.10g}" if isinstance(v, float) else v for k, v in values.items()})

    def command_line(self) -> str:
        """The single run shown, as the ``rotor-core simulate`` line that reproduces it (its parameters to the
        last bit, its node, the page's lead-in and window; an upload named by its file name)."""
        from pathlib import Path

        from rotor_core.model.builtin import NAMES
        from rotor_core.model.resolve import PAPER
        from rotor_core.report.command_line import simulate_line

        transient = min(0.5, self.run_seconds / 3)  # the page's run drops this start-up (rotor_core.live)
        named = None if self.machine in (PAPER, *NAMES) else Path(self.machine).name
        return simulate_line(self.rotor, self.preset, self.node_index(), transient, self.run_seconds - transient, named)

    def apply_query(self, args: dict) -> list[str]:
        """Set parameters from a shared link's query (``{name: [bytes or str]}``, as Panel gives them): each
        checked like a typed value; returns the reasons for the ones refused (the rest are applied)."""
        refused = []
        with param.parameterized.batch_call_watchers(self.rotor):
            for key, raw in args.items():
                try:
                    text = raw[0].decode("utf-8") if isinstance(raw[0], bytes) else str(raw[0])
                except UnicodeDecodeError:
                    refused.append(f"{key}: not UTF-8 text ({bytes(raw[0])[:40]!r})")
                    continue
                if len(text) > MAX_LINK_VALUE or len(key) > MAX_LINK_VALUE:
                    refused.append(
                        f"{key[:60]}: a {'name' if len(key) > MAX_LINK_VALUE else 'value'} of "
                        f"{max(len(text), len(key)):,} characters (at most {MAX_LINK_VALUE})"
                    )
                    continue
                try:
                    reason = self._apply_link_value(key, text)
                except Exception as e:  # whatever a link holds, the page is built and says why
                    reason = f"{key[:60]}: {type(e).__name__}: {e}"
                if reason:
                    refused.append(reason)
        self.input_error = ""
        self.link_notice = self._refusal_notice("The link", refused)
        return refused

    def _apply_link_value(self, key: str, text: str) -> str | None:
        """One value of a shared link, checked as if typed; the reason if refused."""
        if "." in key and key.split(".", 1)[0] in self.studies:
            kind, name = key.split(".", 1)
            reason = self._apply_study_value(self.studies[kind], name, text)
            return f"{key[:60]}: {reason}" if reason else None
        if key in SHARED_SESSION:
            par = self.param[key]
            try:
                value = float(text) if isinstance(par, param.Number) else text
                if isinstance(value, float) and not np.isfinite(value):
                    raise ValueError(f"must be finite, got {text}")
                self.param.update(**{key: value})
            except (ValueError, TypeError) as e:
                return f"{key}: {e}"
            return None
        if key in LIVE_PARAMS:
            par = self.rotor.param[key]
            try:
                value = text if isinstance(par, param.Selector) else float(text)
            except ValueError:
                return f"{key}: cannot read {text!r}"
            return self.set_value(key, value)
        return f"{key[:60]}: not a setting a link can carry"

    def _refusal_notice(self, source: str, refused: list[str]) -> str:
        """What the page says at its top about values it refused: each with its reason, and what it uses."""
        if not refused:
            return ""
        shown = refused[:8] + ([f"... and {len(refused) - 8} more"] if len(refused) > 8 else [])
        in_force = ", ".join(f"{k} = {shown_value(getattr(self.rotor, k))}" for k in OPERATING_POINT)
        return (
            f"{source} had {len(refused)} value(s) this page refused: "
            + "; ".join(shown)
            + f". It runs with the values shown instead ({in_force}, preset {self.preset}, "
            f"ring {self.rotor.ring_model})."
        )

    @staticmethod
    def _apply_study_value(store: StudyStore, name: str, text: str) -> str | None:
        if name not in shared_fields(store.kind):
            return "not a study setting"
        par = store.param[name]
        try:
            if isinstance(par, param.Boolean):
                value = {"true": True, "false": False}[text.lower()]
            elif isinstance(par, param.Integer):
                value = int(text)
            elif isinstance(par, param.Number):
                value = float(text)
                if not np.isfinite(value):
                    raise ValueError(f"must be finite, got {text}")
            else:
                value = text
            store.param.update(**{name: value})
        except (ValueError, KeyError, TypeError) as e:
            return str(e) or f"cannot read {text!r}"
        return None
