// The shared `prefiltered` vectors (tests/vectors/env_prefiltered.json, made by the Python core)
// against static/js/env/prefiltered.js: M and the directional table; and the build time per
// stroke for a 64² and a 256² NDF, printed (not asserted).
import { test } from "node:test";
import assert from "node:assert/strict";
import { readFileSync } from "node:fs";
import { directionalTable, prefilteredMap } from "../../static/js/env/prefiltered.js";
import { normalizeNdf } from "../../static/js/ndf/normalize.js";
import { beckmann } from "../../static/js/ndf/presets.js";

const vectors = JSON.parse(readFileSync(new URL("../vectors/env_prefiltered.json", import.meta.url)));
const assertClose = (got, expected, what) => {
  assert.equal(got.length, expected.length, `${what}: length`);
  const scale = Math.max(...expected.map(Math.abs));
  for (let i = 0; i < got.length; i++) {
    assert.ok(Math.abs(got[i] - expected[i]) <= vectors.relative_tolerance * scale, `${what}[${i}] ${got[i]} vs ${expected[i]}`);
  }
};
const ndfOf = (c) => ({ width: c.ndf.width, height: c.ndf.height, data: Float64Array.from(c.ndf.data) });
const smooth = { ...vectors.smooth, data: Float64Array.from(vectors.smooth.data) };

test("the vector file has maps and tables", () => assert.ok(vectors.maps.length >= 2 && vectors.tables.length >= 6));

for (const c of vectors.maps) {
  test(`prefiltered map: ${c.name}`, () => {
    const map = prefilteredMap(smooth, ndfOf(c), c.tangent_axis);
    assert.deepEqual([map.width, map.height], [c.width, c.height]);
    assertClose(map.data, c.expected, "M");
  });
}

for (const c of vectors.tables) {
  test(`directional table: ${c.name}`, () => assertClose(directionalTable(ndfOf(c), c.terms, c.anisotropic), c.expected, "D"));
}

test("build time per stroke, studio-sized smooth map (printed)", () => {
  const width = 512, height = 256;
  const map = { width, height, data: new Float64Array(width * height * 3).map((_, i) => 0.5 + 0.4 * Math.sin(i * 0.001)) };
  for (const size of [64, 256]) {
    const ndf = { width: size, height: size, data: normalizeNdf(beckmann(size, 0.2), size, size).data };
    let began = performance.now();
    prefilteredMap(map, ndf);
    const mapMs = performance.now() - began;
    began = performance.now();
    directionalTable(ndf, { shadowing: true, specularConvention: "seed", masking: null, dropS: false }, false);
    const tableMs = performance.now() - began;
    console.log(`prefiltered build, ${size}² Beckmann 0.2: M ${mapMs.toFixed(0)} ms, table ${tableMs.toFixed(0)} ms`);
  }
});
