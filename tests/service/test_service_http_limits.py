"""HTTP limits of a real server: head size (431), head and body read timeouts (408), open
connections per process (503). The tests wait for the server's answer, they time nothing."""

from __future__ import annotations

import json
import select
import socket
from collections.abc import Iterator
from pathlib import Path

import pytest
from symbolink.service.local_server import free_port, start_server, stop_server, wait_ready

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def server(cache_dir: Path, kb) -> Iterator[int]:
    port = free_port()
    env = {
        "SYMBOLINK_CACHE_DIR": str(cache_dir),
        "SYMBOLINK_MAX_HEADER_BYTES": "2048",
        "SYMBOLINK_HEADER_TIMEOUT": "1.5",
        "SYMBOLINK_BODY_TIMEOUT": "1.5",
        "SYMBOLINK_MAX_CONNECTIONS": "4",
    }
    process = start_server(port, env=env, cwd=ROOT)
    try:
        wait_ready(f"http://127.0.0.1:{port}", process)
        yield port
    finally:
        assert stop_server(process) == 0


def connect(port: int) -> socket.socket:
    sock = socket.create_connection(("127.0.0.1", port), timeout=30)
    return sock


def answer(sock: socket.socket) -> tuple[int, dict]:
    """Read until the server closes the connection: the status and the problem document."""
    data = b""
    while chunk := sock.recv(65536):
        data += chunk
    head, _, body = data.partition(b"\r\n\r\n")
    return int(head.split()[1]), json.loads(body)


def test_one_connection_more_than_the_bound_is_answered_503(server):
    idle = [connect(server) for _ in range(4)]
    try:
        status, problem = answer(connect(server))
        assert status == 503 and "SYMBOLINK_MAX_CONNECTIONS" in problem["detail"]
    finally:
        for sock in idle:
            sock.close()


def test_a_head_over_the_limit_is_answered_431(server):
    sock = connect(server)
    sock.sendall(b"GET /healthz HTTP/1.1\r\nHost: x\r\n")
    for _ in range(200):  # 20 KB of header lines; stop once the server has answered
        sock.sendall(b"X-Filler: " + b"a" * 90 + b"\r\n")
        if select.select([sock], [], [], 0)[0]:
            break
    status, problem = answer(sock)
    assert (status, problem["limit"]) == (431, 2048)


@pytest.mark.parametrize(
    ("sent", "setting"),
    [
        (b"GET /healthz HTTP/1.1\r\nHost: x\r\n", "SYMBOLINK_HEADER_TIMEOUT"),  # slowloris
        (b"", "SYMBOLINK_HEADER_TIMEOUT"),  # a connection that sends nothing
        (
            b"POST /v1/translate HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\n"
            b'Content-Length: 100\r\n\r\n{"text": ',
            "SYMBOLINK_BODY_TIMEOUT",
        ),
    ],
    ids=["slow-head", "silent", "slow-body"],
)
def test_a_request_that_stalls_is_answered_408_and_closed(server, sent, setting):
    sock = connect(server)
    sock.sendall(sent)
    status, problem = answer(sock)  # blocks until the server gives up on the request
    assert status == 408 and setting in problem["detail"]


#: Four steps that are never reached, 60,000 control cycles each: tens of seconds of work.
UNREACHABLE = (
    "(plan p (constraint a ('move next to', 'spatula', 'oven'))"
    " (constraint b ('move under', 'spatula', 'pancake'))"
    " (step s1 a b) (step s2 a b) (step s3 a b) (step s4 a b))"
)


def metrics(port: int) -> str:
    sock = connect(port)
    sock.sendall(b"GET /metrics HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n")
    data = b""
    while chunk := sock.recv(65536):
        data += chunk
    sock.close()
    return data.decode()


def test_an_execution_whose_client_hangs_up_is_stopped(server):
    body = json.dumps(
        {"text": UNREACHABLE, "options": {"dt": 0.001, "step_timeout": 60.0, "rank_samples": 0}}
    ).encode()
    sock = connect(server)
    sock.sendall(
        b"POST /v1/execute HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\n"
        + f"Content-Length: {len(body)}\r\n\r\n".encode()
        + body
    )
    # let it start (it would run for tens of seconds), then hang up
    assert select.select([sock], [], [], 3.0)[0] == []  # no answer meanwhile
    sock.close()
    cancelled = 'symbolink_executions_total{result="cancelled"} 1.0'
    for _ in range(200):  # bounded polling until the server has noticed and counted it
        text = metrics(server)
        if cancelled in text:
            break
        select.select([], [], [], 0.1)
    assert cancelled in text, text[-2000:]
