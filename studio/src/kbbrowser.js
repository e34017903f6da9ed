// The knowledge base, browsable: actions with their rules and phrases, phrases, objects with
// their sizes, axes — all from /v1/kb/*.

import { esc, num } from "./format.js";

const VIEWS = {
  actions: {
    head: ["action", "kind", "rules", "phrases"],
    row: (a) => [a.name, a.kind,
      a.rules.map((r) => `${r.axis} ${r.relation} ${r.offset} ± ${num(r.tolerance)}`).join("; "),
      a.phrases.map((p) => `${p.phrase} (${p.mode})`).join(", ")],
  },
  synonyms: { head: ["phrase", "action", "mode"], row: (s) => [s.phrase, s.action, s.mode] },
  objects: {
    head: ["object", "linkage", "sizes [m]", "parts / part of", "classes"],
    row: (o) => [o.name, o.linkage,
      Object.entries(o.sizes).map(([k, v]) => `${k} ${num(v)}`).join(", "),
      [Object.keys(o.parts ?? {}).join(", "), o.part_of ? `part of ${o.part_of}` : ""].filter(Boolean).join("; "),
      (o.classes ?? []).join(", ")],
  },
  axes: {
    head: ["axis", "index", "unit", "linkages", "extent", "counterparts"],
    row: (a) => [a.name, a.index, a.unit, a.linkages.join(", "), a.extent ?? "–", a.counterparts.join(", ")],
  },
};

export class KnowledgeBrowser {
  constructor({ buttons, filter, table, lists }) {
    this.lists = lists; // { actions: [...], synonyms: [...], objects: [...], axes: [...] }
    this.view = "actions";
    this.filter = filter;
    this.table = table;
    for (const button of buttons) {
      button.addEventListener("click", () => {
        for (const b of buttons) b.classList.toggle("active", b === button);
        this.view = button.dataset.kb;
        this.render();
      });
    }
    filter.addEventListener("input", () => this.render());
  }

  render() {
    const view = VIEWS[this.view];
    const needle = this.filter.value.trim().toLowerCase();
    const rows = (this.lists[this.view] ?? []).map(view.row)
      .filter((cells) => !needle || cells.join(" ").toLowerCase().includes(needle));
    this.table.innerHTML = `<table><thead><tr>${view.head.map((h) => `<th>${esc(h)}</th>`).join("")}</tr></thead>
      <tbody>${rows.map((cells) => `<tr>${cells.map((c) => `<td>${esc(c)}</td>`).join("")}</tr>`).join("")}</tbody></table>
      <p class="note">${rows.length} of ${(this.lists[this.view] ?? []).length}</p>`;
  }
}
