"""Files in and out of a session: exports written by the worker (atomically), the parameters as
JSON, and uploads (parameters, a foundation record) checked before anything is applied.

A part of :class:`rotor_dashboard.session.DashboardSession` (one job a file; the session class puts them
together), written against the session's attributes."""

from __future__ import annotations

import param

from rotor_core import RotorParams
from rotor_core.atomic import atomic_open
from rotor_core.errors import excerpt

from . import protocol as msg
from .loop import on_loop
from .session_settings import EXPORT_TIMEOUT_S, MAX_RECORD_BYTES, MAX_RECORD_ROWS, MAX_UPLOAD_BYTES
from .worker import write_export


class SessionFiles:
    def export(self, kind: str, path: str, study: str | None = None) -> None:
        """Write the last finished run's (or study's) ``kind`` file ("csv", "npz", "report"; "compare": the
        comparison report of the result pinned as A and this one) at ``path``; called
        from an export's thread. The worker, which holds the same result, writes it: this process only waits on
        the pipe, so its loop and GIL stay free (a 35 MB CSV formatted on a thread here held /liveness 2.6 s
        under Panel 1.11). A worker started since that run (the old one was lost) is sent the result first."""
        store = self.studies[study] if study else None
        source, job = (store.result, store.job) if store else (self.last_result, self.last_result_job)
        if source is None:
            raise LookupError(f"no finished {'study' if study else 'run'} yet")
        pinned = None
        if kind == "compare":  # A goes with the request: the worker holds B (the last result) only
            pinned = store.pinned if store else (self.pinned_run or {}).get("result")
            if pinned is None:
                raise LookupError("nothing pinned as A: pin a finished result first")
        if self.worker is None:  # no worker (tests): here, on this thread
            write_export(kind, source, path, study=store is not None, pinned=pinned)
            return
        self._export_token += 1
        request = msg.ExportRequest(f"export-{self._export_token}", kind, path, job, study, pinned=pinned)
        answer = self.worker.request_export(request, EXPORT_TIMEOUT_S)
        if answer is not None and answer.missing:
            request.source = source
            answer = self.worker.request_export(request, EXPORT_TIMEOUT_S)
        if answer is None:
            raise RuntimeError(f"the worker gave no answer within {EXPORT_TIMEOUT_S:g} s")
        if answer.error:
            raise RuntimeError(answer.error)

    def export_params(self, path: str) -> None:
        """Every parameter in force as JSON (what ``rotor-core ... --params FILE`` and the upload read); on a
        model, without the paper's knobs its file gives."""
        import json

        from rotor_core.model.resolve import unused_knobs

        from .uploads import public

        saved = json.loads(self.rotor.to_json())
        # a model's file gives its shaft, bearings, rings and supports: the paper's knobs for them are left out
        unused = unused_knobs(saved["parameters"])
        saved["parameters"] = {k: v for k, v in saved["parameters"].items() if k not in unused}
        with atomic_open(path, "w") as fh:  # an upload's model by its file name (run beside it), no server path
            fh.write(json.dumps(public(saved), indent=1))

    @on_loop
    def load_params(self, data: bytes) -> str | None:
        """Take every parameter from an uploaded JSON file (checked as a whole first); the reason if refused."""
        try:
            if len(data) > MAX_UPLOAD_BYTES:
                raise ValueError(
                    f"parameters file: {len(data):,} bytes, above the {MAX_UPLOAD_BYTES // 1000:,} kB a parameters "
                    "file may have here"
                )
            try:
                text = data.decode("utf-8")
            except UnicodeDecodeError as e:
                raise ValueError(f"parameters file: not UTF-8 text (byte {e.start})") from None
            loaded = RotorParams.from_json(text, models=False)  # the page runs the paper's machine
            cost = self._cost_problem(loaded)
            if cost:
                raise ValueError(f"parameters file: {cost}")
        except ValueError as e:
            self.input_error = str(e)
            self.link_notice = f"The uploaded file was refused: {e}. The page keeps the values shown."
            return self.input_error
        self.input_error = ""
        self.link_notice = ""
        with param.parameterized.batch_call_watchers(self.rotor):
            self.rotor.param.update(**loaded.values())
        self.status = "parameters loaded from the file"
        return None

    def store_record(self, data: bytes, filename: str) -> None:
        """An uploaded foundation record for the environment view: checked from its bytes off the server's loop
        (its headers before anything is inflated), then stored in the session's folder and named in the view;
        a refusal is said in the view's status. Nothing is written for a refused file."""
        import threading

        threading.Thread(target=self._check_record, args=(data, filename), daemon=True, name="record-check").start()

    def _check_record(self, data: bytes, filename: str) -> None:
        import hashlib

        from rotor_core.base_motion import check_record_bytes

        from .uploads import safe_stem, store

        suffix = ".npz" if str(filename).lower().endswith(".npz") else ".csv"
        stem = safe_stem(filename, "record")
        try:
            if len(data) > MAX_RECORD_BYTES:
                raise ValueError(f"{len(data):,} bytes, above the {MAX_RECORD_BYTES // 1000} kB a record may have here")
            dt_s = self.rotor.dt_s or self.rotor.time_step()
            samples = check_record_bytes(data, stem + suffix, dt_s, max_rows=MAX_RECORD_ROWS)
            digest = hashlib.sha256(data).hexdigest()[:16]  # the folder; the file keeps its name (results cite it)
            path = store().put(self.session_key, f"records/{digest}/{stem}{suffix}", data)
        except (ValueError, OSError) as e:  # MotionError, QuotaError; OSError: this server could not store it
            self._record_checked(None, f"record refused: {excerpt(str(e))}")
            return
        self._record_checked(str(path), f"{stem}{suffix} ({len(data):,} bytes, {samples:,} samples)")

    @on_loop
    def _record_checked(self, path: str | None, text: str) -> None:
        store = self.studies["environment"]
        if path is None:
            store.status = text
        else:
            store.param.update(record_path=path, record_name=text, motion_kind="record")

    def export_failed(self, what: str, why: str) -> None:
        """An export that could not be made (called from the export's thread or the loop): said in the page."""
        self.alert_text = f"The {what} download could not be made: {why}"
