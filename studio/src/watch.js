// "Watch": execute the plan (/v1/execute with record_every), turn the recorded joint values
// into link poses (/v1/scene/poses), replay them with play/pause/scrub/speed, synced with the
// timeline of every weighted axis.

import { postJson } from "./api.js";
import { clock, esc, num } from "./format.js";

/** Frames of the whole run: joint rows, absolute times [s], step index per frame. */
export function framesOf(report) {
  const q = [];
  const times = [];
  const stepOf = [];
  const steps = [];
  let start = 0;
  report.steps.forEach((step, i) => {
    const trajectory = step.trajectory;
    const rows = trajectory ? trajectory.q : [step.q_start, step.q_end];
    const stamps = trajectory ? trajectory.times : [0, step.time];
    rows.forEach((row, k) => { q.push(row); times.push(start + stamps[k]); stepOf.push(i); });
    const end = start + Math.max(step.time, stamps[stamps.length - 1] ?? 0);
    steps.push({ name: step.name, start, end, reached: step.reached, reason: step.reason });
    start = end;
  });
  return { q, times, stepOf, steps, duration: start };
}

/** Timeline rows: one per (chain label, weighted axis), with a segment per step. */
export function rowsOf(report, frames, axisOrder, units) {
  const rows = new Map();
  report.steps.forEach((step, i) => {
    const trajectory = step.trajectory;
    if (!trajectory) return;
    const offset = frames.steps[i].start;
    for (const chain of step.chains) {
      const recorded = trajectory.chains.find((c) => c.label === chain.label);
      if (!recorded) continue;
      const order = axisOrder(chain.linkage);
      for (const axis of chain.axes) {
        const index = order.indexOf(axis.axis);
        if (index < 0) continue;
        const key = `${chain.label} · ${axis.axis}`;
        if (!rows.has(key)) rows.set(key, { label: key, unit: units(axis.axis), segments: [] });
        rows.get(key).segments.push({
          times: trajectory.times.map((t) => t + offset),
          values: recorded.values.map((v) => v[index]),
          range: axis.range,
        });
      }
    }
  });
  return [...rows.values()];
}

/** Monitoring events and (when reported) penetrations on the run's clock. */
export function eventsOf(report, frames) {
  return report.steps.flatMap((step, i) => [
    ...(step.events ?? []).map((e) => ({ ...e, time: frames.steps[i].start + (e.time ?? 0), step: step.name })),
    ...(Array.isArray(step.penetrations) ? step.penetrations : []).map((p) => ({
      kind: "violation", time: frames.steps[i].start + (p.time ?? 0), step: step.name,
      message: `penetration ${[].concat(p.pair ?? []).join(" in ")} by ${num(p.depth)} m`,
    })),
  ]);
}

/** Distances and penetrations per step, when the execution report has them (issue 9's
 *  `min_distances: [{pair, kind, distance, safety_distance}]`, `penetrations: [{pair, depth,
 *  time}]`); a report without them gives "". Unknown shapes are shown as they come. */
export function measuresHtml(report) {
  const pair = (item) => esc([].concat(item.pair ?? item.bodies ?? "?").join(" – "));
  const lines = [];
  for (const step of report.steps) {
    const distances = Array.isArray(step.min_distances) ? step.min_distances : [];
    const penetrations = Array.isArray(step.penetrations) ? step.penetrations : [];
    if (!("min_distances" in step) && !("penetrations" in step)) continue;
    const closest = [...distances].filter((d) => typeof d.distance === "number")
      .sort((a, b) => a.distance - b.distance).slice(0, 3)
      .map((d) => `${pair(d)} ${num(d.distance)} m`).join(", ");
    const inside = penetrations.map((p) => `<span class="bad">${pair(p)} by ${num(p.depth)} m at ${num(p.time)} s</span>`).join(", ");
    lines.push(`<div data-measures="${esc(step.name)}"><b>${esc(step.name)}</b> · closest: ${closest || "none checked"}
      · penetrations: ${inside || "none"}</div>`);
  }
  return lines.join("");
}

export class Replay {
  constructor({ scene, timeline, play, scrub, clock: clockBox, speed, stepsBox, state }) {
    Object.assign(this, { scene, timeline, playButton: play, scrub, clockBox, speed, stepsBox, state });
    this.frames = null;
    this.poses = null;
    this.index = 0;
    this.time = 0;
    this.playing = false;
    play.addEventListener("click", () => (this.playing ? this.pause() : this.play()));
    scrub.addEventListener("input", () => { this.pause(); this.seekFrame(+scrub.value); });
    stepsBox.addEventListener("click", (e) => {
      const box = e.target.closest("[data-index]");
      if (box && this.frames) { this.pause(); this.seek(this.frames.steps[+box.dataset.index].start); }
    });
  }

  load(frames, poses) {
    this.pause();
    this.frames = frames;
    this.poses = poses;
    this.scrub.max = String(frames.times.length - 1);
    this.scrub.disabled = false;
    this.playButton.disabled = false;
    this.stepsBox.innerHTML = frames.steps.map((s, i) => `<span class="run-step" data-index="${i}"
      data-step="${esc(s.name)}" data-reached="${s.reached}"><span class="${s.reached ? "ok" : "bad"}">${s.reached ? "✓" : "✗"}</span>
      ${esc(s.name)} <span class="note">${s.reached ? clock(s.end - s.start) : esc(s.reason ?? "not reached")}</span></span>`).join("");
    this.seekFrame(0);
  }

  play() {
    if (!this.frames) return;
    if (this.index >= this.frames.times.length - 1) this.seekFrame(0);
    this.playing = true;
    this.playButton.textContent = "❚❚ Pause";
    this.state.dataset.state = "playing";
    let last = performance.now();
    const tick = (now) => {
      if (!this.playing) return;
      this.time += ((now - last) / 1000) * Number(this.speed.value);
      last = now;
      const times = this.frames.times;
      let index = this.index;
      while (index < times.length - 1 && times[index + 1] <= this.time) index++;
      if (this.time >= this.frames.duration || index >= times.length - 1) {
        this.show(times.length - 1, this.frames.duration);
        this.pause("ended");
        return;
      }
      this.show(index, this.time);
      requestAnimationFrame(tick);
    };
    requestAnimationFrame(tick);
  }

  pause(state = "paused") {
    this.playing = false;
    this.playButton.textContent = "▶ Play";
    if (this.frames) this.state.dataset.state = state;
  }

  seek(time) {
    const times = this.frames.times;
    let index = 0;
    while (index < times.length - 1 && times[index + 1] <= time) index++;
    this.show(index, time);
  }

  seekFrame(index) {
    this.show(index, this.frames.times[index]);
  }

  show(index, time) {
    this.index = index;
    this.time = time;
    this.scene.setPoses(this.poses[index]);
    this.timeline.setTime(time);
    this.scrub.value = String(index);
    const frames = this.frames;
    const step = frames.steps[frames.stepOf[index]];
    this.clockBox.textContent = `${clock(time)} / ${clock(frames.duration)} · frame ${index + 1}/${frames.times.length} · ${step.name}`;
    this.state.dataset.frame = String(index);
    this.state.dataset.frames = String(frames.times.length);
    for (const box of this.stepsBox.children) {
      box.classList.toggle("current", +box.dataset.index === frames.stepOf[index]);
    }
  }
}

/** Rows per /v1/scene/poses request: with values rounded to 1e-6 rad a request stays far
 *  below the service's body limit (256 KiB by default) however long the trajectory is. */
const POSE_ROWS_PER_REQUEST = 250;

/** Execute `request` and fetch the link poses of every recorded frame (in chunks). */
export async function executeAndPose(request) {
  const answer = await postJson("/v1/execute", request);
  const frames = framesOf(answer.report);
  const rounded = frames.q.map((row) => row.map((v) => Math.round(v * 1e6) / 1e6));
  let view = null;
  for (let start = 0; start < rounded.length; start += POSE_ROWS_PER_REQUEST) {
    const part = await postJson("/v1/scene/poses", {
      q: rounded.slice(start, start + POSE_ROWS_PER_REQUEST),
      ...(request.scene ? { scene: request.scene } : {}),
    });
    if (view === null) view = part;
    else view.poses.push(...part.poses);
  }
  return { answer, frames, view };
}
