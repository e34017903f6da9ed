// The studio page: Write → Understand → Watch → Compare, on the service's token-free endpoints.

import examples from "studio:examples";
import { controllerModes, getJson, postJson, Problem } from "./api.js";
import { Editor } from "./editor.js";
import { esc } from "./format.js";
import { KnowledgeBrowser } from "./kbbrowser.js";
import { SceneView } from "./scene3d.js";
import { Timeline } from "./timeline.js";
import { Understand } from "./understand.js";
import { eventsOf, executeAndPose, measuresHtml, Replay, rowsOf } from "./watch.js";

const $ = (id) => document.getElementById(id);
const page = document.body;
const knowledge = { actions: new Map(), objects: new Map(), axes: new Map() };
const editor = new Editor($("source"), $("gutter"), $("error-line"));
const understand = new Understand({
  steps: $("steps"), ignored: $("ignored"), tooltip: $("tooltip"), knowledge,
  goTo: (line, column) => editor.goTo(line, column),
});
const view3d = new SceneView($("viewport"));
const timeline = new Timeline($("timeline"), $("tooltip"), (t) => { replay.pause(); replay.seek(t); });
const replay = new Replay({
  scene: view3d, timeline, play: $("play"), scrub: $("scrub"), clock: $("clock"), speed: $("speed"),
  stepsBox: $("run-steps"), state: $("watch"),
});
let translation = null;
let modeOption = { field: null, values: [] };

function say(text, kind = "") {
  $("message").className = `message ${kind}`;
  $("message").textContent = text;
}

function requestBase() {
  const tool = $("tool").value.trim();
  return { text: editor.text, ...(tool ? { context: { tool_in_hand: tool } } : {}) };
}

/** A problem document as a message; a syntax error also marks its line in the editor. */
function showProblem(error, what) {
  if (!(error instanceof Problem)) { say(`${what} failed: ${error.message}`, "error"); return; }
  const body = error.body;
  if (body.line) {
    editor.showError(body.line, body.column ?? 1);
    const where = `line ${body.line}${body.column ? `, column ${body.column}` : ""}`;
    say(`${body.title ?? "error"} at ${where}: ${body.detail}`, "error");
  } else {
    say(`${body.title ?? `HTTP ${error.status}`}: ${body.detail ?? error.message}`, "error");
  }
  page.dataset.problem = body.type ?? String(error.status);
}

async function translate() {
  delete page.dataset.problem;
  say("translating…");
  try {
    translation = await postJson("/v1/translate", requestBase());
  } catch (error) {
    translation = null;
    understand.clear("The plan could not be read; see the message under the editor.");
    showProblem(error, "translation");
    return null;
  }
  editor.clearError();
  understand.show(translation);
  const chains = translation.steps.reduce((n, s) => n + s.chains.length, 0);
  const ignored = translation.ignored.length ? `, ${translation.ignored.length} ignored` : "";
  say(`${translation.steps.length} step(s), ${chains} chain(s)${ignored}`, "ok");
  fillCompareSteps();
  page.dataset.translated = String(Date.now());
  return translation;
}

function sceneOption() {
  if ($("scene").value !== "inline") return {};
  return { scene: JSON.parse($("scene-json").value) };
}

function axisOrder(linkage) {
  return [...knowledge.axes.values()].filter((a) => a.linkages.includes(linkage))
    .sort((a, b) => a.index - b.index).map((a) => a.name);
}

async function execute() {
  if (!(await translate())) return;
  let scene;
  try { scene = sceneOption(); } catch (error) { say(`inline scene: ${error.message}`, "error"); return; }
  const options = { record_every: Number($("record-every").value) || 0.02 };
  if (modeOption.field && !$("mode").disabled) options[modeOption.field] = $("mode").value;
  say("executing…");
  $("execute").disabled = true;
  try {
    const { answer, frames, view } = await executeAndPose({ ...requestBase(), ...scene, options });
    switchView("replay");
    view3d.setView(view);
    view3d.setTrail(view.poses);
    const units = (axis) => knowledge.axes.get(axis)?.unit ?? "";
    const events = eventsOf(answer.report, frames);
    const rows = rowsOf(answer.report, frames, axisOrder, units);
    timeline.setRun({ ...frames, rows, events });
    $("watch").dataset.events = String(events.length);
    $("timeline").dataset.rows = rows.map((r) => r.label).join("|");
    replay.load(frames, view.poses);
    $("measures").innerHTML = measuresHtml(answer.report);
    const reached = frames.steps.filter((s) => s.reached).length;
    say(`executed: ${reached} of ${frames.steps.length} steps reached in ${frames.duration.toFixed(2)} s simulated`, reached === frames.steps.length ? "ok" : "error");
    replay.play();
  } catch (error) {
    showProblem(error, "execution");
  } finally {
    $("execute").disabled = false;
  }
}

// -- compare: allowed instances --------------------------------------------------------------
function fillCompareSteps() {
  const select = $("cmp-step");
  const previous = select.value;
  select.innerHTML = translation.steps.map((s) => `<option>${esc(s.name)}</option>`).join("");
  if ([...select.options].some((o) => o.value === previous)) select.value = previous;
  fillWithout();
}

function fillWithout() {
  const step = translation?.steps.find((s) => s.name === $("cmp-step").value);
  const names = step ? [...new Set(step.chains.flatMap((c) => c.sources.map((s) => s.name).filter(Boolean)))] : [];
  $("cmp-without").innerHTML = `<option value="">(nothing)</option>${names.map((n) => `<option>${esc(n)}</option>`).join("")}`;
}

async function sample() {
  if (!translation && !(await translate())) return;
  const without = $("cmp-without").value || null;
  say("sampling allowed poses…");
  try {
    const answer = await postJson("/v1/instances", {
      ...requestBase(), step: $("cmp-step").value, without, n: Number($("cmp-n").value) || 20,
    });
    const colours = view3d.showInstances(answer);
    $("legend").innerHTML = answer.groups.map((g, i) => `<i style="background:${colours[i]}"></i>${esc(g.label)}: ${g.poses.length} poses`).join("");
    $("cmp-summary").textContent = `tool frame ${answer.tool_frame}; each pose satisfies every chain of its group`;
    say(`sampled ${answer.groups.map((g) => g.poses.length).join(" and ")} allowed poses`, "ok");
    page.dataset.instances = answer.groups.map((g) => g.poses.length).join(",");
  } catch (error) {
    showProblem(error, "sampling");
  }
}

function switchView(name) {
  for (const b of document.querySelectorAll("[data-view]")) b.classList.toggle("active", b.dataset.view === name);
  $("replay-controls").hidden = name !== "replay";
  $("compare-controls").hidden = name !== "compare";
  $("timeline").hidden = name !== "replay";
  $("run-steps").hidden = name !== "replay";
  if (name === "replay") { view3d.clearInstances(); $("legend").innerHTML = ""; }
  else replay.pause();
}

// -- start-up --------------------------------------------------------------------------------
async function loadKnowledge() {
  const [info, actions, synonyms, objects, axes] = await Promise.all(
    ["/v1/kb", "/v1/kb/actions", "/v1/kb/synonyms", "/v1/kb/objects", "/v1/kb/axes"].map(getJson));
  actions.forEach((a) => knowledge.actions.set(a.name, a));
  objects.forEach((o) => knowledge.objects.set(o.name, o));
  axes.forEach((a) => knowledge.axes.set(a.name, a));
  const digest = String(info.digest ?? "").slice(0, 10);
  $("kb-status").textContent = `knowledge base ${digest} · ${actions.length} actions · ${synonyms.length} phrases · ${objects.length} objects`;
  new KnowledgeBrowser({
    buttons: [...document.querySelectorAll("[data-kb]")], filter: $("kb-filter"), table: $("kb-table"),
    lists: { actions, synonyms, objects, axes },
  }).render();
}

async function loadModes() {
  try { modeOption = await controllerModes(); } catch { modeOption = { field: null, values: [] }; }
  const select = $("mode");
  if (modeOption.values.length) {
    select.innerHTML = modeOption.values.map((v) => `<option>${esc(v)}</option>`).join("");
    if (modeOption.default) select.value = modeOption.default;
    select.disabled = false;
    $("mode-note").textContent = "";
  } else {
    select.disabled = true;
    $("mode-note").textContent = "this server's /v1/execute has no controller-mode option";
  }
}

function setUp() {
  const plans = examples.plans;
  $("example").innerHTML = plans.map((p, i) => `<option value="${i}">${esc(p.name)}</option>`).join("");
  $("example").addEventListener("change", () => { editor.text = plans[+$("example").value].text; translate(); });
  $("scene-json").value = examples.scenes[0]?.text ?? "{}";
  $("scene").addEventListener("change", () => { $("scene-json").hidden = $("scene").value !== "inline"; });
  $("translate").addEventListener("click", translate);
  $("execute").addEventListener("click", execute);
  $("sample").addEventListener("click", sample);
  $("cmp-step").addEventListener("change", fillWithout);
  for (const b of document.querySelectorAll("[data-view]")) b.addEventListener("click", () => switchView(b.dataset.view));
  $("source").addEventListener("keydown", (e) => {
    if (e.key === "Enter" && (e.ctrlKey || e.metaKey)) { e.preventDefault(); translate(); }
  });
  editor.text = plans[0]?.text ?? "";
}

/** Retry `work` while the service answers 503 (knowledge base still loading), up to ~2 min. */
async function whenReady(work) {
  for (let attempt = 0; ; attempt++) {
    try {
      return await work();
    } catch (error) {
      if (!(error instanceof Problem) || error.status !== 503 || attempt >= 120) throw error;
      $("kb-status").textContent = `waiting for the knowledge base… (${error.body.detail ?? "503"})`;
      await new Promise((resolve) => setTimeout(resolve, 1000));
    }
  }
}

async function start() {
  setUp();
  try {
    view3d.setView(await getJson("/v1/scene"));
    await Promise.all([whenReady(loadKnowledge), loadModes()]);
    await translate();
    page.dataset.ready = "true";
  } catch (error) {
    showProblem(error, "start-up");
    page.dataset.ready = "error";
  }
}

start();
