// Beside the replay: every weighted axis of every chain over time inside its allowed band
// (the `symbolink run --plot` figure, live), step boundaries, monitoring events and a cursor
// synced to the replay. Clicking or dragging seeks.

import { num } from "./format.js";

const LEFT = 128; // px for the row labels
const TOP = 22; // px for the step names
const ROW = 25; // px per axis row
const GAP = 4;

export class Timeline {
  constructor(canvas, tooltip, onSeek) {
    this.canvas = canvas;
    this.tooltip = tooltip;
    this.onSeek = onSeek;
    this.run = null;
    this.time = 0;
    let dragging = false;
    canvas.addEventListener("pointerdown", (e) => { dragging = true; this.seekAt(e); });
    window.addEventListener("pointerup", () => { dragging = false; });
    canvas.addEventListener("pointermove", (e) => { if (dragging) this.seekAt(e); this.hover(e); });
    canvas.addEventListener("pointerleave", () => { this.tooltip.hidden = true; });
    new ResizeObserver(() => this.draw()).observe(canvas);
  }

  /** `run`: { duration, steps: [{name, start, end, reached}], rows: [{label, unit, segments:
   *  [{times, values, range}]}], events: [{time, kind, message}] } (see watch.js). */
  setRun(run) {
    this.run = run;
    this.time = 0;
    this.draw();
  }

  setTime(time) {
    this.time = time;
    this.draw();
  }

  x(time, width) {
    return LEFT + (time / Math.max(this.run.duration, 1e-9)) * (width - LEFT - 8);
  }

  seekAt(event) {
    if (!this.run) return;
    const rect = this.canvas.getBoundingClientRect();
    const fraction = (event.clientX - rect.left - LEFT) / (rect.width - LEFT - 8);
    this.onSeek(Math.min(Math.max(fraction, 0), 1) * this.run.duration);
  }

  hover(event) {
    if (!this.run) return;
    const rect = this.canvas.getBoundingClientRect();
    const px = event.clientX - rect.left;
    const near = this.run.events.find((e) => Math.abs(this.x(e.time, rect.width) - px) < 5
      && event.clientY - rect.top < TOP + 4);
    if (!near) { this.tooltip.hidden = true; return; }
    this.tooltip.textContent = `${near.kind} at ${num(near.time)} s: ${near.message}`;
    this.tooltip.hidden = false;
    this.tooltip.style.left = `${event.clientX + 12}px`;
    this.tooltip.style.top = `${event.clientY + 12}px`;
  }

  draw() {
    const canvas = this.canvas;
    const rows = this.run ? this.run.rows : [];
    const height = TOP + Math.max(rows.length, 1) * (ROW + GAP) + 14;
    const width = canvas.clientWidth || 600;
    const ratio = window.devicePixelRatio || 1;
    canvas.style.height = `${height}px`;
    canvas.width = Math.round(width * ratio);
    canvas.height = Math.round(height * ratio);
    const ctx = canvas.getContext("2d");
    ctx.setTransform(ratio, 0, 0, ratio, 0, 0);
    ctx.clearRect(0, 0, width, height);
    ctx.font = "11px system-ui, 'DejaVu Sans', sans-serif";
    if (!this.run) {
      ctx.fillStyle = "#6b7280";
      ctx.fillText("Execute the plan to see every weighted axis over time in its allowed band.", LEFT, TOP + 14);
      return;
    }
    rows.forEach((row, i) => this.drawRow(ctx, row, TOP + i * (ROW + GAP), width));
    this.drawSteps(ctx, width, height);
    const cursor = this.x(this.time, width);
    ctx.strokeStyle = "#111827";
    ctx.lineWidth = 1.5;
    ctx.beginPath(); ctx.moveTo(cursor, TOP - 4); ctx.lineTo(cursor, height - 12); ctx.stroke();
    ctx.fillStyle = "#6b7280";
    ctx.textAlign = "right";
    ctx.fillText(`${num(this.run.duration)} s`, width - 8, height - 2);
    ctx.textAlign = "center";
    ctx.fillText("blue band: allowed range · line orange where outside it (a step ends within the controller's tolerance)", (LEFT + width) / 2, height - 2);
    ctx.textAlign = "left";
    ctx.fillText("0 s", LEFT, height - 2);
  }

  drawSteps(ctx, width, height) {
    for (const step of this.run.steps) {
      const x0 = this.x(step.start, width);
      const x1 = this.x(step.end, width);
      ctx.strokeStyle = "#9ca3af";
      ctx.setLineDash([3, 3]);
      ctx.beginPath(); ctx.moveTo(x0, TOP - 8); ctx.lineTo(x0, height - 12); ctx.stroke();
      ctx.setLineDash([]);
      ctx.fillStyle = step.reached ? "#15803d" : "#b91c1c";
      ctx.fillText(`${step.reached ? "✓" : "✗"} ${step.name}`, x0 + 4, TOP - 8, Math.max(x1 - x0 - 6, 10));
    }
    for (const event of this.run.events) {
      const x = this.x(event.time, width);
      ctx.fillStyle = event.kind === "violation" ? "#b91c1c" : "#b45309";
      ctx.beginPath(); ctx.moveTo(x - 4, TOP - 4); ctx.lineTo(x + 4, TOP - 4); ctx.lineTo(x, TOP + 2); ctx.fill();
    }
  }

  drawRow(ctx, row, top, width) {
    let lo = Infinity;
    let hi = -Infinity;
    for (const s of row.segments) {
      for (const v of s.values) if (v !== null) { lo = Math.min(lo, v); hi = Math.max(hi, v); }
      for (const b of s.range) if (b !== null) { lo = Math.min(lo, b); hi = Math.max(hi, b); }
    }
    if (!Number.isFinite(lo)) { lo = -1; hi = 1; }
    const pad = Math.max((hi - lo) * 0.12, 1e-3);
    lo -= pad; hi += pad;
    const y = (v) => top + ROW - ((v - lo) / (hi - lo)) * ROW;
    ctx.fillStyle = "#f8fafc";
    ctx.fillRect(LEFT, top, width - LEFT - 8, ROW);
    ctx.fillStyle = "#1f2937";
    ctx.fillText(row.label, 4, top + 10, LEFT - 8);
    ctx.fillStyle = "#6b7280";
    ctx.fillText(`[${row.unit}] ${num(lo)} … ${num(hi)}`, 4, top + 22, LEFT - 8);
    for (const s of row.segments) {
      const x0 = this.x(s.times[0], width);
      const x1 = this.x(s.times[s.times.length - 1], width);
      const bandTop = s.range[1] === null ? top : Math.max(top, y(s.range[1]));
      const bandBottom = s.range[0] === null ? top + ROW : Math.min(top + ROW, y(s.range[0]));
      ctx.fillStyle = "rgba(37, 99, 235, 0.16)";
      const thin = bandBottom - bandTop < 3; // an "=" range: draw it 3 px tall
      ctx.fillRect(x0, thin ? (bandTop + bandBottom) / 2 - 1.5 : bandTop, Math.max(x1 - x0, 1),
        thin ? 3 : bandBottom - bandTop);
      ctx.lineWidth = 1.6;
      for (let k = 1; k < s.times.length; k++) {
        const a = s.values[k - 1];
        const b = s.values[k];
        if (a === null || b === null) continue;
        const inside = (s.range[0] === null || b >= s.range[0] - 1e-9) && (s.range[1] === null || b <= s.range[1] + 1e-9);
        ctx.strokeStyle = inside ? "#1e3a8a" : "#ea580c";
        ctx.beginPath();
        ctx.moveTo(this.x(s.times[k - 1], width), y(a));
        ctx.lineTo(this.x(s.times[k], width), y(b));
        ctx.stroke();
      }
    }
  }
}
