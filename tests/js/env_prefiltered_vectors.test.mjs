// The shared `prefiltered` vectors (tests/vectors/env_prefiltered.json, made by the Python core)
// against static/js/env/prefiltered.js: M's lobe table and texel tangents (the GPU draws M from them)
// and the directional table; and the CPU build time per stroke for a 64² and a 256² NDF, printed (not asserted).
import { test } from "node:test";
import assert from "node:assert/strict";
import { readFileSync } from "node:fs";
import { directionalTable, mapLobes, texelTangents } from "../../static/js/env/prefiltered.js";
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

test("the vector file has maps and tables", () => assert.ok(vectors.maps.length >= 2 && vectors.tables.length >= 6));

for (const c of vectors.maps) {
  test(`M's lobe table and texel tangents: ${c.name}`, () => {
    const { width, lobes } = mapLobes(ndfOf(c));
    assert.equal(width, c.width);
    assertClose(lobes, c.lobes, "lobes");
    assertClose(texelTangents(width, c.tangent_axis), c.tangents, "tangents");
  });
}

for (const c of vectors.tables) {
  test(`directional table: ${c.name}`, () => assertClose(directionalTable(ndfOf(c), c.terms, c.anisotropic), c.expected, "D"));
}

test("CPU build time per stroke (printed)", () => {
  for (const size of [64, 256]) {
    const ndf = { width: size, height: size, data: normalizeNdf(beckmann(size, 0.2), size, size).data };
    let began = performance.now();
    const { width } = mapLobes(ndf);
    texelTangents(width, [1, 0, 0]);
    const mapMs = performance.now() - began;
    began = performance.now();
    directionalTable(ndf, { shadowing: true, specularConvention: "seed", masking: null, dropS: false }, false);
    const tableMs = performance.now() - began;
    console.log(`prefiltered build, ${size}² Beckmann 0.2: M's lobes and tangents ${mapMs.toFixed(0)} ms, table ${tableMs.toFixed(0)} ms`);
  }
});
