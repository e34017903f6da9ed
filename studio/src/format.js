// Number and range formatting shared by the tables, the tooltips and the timeline.

export const esc = (value) => String(value).replace(/[&<>"']/g, (c) => (
  { "&": "&amp;", "<": "&lt;", ">": "&gt;", '"': "&quot;", "'": "&#39;" }[c]));

/** A number with at most 4 decimals, a real minus sign, no trailing zeros. */
export function num(value) {
  if (value === null || value === undefined) return "–";
  const text = Number(value).toFixed(4).replace(/\.?0+$/, "");
  return (text === "-0" ? "0" : text).replace("-", "−");
}

/** A wire range [lo, hi] (null = unbounded) as text. */
export function range(pair, unit = "") {
  const [lo, hi] = pair ?? [null, null];
  const u = unit ? ` ${unit}` : "";
  if (lo === null && hi === null) return "free";
  if (lo === null) return `≤ ${num(hi)}${u}`;
  if (hi === null) return `≥ ${num(lo)}${u}`;
  if (lo === hi) return `= ${num(lo)}${u}`;
  return `[${num(lo)}, ${num(hi)}]${u}`;
}

export const isFree = (pair) => !pair || (pair[0] === null && pair[1] === null);

export function clock(seconds) {
  return `${seconds.toFixed(2)} s`;
}
