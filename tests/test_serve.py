"""`incsym serve`: the line protocol over stdin and over a loopback socket."""

from __future__ import annotations

import json
import signal
import socket
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest
from click.testing import CliRunner

from incsym.assess import controller_of
from incsym.cli import main
from incsym.play.serve import MAX_LINE, Session
from incsym.schema.messages import MESSAGES, message_schema

STOP = "specs/stop_sign.yaml"
jsonschema = pytest.importorskip("jsonschema")
ANSWER = jsonschema.Draft7Validator(message_schema("serve-answer"))
REQUEST = jsonschema.Draft7Validator(message_schema("serve-request"))

# a drive towards the sign, a perception that breaks the layout, malformed lines
LINES = [
    '{"sign": "none"}',
    '{"sign": "sign_present@c5"}',
    "not json",
    "[1, 2]",
    '{"sign": "bogus@c1"}',
    '{"light": "none"}',
    '{"sign": "none"}',  # from c5 the sign must come one cell closer
    '{"sign": "sign_red@c4"}',
]


def check_answers(answers: list[dict[str, Any]]) -> None:
    for a in answers:
        ANSWER.validate(a)
    status = [a["status"] for a in answers]
    assert status == ["ok", "ok", "error", "error", "error", "error", "violation", "ok"]
    assert answers[0]["step"] == 0 and answers[1]["step"] == 1
    assert answers[1]["knowledge"] == {"sign": "sign_present@c5"}
    assert "not JSON" in answers[2]["error"]
    assert "a JSON object" in answers[3]["error"]
    assert 'unknown symbol "bogus"' in answers[4]["error"]
    assert 'unknown object slot "light"' in answers[5]["error"]
    bad = answers[6]
    assert bad["monitor"]["verdict"] == "violation" and bad["monitor"]["broken"]
    assert {b["part"] for b in bad["monitor"]["broken"]} == {"env_safety"}
    assert bad["knowledge"] == answers[1]["knowledge"]  # the state is unchanged
    assert bad["actions"] == answers[1]["actions"] and bad["step"] == 2
    assert answers[7]["step"] == 2 and answers[7]["knowledge"] == {"sign": "sign_red@c4"}


def expected_actions() -> list[list[str]]:
    from incsym.cli.common import load_any

    ctrl = controller_of(load_any(STOP, False), STOP)
    s0 = ctrl.initial({v: 0 for v in ctrl.env_vars})
    gr1 = ctrl.gr1
    s1 = ctrl.step(s0, {"sign": gr1.variables["sign"].values.index("sign_present"),
                        "sign_cell": gr1.variables["sign_cell"].values.index("c5")})
    return [[a for a in ctrl.sys_vars if s[a]] for s in (s0, s1)]


def test_requests_and_answers_follow_their_schemas() -> None:
    for kind in MESSAGES:
        jsonschema.Draft7Validator.check_schema(message_schema(kind))
    for line in (LINES[0], LINES[1], LINES[4]):
        REQUEST.validate(json.loads(line))
    r = CliRunner().invoke(main, ["schema", "serve-answer"])
    assert r.exit_code == 0 and json.loads(r.stdout) == message_schema("serve-answer")


def test_serve_over_stdin_answers_every_line_and_goes_on() -> None:
    r = CliRunner().invoke(main, ["serve", STOP], input="\n".join(LINES) + "\n\n")
    assert r.exit_code == 0, r.output
    answers = [json.loads(x) for x in r.stdout.splitlines()]
    check_answers(answers)
    assert [answers[0]["actions"], answers[1]["actions"]] == expected_actions()


def test_the_exchange_docs_deploy_shows_is_the_servers() -> None:
    import re

    from helpers import ROOT

    blocks = re.findall(r"```json\n(.*?)```", (ROOT / "docs" / "deploy.md").read_text(), re.S)
    requests, answers = blocks[0], blocks[1]
    r = CliRunner().invoke(main, ["serve", STOP], input=requests)
    assert r.exit_code == 0, r.output
    assert r.stdout == answers


def test_serve_takes_a_saved_controller_that_names_its_spec(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    out = tmp_path / "ctl"
    r = CliRunner().invoke(main, ["synth", "specs/yield_sign.yaml", "--baseline", "--out",
                                  str(out)])
    assert r.exit_code == 0, r.output
    saved = out / "yield_sign.baseline.controller.json"
    r = CliRunner().invoke(main, ["serve", str(saved)], input='{"sign": "none"}\n')
    assert r.exit_code == 0, r.output
    answer = json.loads(r.stdout)
    ANSWER.validate(answer)
    assert answer["status"] == "ok" and answer["knowledge"] == {"sign": "none"}
    r = CliRunner().invoke(main, ["serve", str(saved), "--baseline"])
    assert r.exit_code == 2 and "names its spec and variant" in r.stderr
    # run from another folder, the header's relative spec path is not there
    monkeypatch.chdir(tmp_path)
    r = CliRunner().invoke(main, ["serve", str(saved)], input="{}\n")
    assert r.exit_code == 2 and r.stdout == ""
    assert r.stderr == (f"Error: {saved}: names its spec specs/yield_sign.yaml, which is not "
                        "there (from this folder); give the spec: `incsym serve SPEC "
                        f"--controller {saved}`\n")


def test_a_line_over_the_limit_is_an_error_and_the_session_goes_on() -> None:
    from incsym.cli.common import load_any

    s = Session(controller_of(load_any(STOP, False), STOP))
    assert s.answer("x" * (MAX_LINE + 1))["status"] == "error"
    assert s.answer(LINES[0])["status"] == "ok"


def _send(sock: socket.socket, lines: list[str]) -> list[dict[str, Any]]:
    sock.sendall(("\n".join(lines) + "\n").encode())
    f = sock.makefile("rb")
    return [json.loads(f.readline()) for _ in lines]


def test_serve_over_a_socket_two_clients_at_once_and_a_client_that_leaves(
        tmp_path: Path) -> None:
    proc = subprocess.Popen([sys.executable, "-m", "incsym", "serve", STOP, "--socket", "0",
                             "--out", str(tmp_path)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        assert proc.stdout is not None
        first = proc.stdout.readline()
        assert first.startswith("listening 127.0.0.1:"), first + proc.stderr.read()
        port = int(first.rsplit(":", 1)[1])
        a = socket.create_connection(("127.0.0.1", port), timeout=20)
        b = socket.create_connection(("127.0.0.1", port), timeout=20)
        # interleaved: each connection has its own session
        fa, fb = a.makefile("rb"), b.makefile("rb")
        got_a: list[dict[str, Any]] = []
        got_b: list[dict[str, Any]] = []
        for line in LINES:
            a.sendall(line.encode() + b"\n")
            b.sendall(line.encode() + b"\n")
            got_a.append(json.loads(fa.readline()))
            got_b.append(json.loads(fb.readline()))
        check_answers(got_a)
        assert got_a == got_b
        # a client that leaves mid-line, and one that resets the connection
        c = socket.create_connection(("127.0.0.1", port), timeout=20)
        c.sendall(b'{"sign": "no')
        c.close()
        d = socket.create_connection(("127.0.0.1", port), timeout=20)
        d.setsockopt(socket.SOL_SOCKET, socket.SO_LINGER, b"\x01\x00\x00\x00\x00\x00\x00\x00")
        d.sendall(b'{"sign": "none"}\n')
        d.close()
        a.close()
        # the server still serves, from a fresh session
        again = _send(b, ['{"sign": "sign_hexagonal@c3"}'])  # b's session goes on
        assert again[0]["status"] == "ok" and again[0]["step"] == 3
        e = socket.create_connection(("127.0.0.1", port), timeout=20)
        fresh = _send(e, [LINES[0]])
        assert fresh[0]["status"] == "ok" and fresh[0]["step"] == 0
        e.close()
        b.close()
        assert proc.poll() is None
    finally:
        proc.send_signal(signal.SIGTERM)
        try:
            _, err = proc.communicate(timeout=20)
        except subprocess.TimeoutExpired:
            proc.kill()
            raise
    assert proc.returncode == 143
    assert err.strip().splitlines()[-1].startswith("Error: terminated (SIGTERM)")


def test_a_port_in_use_is_one_error_line(tmp_path: Path) -> None:
    holder = socket.socket()
    holder.bind(("127.0.0.1", 0))
    holder.listen(1)
    port = holder.getsockname()[1]
    try:
        r = CliRunner().invoke(main, ["serve", STOP, "--socket", str(port),
                                      "--out", str(tmp_path)])
    finally:
        holder.close()
    assert r.exit_code == 2
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"Error: --socket {port}: cannot listen")
