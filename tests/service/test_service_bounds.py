"""Cost bounded by size: caps in every form, executions bounded and stoppable (the worker pool:
test_service_work_pool.py). Nothing here measures time: the tests count work and output, and
check order."""

from __future__ import annotations

import asyncio

import pytest
from service_helpers import assert_problem, lines, scenario, until
from symbolink.core import conflict_sweep
from symbolink.service.app import create_app
from symbolink.service.settings import Settings

LONG = {"dt": 0.001, "step_timeout": 60.0, "rank_samples": 0}  # 60,000 control cycles
#: Next to the oven and under the pancake at once: never reached, so it runs all its cycles.
UNREACHABLE = "('move next to', 'spatula', 'oven')\n('move under', 'spatula', 'pancake')"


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


# -- executions: wall time, queue, cancellation --------------------------------------------------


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
