// The shared NDF importance-sampling vectors (tests/vectors/env_sampling.json, made by the
// Python core) against the browser's port in static/js/env/sampling.js, to 1e-12 relative.
import { test } from "node:test";
import assert from "node:assert/strict";
import { readFileSync } from "node:fs";
import { buildTables, drawSamples, hammersley } from "../../static/js/env/sampling.js";

const vectors = JSON.parse(readFileSync(new URL("../vectors/env_sampling.json", import.meta.url)));
const assertClose = (got, expected, what) => {
  assert.equal(got.length, expected.length, `${what}: length`);
  for (let i = 0; i < got.length; i++) {
    const scale = Math.max(Math.abs(got[i]), Math.abs(expected[i]), 1e-300);
    assert.ok(Math.abs(got[i] - expected[i]) <= vectors.relative_tolerance * scale, `${what}[${i}] ${got[i]} vs ${expected[i]}`);
  }
};

test("the vector file has cases and the Hammersley points", () => {
  assert.ok(vectors.cases.length >= 4);
  assertClose(hammersley(16), vectors.hammersley_16, "hammersley");
});

for (const c of vectors.cases) {
  test(`env sampling vector: ${c.name}`, () => {
    const tables = buildTables(Float64Array.from(c.data), c.width, c.height);
    assertClose([tables.total], [c.expected.total], "total");
    assertClose(tables.rowCdf, c.expected.row_cdf, "row cdf");
    assertClose(tables.columnCdf, c.expected.column_cdf, "column cdf");
    for (const [count, samples] of Object.entries(c.expected.samples)) {
      assertClose(drawSamples(tables, Number(count)), samples, `samples ${count}`);
    }
  });
}
