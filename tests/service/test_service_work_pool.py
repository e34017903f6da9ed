"""The event loop only does I/O: parsing, translation and encoding run in the bounded worker
pool; probes answer while every worker is busy, a full queue answers 429, and the pool's hop
(admission, cancellation, hand-back) keeps its bound. Nothing here measures time.
"""

from __future__ import annotations

import asyncio
import threading
from typing import Any

import pytest
from service_helpers import assert_problem, blocked_translate, lines, scenario, until
from symbolink.service.app import create_app
from symbolink.service.settings import Settings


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
