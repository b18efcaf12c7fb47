// The shared environment prefilter vectors (tests/vectors/env_prefilter.json, made by the
// Python core) against static/js/env/prefilter.js: split, mip chain, irradiance map.
import { test } from "node:test";
import assert from "node:assert/strict";
import { readFileSync } from "node:fs";
import { irradianceMap, mipChain, splitEnvironment } from "../../static/js/env/prefilter.js";

const vectors = JSON.parse(readFileSync(new URL("../vectors/env_prefilter.json", import.meta.url)));
const assertClose = (got, expected, what) => {
  assert.equal(got.length, expected.length, `${what}: length`);
  const scale = Math.max(1e-300, ...expected.map(Math.abs));
  for (let i = 0; i < got.length; i++) {
    assert.ok(Math.abs(got[i] - expected[i]) <= vectors.relative_tolerance * scale, `${what}[${i}] ${got[i]} vs ${expected[i]}`);
  }
};

test("the vector file has cases", () => assert.ok(vectors.cases.length >= 3));

for (const c of vectors.cases) {
  test(`env prefilter vector: ${c.name}`, () => {
    const data = Float64Array.from(c.data);
    const split = splitEnvironment(data, c.width, c.height);
    assertClose(split.smooth, c.expected.smooth, "smooth");
    assertClose(split.directions, c.expected.directions, "directions");
    assertClose(split.power, c.expected.power, "power");
    const levels = mipChain(data, c.width, c.height);
    assert.deepEqual(levels.map((l) => [l.width, l.height]), c.expected.mips.map((m) => [m.width, m.height]));
    levels.forEach((level, k) => assertClose(level.data, c.expected.mips[k].data, `mip ${k}`));
    assertClose(irradianceMap(split.smooth, c.width, c.height), c.expected.irradiance, "irradiance");
  });
}
