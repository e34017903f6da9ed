"""The child side of :mod:`.executions`: a process that runs executions and rank tests.

It reads jobs from its end of a pipe and answers with tuples:

* ``("ready",)`` once, when it has started (imports done, bundled robot and scene loaded);
* ``("progress", completed, name, reached, time)`` after each executed step (``time`` [s] of
  simulated time);
* ``("done", payload, extra)``: an execution's report as encoded JSON bytes with ``extra`` its
  ``reached`` flag, or a rank test's results (a list) with ``extra`` = (robot, scene);
* ``("error", module, class name, message, details)`` for a domain error (re-raised by the
  parent as the same class), ``("crash", text)`` for anything else (a bug).

It keeps its robots and the bundled scene between jobs (its own :class:`Runtime`) and exits
when the pipe closes. The parent terminates it to stop a job (wall-time bound, client gone).
"""

from __future__ import annotations

import contextlib
from multiprocessing.connection import Connection
from typing import Any

from .report_answers import ExecutionReportOut  # at start-up, not in a job's wall time
from .runtime import Runtime
from .settings import Settings


def serve(conn: Connection, settings: Settings) -> None:
    """Load the bundled robot and scene, say ``("ready",)``, then answer jobs from ``conn``
    until it closes."""
    runtime = Runtime(settings)
    # The start-up cost is not the first job's (its wall time is the job's). A broken bundled
    # robot is reported by the job that uses it.
    with contextlib.suppress(Exception):
        runtime.preload()
    conn.send(("ready",))
    while True:
        try:
            job = conn.recv()
        except (EOFError, OSError):
            return
        conn.send(answer(job, runtime, conn))


def answer(job: tuple[Any, ...], runtime: Runtime, conn: Any) -> tuple[Any, ...]:
    """The answer tuple of ``job``; progress goes to ``conn.send``."""
    from symbolink.core import SymbolinkError

    try:
        kind, *args = job
        if kind == "execute":
            return _execute(runtime, conn, *args)
        if kind == "preload":
            runtime.preload()
            return ("done", None, None)
        return _rank(runtime, *args)
    except SymbolinkError as error:
        kind_of = type(error)
        return ("error", kind_of.__module__, kind_of.__qualname__, error.message, error.details)
    except RecursionError:
        message = "the request nests too deeply for the controller (e.g. a long chain of `on`)"
        return ("error", "symbolink.service.errors", "LimitExceeded", message, {})
    except Exception as error:  # a bug: reported as such by the parent
        return ("crash", f"{type(error).__name__}: {error}")


def _execute(
    runtime: Runtime,
    conn: Any,
    robot_name: str | None,
    scene: dict[str, Any] | None,
    steps: tuple[Any, ...],
    options: dict[str, Any],
) -> tuple[Any, ...]:
    from symbolink.controller import ExecutionOptions, execute

    from .pipeline import encode

    robot = runtime.robot(robot_name)
    world = runtime.scene(scene)

    def progress(index: int, report: Any) -> None:
        conn.send(("progress", index + 1, report.name, report.reached, report.time))

    whole = execute(steps, robot, world, ExecutionOptions(**options), on_step=progress)
    return ("done", encode(ExecutionReportOut.wire_of(whole)), whole.reached)


def _rank(
    runtime: Runtime,
    robot_name: str | None,
    scene: dict[str, Any] | None,
    sets: tuple[Any, ...],
    samples: int,
    seed: int,
) -> tuple[Any, ...]:
    from .rank import rank_tests

    robot = runtime.robot(robot_name)
    world = runtime.scene(scene)
    results = [rank_tests(s, i, robot, world, samples, seed) for i, s in enumerate(sets)]
    return ("done", results, (robot.name, world.name))
