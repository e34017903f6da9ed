"""`symbolink serve` for real: uvicorn in a subprocess on a free loopback port, over HTTP."""

from __future__ import annotations

import os
import socket
from collections.abc import Iterator
from pathlib import Path

import httpx
import pytest
from symbolink.cli.main import EXIT_BAD_INPUT, build_parser, main
from symbolink.service.examples import PANCAKE_DESIGNATOR
from symbolink.service.local_server import free_port, start_server, stop_server, wait_ready

ROOT = Path(__file__).resolve().parents[2]
TOKEN = "server-test-token"


def server_env(cache_dir: Path) -> dict[str, str]:
    """The warm cache of the session's KB, a reload token and a small body limit."""
    return {
        "SYMBOLINK_CACHE_DIR": str(cache_dir),
        "SYMBOLINK_RELOAD_TOKEN": TOKEN,
        "SYMBOLINK_MAX_BODY_BYTES": "8192",
    }


@pytest.fixture(scope="module")
def server(cache_dir: Path, kb) -> Iterator[str]:
    """A server on the cache the session's ``kb`` fixture filled (so it loads warm)."""
    port = free_port()
    process = start_server(port, env=server_env(cache_dir), cwd=ROOT)
    base = f"http://127.0.0.1:{port}"
    try:
        wait_ready(base, process)
        yield base
    finally:
        code = stop_server(process)
        assert code == 0, f"the server exited with {code}"


def test_a_real_server_translates_over_http(server):
    with httpx.Client(base_url=server, timeout=10.0) as http:
        response = http.post("/v1/translate", json={"text": PANCAKE_DESIGNATOR})
        assert response.status_code == 200
        (step,) = response.json()["steps"]
        assert step["chains"][0]["tool"] == "spatula.blade"
        assert http.get("/healthz").json() == {"status": "ok"}
        metrics = http.get("/metrics").text
        assert 'route="/v1/translate",status="200"' in metrics


def test_a_real_server_refuses_a_streamed_oversized_body(server):
    def chunks():
        yield b'{"text": "'
        for _ in range(64):
            yield b"a" * 1024
        yield b'"}'

    with httpx.Client(base_url=server, timeout=10.0) as http:
        response = http.post(
            "/v1/translate", content=chunks(), headers={"content-type": "application/json"}
        )
        assert response.status_code == 413
        assert response.json()["type"] == "/problems/body-too-large"


def test_a_real_server_refuses_an_announced_oversized_body_without_reading_it(server):
    host, port = server.removeprefix("http://").split(":")
    with socket.create_connection((host, int(port)), timeout=10) as sock:
        sock.sendall(
            b"POST /v1/translate HTTP/1.1\r\nHost: x\r\nContent-Type: application/json\r\n"
            b"Content-Length: 100000000\r\n\r\n{"
        )
        answer = b""
        while b"\r\n\r\n" not in answer:
            data = sock.recv(4096)
            if not data:
                break
            answer += data
    assert answer.startswith(b"HTTP/1.1 413")


def test_a_real_server_reloads_with_the_token(server, kb):
    with httpx.Client(base_url=server, timeout=60.0) as http:
        assert http.post("/v1/kb/reload").status_code == 401
        response = http.post("/v1/kb/reload", headers={"Authorization": f"Bearer {TOKEN}"})
        assert response.status_code == 200, response.text
        assert response.json()["digest"] == kb.digest


def test_two_worker_processes_serve(cache_dir, kb):
    port = free_port()
    process = start_server(port, "--workers", "2", env=server_env(cache_dir), cwd=ROOT)
    base = f"http://127.0.0.1:{port}"
    try:
        # each worker loads its own knowledge base and says 503 until then (readiness is per
        # process): wait until 20 fresh connections in a row, spread over both, find it ready
        streak = [0]

        def ready_in_a_row(status: int, _body: bytes) -> bool:
            streak[0] = streak[0] + 1 if status == 200 else 0
            return streak[0] >= 20

        wait_ready(base, process, done=ready_in_a_row, every=0.02)
        with httpx.Client(base_url=base, timeout=10.0) as http:
            for _ in range(6):
                response = http.post("/v1/translate", json={"triples": [["lift", "spatula"]]})
                assert response.status_code == 200
    finally:
        assert stop_server(process) == 0


def test_serve_parses_its_options():
    args = build_parser().parse_args(
        ["serve", "--host", "0.0.0.0", "--port", "9000", "--workers", "3", "--watch"]
    )
    assert (args.host, args.port, args.workers, args.watch) == ("0.0.0.0", 9000, 3, True)
    defaults = build_parser().parse_args(["serve"])
    assert (defaults.host, defaults.port, defaults.workers, defaults.watch) == (
        "127.0.0.1",
        8000,
        1,
        False,
    )


@pytest.mark.parametrize("argv", [["--port", "70000"], ["--port", "x"], ["--workers", "0"]])
def test_serve_refuses_bad_options(argv, capsys):
    with pytest.raises(SystemExit) as stopped:
        build_parser().parse_args(["serve", *argv])
    assert stopped.value.code == 2
    assert "serve" in capsys.readouterr().err


def test_serve_refuses_a_missing_ontology(tmp_path, capsys, monkeypatch):
    monkeypatch.delenv("SYMBOLINK_ONTOLOGY", raising=False)
    code = main(["serve", "--ontology", str(tmp_path / "missing.owl")])
    assert code == EXIT_BAD_INPUT
    assert "missing.owl" in capsys.readouterr().err
    assert "SYMBOLINK_ONTOLOGY" not in os.environ


def test_serve_refuses_invalid_settings(monkeypatch, capsys):
    from symbolink.service.settings import get_settings

    monkeypatch.setenv("SYMBOLINK_MAX_BODY_BYTES", "nope")
    try:
        assert main(["serve"]) == EXIT_BAD_INPUT
    finally:
        get_settings.cache_clear()
    assert "SYMBOLINK_MAX_BODY_BYTES" in capsys.readouterr().err


def test_connections_get_tcp_nodelay_even_from_a_proto_0_listener():
    """uvicorn --workers binds `socket.socket(AF_INET)` (proto 0): asyncio then leaves Nagle on
    for accepted connections, and h11's two-part responses wait ~40 ms for delayed ACKs."""
    import asyncio

    from symbolink.service.http_protocol import NoDelayHTTPProtocol
    from uvicorn.config import Config
    from uvicorn.server import ServerState

    async def app(scope, receive, send):
        raise AssertionError("not called")

    config = Config(app=app)
    config.load()
    with socket.socket(socket.AF_INET) as listener:
        listener.bind(("127.0.0.1", 0))
        listener.listen()
        with socket.create_connection(listener.getsockname()) as _client:
            conn, _ = listener.accept()
            with conn:
                assert conn.proto == 0
                assert conn.getsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY) == 0

                class Transport(asyncio.Transport):
                    def get_extra_info(self, name, default=None):
                        extra = {
                            "socket": conn,
                            "peername": conn.getpeername(),
                            "sockname": conn.getsockname(),
                        }
                        return extra.get(name, default)

                    def is_closing(self):
                        return False

                    def pause_reading(self):
                        pass

                    def resume_reading(self):
                        pass

                    def write(self, data):
                        pass

                    def close(self):
                        pass

                    def set_write_buffer_limits(self, high=None, low=None):
                        pass

                async def connect() -> None:
                    protocol = NoDelayHTTPProtocol(
                        config=config, server_state=ServerState(), app_state={}
                    )
                    protocol.connection_made(Transport())
                    protocol.connection_lost(None)

                asyncio.run(connect())
                assert conn.getsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY) == 1
