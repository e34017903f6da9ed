// The service's token-free endpoints, same origin. Errors are RFC 9457 problem documents.

export class Problem extends Error {
  constructor(status, body) {
    super(body && body.detail ? body.detail : `HTTP ${status}`);
    this.status = status;
    this.body = body || {};
  }
}

async function answer(response) {
  const text = await response.text();
  let body = null;
  try { body = text ? JSON.parse(text) : null; } catch { body = { detail: text }; }
  if (!response.ok) throw new Problem(response.status, body);
  return body;
}

export async function getJson(path) {
  return answer(await fetch(path, { headers: { Accept: "application/json" } }));
}

export async function postJson(path, body) {
  return answer(await fetch(path, {
    method: "POST",
    headers: { "Content-Type": "application/json", Accept: "application/json" },
    body: JSON.stringify(body),
  }));
}

/** The controller modes `/v1/execute` accepts (from the OpenAPI document), or [] when the
 *  request has no such option on this server. */
export async function controllerModes() {
  const document = await getJson("/openapi.json");
  const options = document?.components?.schemas?.ExecuteOptionsIn?.properties ?? {};
  const mode = options.mode ?? options.controller;
  if (!mode) return { field: null, values: [] };
  const field = options.mode ? "mode" : "controller";
  const resolve = (schema) => {
    const ref = schema?.$ref?.match(/^#\/components\/schemas\/(.+)$/);
    return ref ? document.components.schemas[ref[1]] ?? {} : schema ?? {};
  };
  const variants = [mode, ...(mode.anyOf ?? []), ...(mode.oneOf ?? []), ...(mode.allOf ?? [])].map(resolve);
  const values = variants.flatMap((v) => v.enum ?? (v.const !== undefined ? [v.const] : []));
  return { field, values: [...new Set(values)], default: mode.default ?? null };
}
