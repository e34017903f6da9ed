"""The studio page in a real (headless) browser against a live server: write, understand,
watch, compare. Each test saves a screenshot (``studio.png`` is the README's figure)."""

from __future__ import annotations

import json
import urllib.error
import urllib.request
from importlib import resources
from pathlib import Path

import numpy as np
from matplotlib import image

#: The paper's designator (SPEC §2), as the grammar tests read it.
PAPER_DESIGNATOR = (
    Path(__file__).resolve().parents[1] / "fixtures" / "designators" / "paper.lisp"
).read_text(encoding="utf-8")

#: A plan whose third line does not parse (a step without its closing parenthesis).
BROKEN_PLAN = """\
(plan broken
  (constraint cl ('lift', 'spatula'))
  (step lift cl (
  )"""


def post(url: str, body: dict) -> tuple[int, dict]:
    request = urllib.request.Request(
        url, json.dumps(body).encode(), {"Content-Type": "application/json"}
    )
    try:
        with urllib.request.urlopen(request, timeout=60) as response:
            return response.status, json.load(response)
    except urllib.error.HTTPError as error:
        return error.code, json.load(error)


def translate_in_page(page, text: str) -> None:
    before = page.get_attribute("body", "data-translated")
    page.fill("#source", text)
    page.press("#source", "Control+Enter")
    page.wait_for_function(
        "([before]) => document.body.dataset.translated !== before"
        " || document.body.dataset.problem",
        arg=[before],
    )


def test_paper_designator_shows_the_spatula_pancake_height_bound(page, studio_url, screenshots):
    translate_in_page(page, PAPER_DESIGNATOR)
    status, answer = post(
        f"{studio_url}/v1/translate",
        {"text": PAPER_DESIGNATOR, "context": {"tool_in_hand": "spatula"}},
    )
    assert status == 200
    chain = next(c for c in answer["steps"][0]["chains"] if c["object"] == "pancake")
    lo, hi = chain["positions"][chain["axes"].index("height")]
    # under a pancake resting on the oven: the blade between the oven's top and the pancake's
    # centre plane (sizes from the ontology)
    assert lo is not None and hi is not None and lo < hi <= 0

    row = page.locator("tr[data-tool='spatula.blade'][data-object='pancake'][data-axis='height']")
    assert row.count() == 1
    assert float(row.get_attribute("data-hi")) == hi
    assert float(row.get_attribute("data-lo")) == lo
    cells = row.locator("td")
    shown = f"[{lo:g}, {0.0 if hi == 0 else hi:g}] m".replace("-", "−")
    assert cells.nth(1).inner_text() == shown
    assert cells.nth(2).inner_text() == "1"  # weighted
    assert "under" in cells.nth(3).inner_text()  # the source instruction

    row.hover()
    tooltip = page.locator("#tooltip")
    tooltip.wait_for(state="visible")
    text = tooltip.inner_text()
    assert "height <" in text  # the rule
    assert "ontology" in text  # the action's rule as the ontology states it
    assert "spatula.blade.height = 0.003 m" in text and "pancake.height = 0.01 m" in text
    page.screenshot(path=screenshots / "studio_translate.png")


def test_syntax_error_shows_its_line(page, studio_url, screenshots):
    status, problem = post(f"{studio_url}/v1/translate", {"text": BROKEN_PLAN})
    assert status == 422 and problem["type"] == "/problems/syntax-error"
    line, column = problem["line"], problem["column"]
    assert line > 1

    translate_in_page(page, BROKEN_PLAN)
    assert page.get_attribute("body", "data-problem") == "/problems/syntax-error"
    marker = page.locator("#error-line")
    assert marker.is_visible()
    assert marker.get_attribute("data-line") == str(line)
    assert page.locator("#gutter .err").inner_text() == str(line)
    message = page.locator("#message").inner_text()
    assert f"line {line}, column {column}" in message
    # the caret sits where the service says the error is
    caret = page.evaluate("() => document.getElementById('source').selectionStart")
    lines = BROKEN_PLAN.split("\n")
    assert caret == sum(len(x) + 1 for x in lines[: line - 1]) + column - 1
    page.screenshot(path=screenshots / "studio_syntax_error.png")


def _viewport_colours(path: Path) -> np.ndarray:
    pixels = image.imread(path)[..., :3]
    return pixels.reshape(-1, 3)


def test_pancake_plan_replays_to_its_last_frame_with_all_steps_reached(
    page, studio_url, screenshots
):
    plan = resources.files("symbolink.examples").joinpath("pancake.plan").read_text()
    status, answer = post(
        f"{studio_url}/v1/execute",
        {"text": plan, "context": {"tool_in_hand": "spatula"}, "options": {"record_every": 0.02}},
    )
    assert status == 200
    report = answer["report"]
    page.fill("#source", plan)
    page.select_option("#speed", "4")
    page.click("#execute")
    watch = page.locator("#watch")
    page.wait_for_selector("#watch[data-state='ended']", timeout=120_000)
    frames = int(watch.get_attribute("data-frames"))
    assert frames > 20
    assert int(watch.get_attribute("data-frame")) == frames - 1
    steps = page.locator(".run-step")
    assert steps.count() == 4
    assert [steps.nth(i).get_attribute("data-step") for i in range(4)] == [
        "approach",
        "under",
        "lift",
        "flip",
    ]
    assert page.locator(".run-step[data-reached='true']").count() == 4
    assert f"frame {frames}/{frames}" in page.locator("#clock").inner_text()
    assert frames == sum(len(s["trajectory"]["times"]) for s in report["steps"])

    # Beside the replay: one timeline row per weighted axis of each chain, every event marked.
    expected_rows = {
        f"{chain['label']} · {axis['axis']}"
        for step in report["steps"]
        for chain in step["chains"]
        for axis in chain["axes"]
    }
    assert set(page.get_attribute("#timeline", "data-rows").split("|")) == expected_rows
    events = sum(len(s["events"]) + len(s.get("penetrations", [])) for s in report["steps"])
    assert int(watch.get_attribute("data-events")) == events > 0
    # distances are listed exactly when the report has them (the controller issue adds them)
    has_measures = any("min_distances" in s for s in report["steps"])
    assert (page.locator("[data-measures]").count() == 4) == has_measures

    # The robot is drawn: the 3-D view shows its orange links, and it moved during the replay.
    page.locator("#viewport").screenshot(path=screenshots / "studio_viewport_end.png")
    page.locator("#scrub").fill("0")
    page.locator("#viewport").screenshot(path=screenshots / "studio_viewport_start.png")
    end = _viewport_colours(screenshots / "studio_viewport_end.png")
    start = _viewport_colours(screenshots / "studio_viewport_start.png")
    orange = (end[:, 0] > 0.85) & (end[:, 1] > 0.45) & (end[:, 1] < 0.65) & (end[:, 2] < 0.3)
    assert orange.sum() > 500
    assert np.abs(end - start).sum(axis=1).astype(bool).sum() > 500

    # The figure: the blade pushed under the pancake, the axes over time beside it.
    under = page.locator(".run-step[data-step='under']")
    under.click()
    page.locator("#scrub").fill(str(int(watch.get_attribute("data-frame")) + 4))
    assert "under" in page.locator("#clock").inner_text()
    page.screenshot(path=screenshots / "studio.png")


def test_an_inline_scene_is_executed_and_drawn(page):
    """The scene selector's inline JSON goes to /v1/execute and /v1/scene/poses; a long
    trajectory's joint rows go in several small requests (below the body limit)."""
    plan = resources.files("symbolink.examples").joinpath("pancake.plan").read_text()
    page.fill("#source", plan)
    page.select_option("#scene", "inline")
    scene = json.loads(page.input_value("#scene-json"))
    scene["objects"]["oven"]["position"][0] = 0.72  # 3 cm closer to the robot
    page.fill("#scene-json", json.dumps(scene))
    page.select_option("#speed", "4")
    page.fill("#record-every", "0.01")
    posed: list[dict] = []
    page.on(
        "request",
        lambda r: posed.append(r.post_data_json) if r.url.endswith("/v1/scene/poses") else None,
    )
    with page.expect_request("**/v1/execute") as run:
        page.click("#execute")
    assert run.value.post_data_json["options"]["record_every"] == 0.01
    page.wait_for_selector("#watch[data-state='ended']", timeout=120_000)
    assert page.locator(".run-step").count() == 4
    frames = int(page.get_attribute("#watch", "data-frames"))
    assert len(posed) == -(-frames // 250) >= 2  # ceil: rows in chunks of at most 250
    assert sum(len(body["q"]) for body in posed) == frames
    for body in posed:
        assert body["scene"]["objects"]["oven"]["position"][0] == 0.72


def test_allowed_instances_with_and_without_a_constraint(page, screenshots):
    plan = resources.files("symbolink.examples").joinpath("pancake.plan").read_text()
    translate_in_page(page, plan)
    page.click("[data-view='compare']")
    page.select_option("#cmp-step", "lift")
    page.select_option("#cmp-without", "co")
    page.fill("#cmp-n", "12")
    page.click("#sample")
    page.wait_for_selector("body[data-instances]", state="attached", timeout=60_000)
    counts = [int(n) for n in page.get_attribute("body", "data-instances").split(",")]
    assert len(counts) == 2 and all(0 < n <= 12 for n in counts)
    legend = page.locator("#legend").inner_text()
    assert "lift without co" in legend
    page.screenshot(path=screenshots / "studio_instances.png")


def test_ignored_instructions_and_conflicts_are_highlighted(page, screenshots):
    page.select_option("#example", label="ignored_and_conflict.txt")
    page.wait_for_selector("#ignored-list")
    ignored = page.locator("#ignored-list").inner_text()
    assert "dance" in ignored and "unknown action 'dance'" in ignored
    conflicts = page.locator(".step[data-step='clash'] .conflicts").inner_text()
    assert "height" in conflicts
    assert page.locator(".step[data-step='clash'] tr.conflict[data-axis='height']").count() >= 1
    assert page.locator(".step[data-step='clash'] .badge.bad").count() == 1
    page.locator("#ignored-list li").first.click()  # jumps to the ignored instruction's line
    caret_line = page.evaluate(
        "() => { const t = document.getElementById('source');"
        " return t.value.slice(0, t.selectionStart).split('\\n').length; }"
    )
    assert caret_line == 6
    page.screenshot(path=screenshots / "studio_ignored.png")


def test_the_controller_mode_selector_follows_the_execute_schema(page, studio_url):
    """Enabled with the modes `/v1/execute` documents, else disabled with a note."""
    with urllib.request.urlopen(f"{studio_url}/openapi.json", timeout=30) as response:
        schemas = json.load(response)["components"]["schemas"]
    option = schemas["ExecuteOptionsIn"]["properties"].get("mode")
    select = page.locator("#mode")
    if option is None:
        assert select.is_disabled()
        assert "no controller-mode option" in page.locator("#mode-note").inner_text()
    else:
        assert select.is_enabled()
        assert len(select.locator("option").all_inner_texts()) >= 2


def test_knowledge_base_is_browsable(page):
    page.click("#kb summary")
    page.click("[data-kb='objects']")
    page.fill("#kb-filter", "pancake")
    rows = page.locator("#kb-table tbody tr").all_inner_texts()
    pancake = [r for r in rows if r.split("\t")[0] == "pancake"]
    assert len(pancake) == 1 and "height 0.01" in pancake[0]
    assert all("pancake" in r.lower() for r in rows)  # the filter kept only matching rows
    page.click("[data-kb='synonyms']")
    page.fill("#kb-filter", "push under")
    assert "push under" in page.locator("#kb-table tbody").inner_text()
