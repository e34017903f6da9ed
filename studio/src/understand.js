// "Understand": per step and chain, the six axes with range, weight and source instructions;
// hovering a bound shows the ontology rule and the sizes that produced it; ignored
// instructions and conflicts are highlighted with their reasons.

import { esc, isFree, num, range } from "./format.js";

export class Understand {
  constructor({ steps, ignored, tooltip, knowledge, goTo }) {
    this.stepsBox = steps;
    this.ignoredBox = ignored;
    this.tooltip = tooltip;
    this.knowledge = knowledge; // { actions: Map, objects: Map, axes: Map }
    this.goTo = goTo;
    this.translation = null;
    steps.addEventListener("mousemove", (e) => this.hover(e));
    steps.addEventListener("mouseleave", () => { tooltip.hidden = true; });
    steps.addEventListener("click", (e) => this.jump(e));
    ignored.addEventListener("click", (e) => this.jump(e));
  }

  clear(message = "") {
    this.translation = null;
    this.ignoredBox.innerHTML = "";
    this.stepsBox.innerHTML = message ? `<p class="hint">${esc(message)}</p>` : "";
  }

  show(translation) {
    this.translation = translation;
    this.ignoredBox.innerHTML = this.ignoredHtml(translation.ignored);
    this.stepsBox.innerHTML = translation.steps.map((s, i) => this.stepHtml(s, i)).join("");
  }

  ignoredHtml(ignored) {
    if (!ignored.length) return "";
    const items = ignored.map((item) => {
      const where = item.line ? `line ${item.line}${item.column ? `, column ${item.column}` : ""}` : "";
      return `<li data-line="${item.line ?? ""}" data-column="${item.column ?? ""}">
        <b>ignored</b> <code>${esc(item.text)}</code>${item.step ? ` in step <b>${esc(item.step)}</b>` : ""}
        ${where ? `(${where})` : ""}<br><span class="reason">${esc(shorten(item.reason))}</span></li>`;
    }).join("");
    return `<div class="ignored" id="ignored-list"><ul style="margin:0;padding-left:16px">${items}</ul></div>`;
  }

  stepHtml(step, index) {
    const badge = step.compatible
      ? `<span class="badge ok">compatible</span>`
      : `<span class="badge bad">conflict</span>`;
    const conflicts = step.conflicts.length
      ? `<div class="conflicts"><ul style="margin:0;padding-left:16px">${step.conflicts
        .map((c) => `<li><b>${esc(c.axis)}</b> (${esc(c.kind)}): ${esc(c.message)}</li>`).join("")}</ul></div>`
      : "";
    const chains = step.chains.map((c, j) => this.chainHtml(step, c, index, j)).join("");
    return `<div class="step" data-step="${esc(step.name)}"><h3>${index + 1}. ${esc(step.name)} ${badge}
      <span class="note">${step.chains.length} chain${step.chains.length === 1 ? "" : "s"}</span></h3>${conflicts}${chains}</div>`;
  }

  chainHtml(step, chain, stepIndex, chainIndex) {
    const conflictAxes = new Set(step.conflicts.map((c) => c.axis));
    const hasForce = chain.forces.some((f) => !isFree(f));
    const rows = chain.axes.map((axis, i) => {
      const weighted = chain.weights[i] === 1;
      const unit = this.knowledge.axes.get(axis)?.unit ?? "";
      const sources = chain.sources.filter((s) => this.rulesOn(s, axis).length);
      const chips = sources.map((s) => `<span class="src" data-line="${s.line ?? ""}">${esc(s.name ?? s.action)}</span>`).join("");
      const [lo, hi] = chain.positions[i];
      const cls = [weighted ? "weighted" : "free", conflictAxes.has(axis) && weighted ? "conflict" : ""].join(" ");
      return `<tr class="${cls}" data-step="${stepIndex}" data-chain="${chainIndex}" data-axis="${esc(axis)}"
        data-tool="${esc(chain.tool)}" data-object="${esc(chain.object)}" data-lo="${lo ?? ""}" data-hi="${hi ?? ""}">
        <td>${esc(axis)}</td><td class="num">${range(chain.positions[i], weighted ? unit : "")}</td>
        ${hasForce ? `<td class="num">${range(chain.forces[i])}</td>` : ""}
        <td class="num">${chain.weights[i]}</td><td>${chips}</td></tr>`;
    }).join("");
    const priority = chain.priority ? ` · priority ${chain.priority}` : "";
    return `<div class="chain"><h4>${esc(chain.tool)} → ${esc(chain.object)}
      <span class="link">· ${esc(chain.linkage)} linkage${priority}</span></h4>
      <table class="axes"><thead><tr><th>axis</th><th>position range</th>${hasForce ? "<th>force range</th>" : ""}
      <th>weight</th><th>from</th></tr></thead><tbody>${rows}</tbody></table></div>`;
  }

  /** The rules of `source` that act on `axis` (directly or through a counterpart axis). */
  rulesOn(source, axis) {
    return (source.rules ?? []).filter((r) => r.axis === axis
      || (this.knowledge.axes.get(r.axis)?.counterparts ?? []).includes(axis));
  }

  hover(event) {
    const row = event.target.closest("tr.weighted");
    if (!row || !this.translation) { this.tooltip.hidden = true; return; }
    const chain = this.translation.steps[+row.dataset.step].chains[+row.dataset.chain];
    this.tooltip.innerHTML = this.explain(chain, row.dataset.axis);
    this.tooltip.hidden = false;
    const x = Math.min(event.clientX + 14, window.innerWidth - this.tooltip.offsetWidth - 8);
    const y = Math.min(event.clientY + 14, window.innerHeight - this.tooltip.offsetHeight - 8);
    this.tooltip.style.left = `${x}px`;
    this.tooltip.style.top = `${y}px`;
  }

  /** Why `axis` of `chain` has its bound: each source's rule, the ontology's rule, the sizes. */
  explain(chain, axis) {
    const i = chain.axes.indexOf(axis);
    const info = this.knowledge.axes.get(axis);
    const unit = info?.unit ?? "";
    const parts = [`<div><b>${esc(chain.tool)} → ${esc(chain.object)}</b>, axis <b>${esc(axis)}</b>:
      <code>${esc(range(chain.positions[i], unit))}</code></div>`];
    for (const source of chain.sources) {
      for (const rule of this.rulesOn(source, axis)) parts.push(this.explainRule(source, rule, chain, info));
    }
    return parts.join("");
  }

  explainRule(source, rule, chain, info) {
    const who = `${source.name ? `${source.name} = ` : ""}(${source.action}, ${source.tool}, ${source.object})`;
    const lines = [`<div style="margin-top:6px"><span class="k">from</span> <code>${esc(who)}</code>
      <span class="k">${esc(source.mode)}${source.line ? `, line ${source.line}` : ""}</span></div>`];
    const rel = rule.relation;
    lines.push(`<div><span class="k">rule</span> <code>${esc(rule.axis)} ${esc(rel)} ${num(rule.offset)}</code>
      <span class="k">tolerance</span> <code>${num(rule.tolerance)}</code>${rule.kind ? ` <span class="k">(${esc(rule.kind)})</span>` : ""}</div>`);
    const action = this.knowledge.actions.get(source.action);
    const template = action?.rules.find((r) => r.axis === rule.axis && r.relation === rel);
    if (template) {
      const completed = template.completed_from ? `, completed from ${esc(template.completed_from)}` : "";
      lines.push(`<div><span class="k">ontology</span> action <code>${esc(action.name)}</code> (${esc(action.kind)}):
        <code>${esc(template.axis)} ${esc(template.relation)} ${esc(template.offset)}</code>${completed}</div>`);
    }
    const extent = this.knowledge.axes.get(rule.axis)?.extent ?? info?.extent;
    if (extent && (rel === "<" || rel === ">") && rule.kind !== "force") {
      const e1 = this.knowledge.objects.get(chain.tool)?.sizes?.[extent] ?? 0;
      const e2 = this.knowledge.objects.get(chain.object)?.sizes?.[extent] ?? 0;
      const sign = rel === "<" ? "≤ −(" : "≥ (";
      const tol = rel === "<" ? " + tol" : " − tol";
      lines.push(`<div><span class="k">sizes</span> ${esc(chain.tool)}.${esc(extent)} = <code>${num(e1)} m</code>,
        ${esc(chain.object)}.${esc(extent)} = <code>${num(e2)} m</code></div>
        <div><span class="k">bound</span> <code>value ${sign}offset + ${esc(extent)}₁/2 + ${esc(extent)}₂/2)${tol}</code>
        <span class="k">(the objects' extents do not overlap)</span></div>`);
    } else if (rel === "=") {
      lines.push(`<div><span class="k">bound</span> <code>offset ± tolerance</code> <span class="k">(frames' centres)</span></div>`);
    }
    return lines.join("");
  }

  jump(event) {
    const target = event.target.closest("[data-line]");
    if (target && target.dataset.line) this.goTo(+target.dataset.line, +(target.dataset.column || 1));
  }
}

function shorten(reason) {
  return reason.length > 220 ? `${reason.slice(0, 217)}…` : reason;
}
