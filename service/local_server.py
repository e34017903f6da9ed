"""``symbolink serve`` as a child process on a loopback port: for benchmarks, load and fault tests.

Standard library only (the package does not depend on an HTTP client).
"""

from __future__ import annotations

import os
import signal
import socket
import subprocess
import sys
import time
import urllib.error
import urllib.request
from collections.abc import Callable, Mapping
from typing import IO


class ServerError(RuntimeError):
    """The child server exited, or did not answer as expected in time."""


def free_port(host: str = "127.0.0.1") -> int:
    """A TCP port on ``host`` that nothing listens on right now."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as sock:
        sock.bind((host, 0))
        return sock.getsockname()[1]


def start_server(
    port: int,
    *args: str,
    env: Mapping[str, str] | None = None,
    output: IO[bytes] | int = subprocess.DEVNULL,
    cwd: str | os.PathLike[str] | None = None,
    python: str | os.PathLike[str] = sys.executable,
) -> subprocess.Popen:
    """Start ``symbolink serve --port PORT --log-level warning *args`` (not yet ready).

    ``env`` is added to this process' environment; stdout and stderr go to ``output``;
    ``python`` is the interpreter (another checkout's venv serves that checkout's code).
    """
    command = [os.fspath(python), "-m", "symbolink.cli.main", "serve", "--port", str(port)]
    return subprocess.Popen(
        [*command, "--log-level", "warning", *args],
        cwd=cwd,
        env={**os.environ, **(env or {})},
        stdout=output,
        stderr=subprocess.STDOUT,
    )


def _get(url: str) -> tuple[int, bytes]:
    try:
        with urllib.request.urlopen(url, timeout=2.0) as response:
            return response.status, response.read()
    except urllib.error.HTTPError as error:
        return error.code, error.read()


def wait_ready(
    url: str,
    process: subprocess.Popen,
    timeout: float = 90.0,
    path: str = "/readyz",
    done: Callable[[int, bytes], bool] = lambda status, _body: status == 200,
    every: float = 0.1,
) -> bytes:
    """Poll ``url + path`` until ``done(status, body)``; returns that body.

    Raises :class:`ServerError` when the process exits first or ``timeout`` [s] passes.
    """
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if process.poll() is not None:
            raise ServerError(f"the server exited with {process.returncode}")
        try:
            status, body = _get(url + path)
            if done(status, body):
                return body
        except (urllib.error.URLError, ConnectionError, TimeoutError):
            pass
        time.sleep(every)
    raise ServerError(f"{url}{path} did not answer as expected within {timeout} s")


def stop_server(process: subprocess.Popen, timeout: float = 15.0) -> int:
    """SIGINT, then SIGKILL after ``timeout`` [s]; the exit code."""
    if process.poll() is None:
        process.send_signal(signal.SIGINT)
        try:
            process.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            process.kill()
            process.wait(timeout=5)
    return process.returncode
