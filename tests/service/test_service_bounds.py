"""Cost bounded by size: caps in every form, work in bounded pools, executions bounded and
stoppable. Nothing here measures time: the tests count work and output, and check order."""

from __future__ import annotations

import asyncio
import threading
from collections.abc import Callable
from typing import Any

import httpx
import pytest
from service_helpers import assert_problem
from symbolink.core import conflict_sweep
from symbolink.service.app import create_app
from symbolink.service.routers import translate as translate_route
from symbolink.service.settings import Settings

LONG = {"dt": 0.001, "step_timeout": 60.0, "rank_samples": 0}  # 60,000 control cycles
#: Next to the oven and under the pancake at once: never reached, so it runs all its cycles.
UNREACHABLE = "('move next to', 'spatula', 'oven')\n('move under', 'spatula', 'pancake')"


def lines(n: int, line: str = "('lift', 'spatula')") -> str:
    return "\n".join([line] * n)


@pytest.mark.parametrize(
    ("settings", "body", "setting"),
    [
        ({"max_instructions": 10}, {"text": lines(11)}, "SYMBOLINK_MAX_INSTRUCTIONS"),
        (
            {"max_instructions": 10},  # 4 steps naming the same 3 triples: 12 instructions
            {
                "triples": [["lift", "spatula"]] * 3,
                "steps": [{"name": f"s{i}", "constraints": [0, 1, 2]} for i in range(4)],
            },
            "SYMBOLINK_MAX_INSTRUCTIONS",
        ),
        (
            {"max_plan_steps": 2},
            {
                "text": "(plan p (constraint c ('lift', 'spatula'))"
                " (step a c) (step b c) (step d c))"
            },
            "SYMBOLINK_MAX_PLAN_STEPS",
        ),
        ({"max_step_members": 5}, {"text": lines(6)}, "SYMBOLINK_MAX_STEP_MEMBERS"),
        ({"max_answer_bytes": 4096}, {"text": lines(40)}, "SYMBOLINK_MAX_ANSWER_BYTES"),
    ],
)
def test_translations_over_a_cap_are_refused_naming_the_setting(
    make_client, settings, body, setting
):
    problem = assert_problem(
        make_client(**settings).post("/v1/translate", json=body), 422, "limit-exceeded"
    )
    assert problem["setting"] == setting
    assert problem["requested"] > problem["limit"]


def test_the_text_cap_holds_by_default(client):
    problem = assert_problem(
        client.post("/v1/translate", json={"text": lines(1025)}), 422, "limit-exceeded"
    )
    assert (problem["limit"], problem["setting"]) == (1024, "SYMBOLINK_MAX_INSTRUCTIONS")


def opposed_text(n: int) -> str:
    """n instructions on one chain, half above and half below: n²/4 conflicts."""
    return (
        lines(n // 2, "('move over', 'spatula', 'pancake')")
        + "\n"
        + lines(n - n // 2, "('move under', 'spatula', 'pancake')")
    )


def counting_conflicts(monkeypatch) -> list[int]:
    made: list[int] = []
    real = conflict_sweep.AxisConflict
    monkeypatch.setattr(conflict_sweep, "AxisConflict", lambda *args: made.append(1) or real(*args))
    return made


def test_translate_work_and_answer_grow_linearly_with_conflicting_text(client, monkeypatch):
    made = counting_conflicts(monkeypatch)
    sizes = {}
    for n in (16, 64, 256):
        made.clear()
        answer = client.post("/v1/translate", json={"text": opposed_text(n)})
        assert answer.status_code == 200, answer.text
        (step,) = answer.json()["steps"]
        assert step["conflict_count"] >= (n // 2) ** 2  # every conflict is counted ...
        assert len(step["conflicts"]) == len(made) <= 100  # ... but at most 100 are built
        sizes[n] = len(answer.content)
    # the answer carries each instruction once (its source), plus at most 100 conflicts
    assert sizes[256] / 256 <= 1.2 * sizes[64] / 64


def test_check_work_and_answer_are_bounded_by_its_chains(client, monkeypatch):
    translation = client.post("/v1/translate", json={"text": opposed_text(200)}).json()
    made = counting_conflicts(monkeypatch)
    answer = client.post("/v1/check", json=translation)
    assert answer.status_code == 200, answer.text
    (step,) = answer.json()["steps"]
    assert step["conflict_count"] == translation["steps"][0]["conflict_count"]
    assert len(made) == len(step["conflicts"]) == 100


def test_check_caps_its_chains_and_rank_work(make_client, client):
    chain = client.post("/v1/translate", json={"text": lines(1)}).json()["steps"][0]["chains"][0]
    body = {"steps": [{"name": "s", "chains": [chain] * 5}]}
    problem = assert_problem(
        make_client(max_check_chains=4).post("/v1/check", json=body), 422, "limit-exceeded"
    )
    assert problem["setting"] == "SYMBOLINK_MAX_CHECK_CHAINS"
    ranked = {**body, "rank_test": True, "samples": 10}  # 10 pairs × 10 samples = 100
    problem = assert_problem(
        make_client(max_rank_work=99).post("/v1/check", json=ranked), 422, "limit-exceeded"
    )
    assert (problem["requested"], problem["setting"]) == (100, "SYMBOLINK_MAX_RANK_WORK")


# -- the event loop only does I/O ---------------------------------------------------------------
def blocked_translate(monkeypatch) -> tuple[threading.Event, threading.Event]:
    """Make translations wait in their worker thread until ``release`` is set."""
    entered, release = threading.Event(), threading.Event()
    real = translate_route.translate

    def slow(*args: Any) -> Any:
        entered.set()
        release.wait(timeout=30)
        return real(*args)

    monkeypatch.setattr(translate_route, "translate", slow)
    return entered, release


def scenario(app, steps: Callable[[httpx.AsyncClient, Any], Any]) -> Any:
    async def run() -> Any:
        transport = httpx.ASGITransport(app=app)
        async with (
            app.router.lifespan_context(app),
            httpx.AsyncClient(transport=transport, base_url="http://test") as http,
        ):
            return await steps(http, app.state.services)

    return asyncio.run(run())


async def until(condition: Callable[[], bool]) -> None:
    for _ in range(3000):  # a bound on the loop, not a clock: each turn yields to the server
        if condition():
            return
        await asyncio.sleep(0.01)
    raise AssertionError("the condition never held")


def test_probes_answer_while_every_worker_is_busy(kb, cache_dir, monkeypatch):
    entered, release = blocked_translate(monkeypatch)
    app = create_app(Settings(cache_dir=cache_dir, worker_threads=1), knowledge=kb)

    async def steps(http, services):
        work = asyncio.create_task(http.post("/v1/translate", json={"text": lines(3)}))
        await until(entered.is_set)
        for probe in ("/healthz", "/readyz", "/metrics"):
            assert (await http.get(probe)).status_code == 200
        assert not work.done()  # the probes were answered while the translation was held
        release.set()
        assert (await work).status_code == 200
        return services.work.completed

    assert scenario(app, steps) == 1


def test_a_full_work_queue_answers_429_with_retry_after(kb, cache_dir, monkeypatch):
    entered, release = blocked_translate(monkeypatch)
    app = create_app(Settings(cache_dir=cache_dir, worker_threads=1, max_queued=0), knowledge=kb)

    async def steps(http, services):
        held = asyncio.create_task(http.post("/v1/translate", json={"text": lines(1)}))
        await until(entered.is_set)
        refused = await http.post("/v1/translate", json={"text": lines(2)})
        release.set()
        assert (await held).status_code == 200
        return refused

    refused = scenario(app, steps)
    assert_problem(refused, 429, "service-busy")
    assert refused.headers["retry-after"] == "1"


def test_work_waits_on_the_loop_and_reaches_a_thread_only_when_one_is_free():
    from symbolink.service.work_pool import WorkPool

    pool = WorkPool(threads=2, max_queued=8)
    release = threading.Event()

    def held() -> int:
        release.wait(timeout=30)
        return 1

    async def run() -> tuple[tuple[int, int], list[int]]:
        tasks = [asyncio.create_task(pool.run(held)) for _ in range(5)]
        await until(lambda: pool.running == 2)
        for _ in range(20):  # the other three stay on the loop, not in the executor's queue
            await asyncio.sleep(0)
        seen = (pool.running, pool.in_flight)
        release.set()
        return seen, await asyncio.gather(*tasks)

    try:
        assert asyncio.run(run()) == ((2, 5), [1] * 5)
        assert (pool.running, pool.in_flight, pool.completed) == (0, 0, 5)
    finally:
        pool.close()


def test_work_whose_request_was_cancelled_keeps_its_place_in_the_bound_until_done():
    from symbolink.service.errors import ServiceBusy
    from symbolink.service.work_pool import WorkPool

    pool = WorkPool(threads=1, max_queued=0)
    entered, release = threading.Event(), threading.Event()

    def held() -> str:
        entered.set()
        release.wait(timeout=30)
        return "done"

    async def run() -> tuple[int, bool, int, int]:
        waiting = asyncio.create_task(pool.run(held))
        await until(entered.is_set)
        waiting.cancel()  # the client hung up: the request stops waiting ...
        with pytest.raises(asyncio.CancelledError):
            await waiting
        in_flight = pool.in_flight
        try:
            pool.admit()  # ... but its work still holds the only worker
            refused = False
        except ServiceBusy:
            refused = True
        release.set()
        await until(lambda: pool.in_flight == 0)
        return in_flight, refused, pool.completed, len(await asyncio.gather(pool.run(str)))

    try:
        assert asyncio.run(run()) == (1, True, 1, 1)
    finally:
        pool.close()


def test_jobs_that_finish_before_the_loop_runs_are_handed_back_by_one_wake_up():
    """The hand-back is coalesced: four jobs done while the loop is busy cost the loop one
    ``call_soon_threadsafe`` (one self-pipe write, one callback), not four."""
    import time

    from symbolink.service.work_pool import WorkPool

    pool = WorkPool(threads=4, max_queued=0)
    release = threading.Event()

    def held(i: int) -> int:
        release.wait(timeout=30)
        return i

    async def run() -> tuple[int, list[int]]:
        tasks = [asyncio.create_task(pool.run(lambda i=i: held(i))) for i in range(4)]
        await until(lambda: pool.running == 4)
        loop = asyncio.get_running_loop()
        wake_ups: list[Any] = []
        real = loop.call_soon_threadsafe

        def counted(*args: Any) -> Any:
            wake_ups.append(args)
            return real(*args)

        loop.call_soon_threadsafe = counted  # type: ignore[method-assign]
        release.set()
        for _ in range(3000):  # the loop stays busy here (no await) until all four are done
            if pool.completed == 0 and len(pool._hand_back._outcomes) == 4:  # type: ignore
                break
            time.sleep(0.01)
        results = await asyncio.gather(*tasks)
        return len(wake_ups), results

    try:
        assert asyncio.run(run()) == (1, [0, 1, 2, 3])
        assert (pool.running, pool.in_flight, pool.completed) == (0, 0, 4)
    finally:
        pool.close()


# -- executions: wall time, queue, cancellation --------------------------------------------------
def test_work_hands_back_its_result_or_its_error_to_the_request():
    from symbolink.service.work_pool import WorkPool

    pool = WorkPool(threads=2, max_queued=4)

    def failing() -> None:
        raise ValueError("bad plan")

    async def run() -> list[str]:
        with pytest.raises(ValueError, match="bad plan"):
            await pool.run(failing)
        return await asyncio.gather(*(pool.run(lambda i=i: f"job {i}") for i in range(4)))

    try:
        assert asyncio.run(run()) == [f"job {i}" for i in range(4)]
        assert (pool.running, pool.in_flight, pool.completed) == (0, 0, 5)
    finally:
        pool.close()


def test_an_execution_over_its_wall_time_is_stopped_and_says_how_far_it_got(make_client):
    client = make_client(execution_wall_timeout=1.0)
    body = {"text": UNREACHABLE, "options": LONG}
    problem = assert_problem(client.post("/v1/execute", json=body), 422, "execution-timeout")
    assert problem["setting"] == "SYMBOLINK_EXECUTION_WALL_TIMEOUT"
    assert (problem["completed_steps"], problem["total_steps"]) == (0, 1)
    services = client.app.state.services
    assert services.executions.stopped == 1
    assert 'symbolink_executions_total{result="timeout"} 1.0' in client.get("/metrics").text
    # the next execution gets a fresh worker process and runs
    quick = {"text": lines(1), "options": {"dt": 0.02, "step_timeout": 2.0, "rank_samples": 0}}
    assert client.post("/v1/execute", json=quick).status_code == 200


def test_executions_queue_with_a_bound_and_stop_when_the_request_is_cancelled(kb, cache_dir):
    settings = Settings(cache_dir=cache_dir, max_queued_executions=0, execution_wall_timeout=120)
    app = create_app(settings, knowledge=kb)

    async def steps(http, services):
        body = {"text": UNREACHABLE, "options": LONG}
        running = asyncio.create_task(http.post("/v1/execute", json=body))
        await until(lambda: services.executions.slots.in_flight == 1)
        refused = await http.post("/v1/execute", json=body)
        running.cancel()  # the client gives up
        with pytest.raises(asyncio.CancelledError):
            await running
        await until(lambda: services.executions.stopped == 1)
        return refused, services.executions.slots.in_flight

    refused, in_flight = scenario(app, steps)
    assert_problem(refused, 429, "service-busy")
    assert refused.headers["retry-after"] == "1"
    assert in_flight == 0


def test_in_thread_mode_an_execution_over_its_wall_time_is_answered_the_same(make_client):
    client = make_client(execution_workers="thread", execution_wall_timeout=0.2)
    # 10,000 cycles: the abandoned thread runs on for a second or so, unseen
    body = {"text": UNREACHABLE, "options": {**LONG, "step_timeout": 10.0}}
    problem = assert_problem(client.post("/v1/execute", json=body), 422, "execution-timeout")
    assert problem["completed_steps"] == 0
