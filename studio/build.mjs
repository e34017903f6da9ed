// Builds the studio page into ../service/studio_static/ (shipped in the wheel):
// index.html and studio.css copied, src/main.js bundled with three.js into studio.js.
// The bundled example plans (../examples/*.plan, src/examples/*.txt) and scenes
// (../controller/scenes/*.json) are inlined.
import { build } from "esbuild";
import { copyFileSync, mkdirSync, readdirSync, readFileSync, rmSync } from "node:fs";
import { basename, dirname, join } from "node:path";
import { fileURLToPath } from "node:url";

const here = dirname(fileURLToPath(import.meta.url));
const out = join(here, "..", "service", "studio_static");

function filesOf(folders, suffixes) {
  const found = [];
  for (const folder of folders) {
    for (const file of readdirSync(folder).sort()) {
      if (!suffixes.some((s) => file.endsWith(s))) continue;
      found.push({ name: basename(file), text: readFileSync(join(folder, file), "utf8") });
    }
  }
  return found;
}

function examples() {
  return {
    plans: filesOf([join(here, "..", "examples"), join(here, "src", "examples")], [".plan", ".txt"]),
    scenes: filesOf([join(here, "..", "controller", "scenes")], [".json"]),
  };
}

const examplesPlugin = {
  name: "examples",
  setup(b) {
    b.onResolve({ filter: /^studio:examples$/ }, () => ({ path: "examples", namespace: "examples" }));
    b.onLoad({ filter: /.*/, namespace: "examples" }, () => ({
      contents: `export default ${JSON.stringify(examples())};`,
      loader: "js",
    }));
  },
};

const started = Date.now();
rmSync(out, { recursive: true, force: true });
mkdirSync(out, { recursive: true });
await build({
  entryPoints: [join(here, "src", "main.js")],
  bundle: true,
  minify: true,
  format: "esm",
  target: "es2022",
  outfile: join(out, "studio.js"),
  plugins: [examplesPlugin],
  legalComments: "linked",
  logLevel: "warning",
});
copyFileSync(join(here, "index.html"), join(out, "index.html"));
copyFileSync(join(here, "studio.css"), join(out, "studio.css"));
console.log(`studio built into ${out} in ${Date.now() - started} ms`);
