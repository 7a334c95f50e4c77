"""`incsym serve`: a controller behind a line protocol (JSON lines on stdin or loopback TCP).

A *request* is one line holding one JSON object: a perception in the spec's
terms, as a trace step writes it (``{"sign": "sign_red@c3"}``: each object
slot's ``node@cell`` or ``none``, an omitted slot is none; for a gr1c or slugs
spec each environment variable's value). Each request gets one *answer* line,
a JSON object (`answer_schema`):

- ``{"status": "ok", "step": N, "knowledge": ..., "actions": [...], "goal": G,
  "monitor": {"verdict": "ok", "broken": []}}``: the controller's answer;
- ``{"status": "violation", ...}``: the perception breaks environment
  assumptions (listed in ``monitor.broken``); the controller's state is
  unchanged (``actions`` are the last answer's, held), so the client decides
  what to do and may send the next perception;
- ``{"status": "no_answer", ...}``: the controller has no answer to an
  admissible perception (never for a verified controller); state unchanged;
- ``{"status": "error", "error": "..."}``: the line is not a perception of
  this spec (not JSON, not an object, an unknown slot, symbol or cell, longer
  than `MAX_LINE` bytes); nothing changes.

Every connection of the TCP server (`serve_tcp`) is its own session (its own
controller state, from the initial step); a client that disconnects ends its
session only. The controller's BDD calls are serialized by one lock.
"""

from __future__ import annotations

import io
import json
import socketserver
import threading
from collections.abc import Callable, Iterable
from typing import IO, Any

from incsym.errors import AssumptionViolation, ControllerFault
from incsym.play.trace import PerceptionError, fill_dwell, read_perception
from incsym.synth.controller import Controller, State
from incsym.synth.game import GOAL

MAX_LINE = 1 << 20
"""Longest request line (bytes, without the newline); a longer one is answered
with an error and skipped."""


class Session:
    """One client's conversation with the controller: its state and step count."""

    def __init__(self, ctrl: Controller, lock: threading.Lock | None = None) -> None:
        self.ctrl = ctrl
        self.gr1 = ctrl.gr1
        self.state: State | None = None
        self.steps = 0
        self.lock = lock or threading.Lock()

    def answer_line(self, line: bytes | str) -> str | None:
        """The answer to one request line (JSON text, no newline); None for a blank line."""
        text = line.decode("utf-8", "replace") if isinstance(line, bytes) else line
        if not text.strip():
            return None
        return json.dumps(self.answer(text), separators=(",", ":"))

    def answer(self, text: str) -> dict[str, Any]:
        """The answer object to the request `text`."""
        if len(text.encode()) > MAX_LINE:
            return error(f"a request line longer than {MAX_LINE} bytes")
        try:
            req = json.loads(text)
        except ValueError as exc:
            return error(f"not JSON: {exc}")
        if not isinstance(req, dict):
            return error(f"a request is a JSON object (a perception); got {type(req).__name__}")
        try:
            env = read_perception(self.gr1, req)
        except PerceptionError as exc:
            return error(f"{exc.key}: {exc.message}")
        fill_dwell(self.gr1, env, self.state)  # a dynamic level's counter, never sent
        with self.lock:
            try:
                new = self.ctrl.initial(env) if self.state is None else \
                    self.ctrl.step(self.state, env)
            except AssumptionViolation as exc:
                return self._refused("violation", env, list(exc.broken))
            except ControllerFault:
                return self._refused("no_answer", env, [])
        self.state = new
        self.steps += 1
        return {"status": "ok", "step": self.steps - 1, **self._values(new),
                "monitor": {"verdict": "ok", "broken": []}}

    def _refused(self, status: str, env: dict[str, int], broken: list[Any]) -> dict[str, Any]:
        held = self._values(self.state) if self.state is not None else \
            {"knowledge": None, "actions": None, "goal": None}
        return {"status": status, "step": self.steps, "perception": self.gr1.trace_step(env),
                **held,
                "monitor": {"verdict": "violation" if broken else status,
                            "broken": [{"part": t.part, "formula": t.text,
                                        "origin": t.origin.to_json(), "text": str(t.origin)}
                                       for t in broken]}}

    def _values(self, state: State) -> dict[str, Any]:
        gr1 = self.gr1
        out: dict[str, Any] = {
            "knowledge": gr1.trace_step(state),
            "actions": [a for a in gr1.sys_vars if gr1.variables[a].kind == "bool"
                        and not gr1.variables[a].aux and state.get(a)],
            "goal": int(state[GOAL])}
        if not gr1.slots:  # an imported spec: every system value under the file's names
            out["system"] = {gr1.variables[v].shown: (bool(state[v]) if
                                                      gr1.variables[v].kind == "bool"
                                                      else int(state[v]))
                             for v in gr1.sys_vars if not gr1.variables[v].aux}
        return out


def error(message: str) -> dict[str, Any]:
    return {"status": "error", "error": message}


def _lines(stream: IO[bytes] | io.BufferedIOBase) -> Iterable[bytes]:
    """The lines of `stream`; a line over `MAX_LINE` bytes comes as one marker
    (longer than the limit) and its rest is skipped."""
    while True:
        line = stream.readline(MAX_LINE + 2)
        if not line:
            return
        if len(line) > MAX_LINE + 1 or (len(line) == MAX_LINE + 1 and not line.endswith(b"\n")):
            while line and not line.endswith(b"\n"):  # drop the rest of the long line
                line = stream.readline(MAX_LINE)
            yield b"x" * (MAX_LINE + 1)
            continue
        yield line.rstrip(b"\r\n")


def serve_stream(ctrl: Controller, inp: IO[bytes], out: IO[bytes]) -> int:
    """Answer every request line of `inp` on `out` (flushed per line); the requests read."""
    session = Session(ctrl)
    n = 0
    for line in _lines(inp):
        answer = session.answer_line(line)
        if answer is None:
            continue
        n += 1
        out.write(answer.encode() + b"\n")
        out.flush()
    return n


class _Handler(socketserver.StreamRequestHandler):
    server: _Server

    def handle(self) -> None:
        session = Session(self.server.ctrl, self.server.lock)
        try:
            for line in _lines(self.rfile):
                answer = session.answer_line(line)
                if answer is not None:
                    self.wfile.write(answer.encode() + b"\n")
                    self.wfile.flush()
        except (ConnectionError, OSError):
            pass  # the client went away: its session ends, the server goes on


class _Server(socketserver.ThreadingTCPServer):
    daemon_threads = True
    allow_reuse_address = True

    def __init__(self, port: int, ctrl: Controller) -> None:
        self.ctrl = ctrl
        self.lock = threading.Lock()
        super().__init__(("127.0.0.1", port), _Handler)

    def handle_error(self, request: Any, client_address: Any) -> None:
        pass  # one client's failure never stops the server (nor prints a traceback)


def serve_tcp(ctrl: Controller, port: int, ready: Callable[[int], None]) -> None:
    """Serve `ctrl` on 127.0.0.1:`port` (0: a free port) until interrupted; every
    connection is a session. `ready` gets the port once the server listens."""
    try:
        server = _Server(port, ctrl)
    except OSError as exc:
        from incsym.errors import IncsymError

        raise IncsymError(f"--socket {port}: cannot listen on 127.0.0.1:{port}: "
                          f"{exc.strerror or exc}") from None
    with server:
        ready(server.server_address[1])
        server.serve_forever(poll_interval=0.2)
