// The shared albedo vectors (tests/vectors/albedo.json, made by the Python core) checked
// against the browser's worker code, static/js/analysis/albedo.js.
import { test } from "node:test";
import assert from "node:assert/strict";
import { readFileSync } from "node:fs";
import { decodeNdfPng } from "../../static/js/ndf/io.js";
import { normalizeNdf } from "../../static/js/ndf/normalize.js";
import { directionalAlbedo } from "../../static/js/analysis/albedo.js";
import { DEFAULT_PARAMETERS } from "../../static/js/material.js";

const vectors = JSON.parse(readFileSync(new URL("../vectors/albedo.json", import.meta.url)));
const close = (a, b) => Math.abs(a - b) <= vectors.relative_tolerance * Math.max(Math.abs(a), Math.abs(b), 1e-300);

test("the albedo vector file has cases with and without energy gain", () => {
  assert.ok(vectors.cases.length >= 4);
  assert.ok(vectors.cases.some((c) => c.expected.energy_gain === null));
  assert.ok(vectors.cases.some((c) => c.expected.energy_gain !== null));
});

for (const c of vectors.cases) {
  test(`albedo vector: ${c.name}`, async () => {
    const { width, height, raw } = await decodeNdfPng(Buffer.from(c.png_base64, "base64"));
    const { data } = normalizeNdf(raw, width, height, c.material.normalize ?? "luminance");
    const d = DEFAULT_PARAMETERS;
    const m = {
      kd: c.material.kd ?? d.kd, ks: c.material.ks ?? d.ks, f0: c.material.f0 ?? d.f0,
      shadowing: c.material.shadowing ?? d.shadowing, fresnel: c.material.fresnel ?? d.fresnel,
      specularConvention: c.material.specular_convention ?? d.specularConvention, masking: c.masking_g1 ?? null,
    };
    const got = directionalAlbedo({ data, width, height }, m, c.expected.angles_deg);
    for (const term of ["diffuse", "specular"]) {
      got[term].forEach((row, k) => row.forEach((value, ch) => {
        const want = c.expected[term][k][ch];
        assert.ok(close(value, want), `${term} at ${c.expected.angles_deg[k]}° [${ch}]: ${value} vs ${want}`);
      }));
    }
    const gain = c.expected.energy_gain;
    if (gain === null) assert.equal(got.energyGain, null);
    else {
      assert.equal(got.energyGain.angleDeg, gain.angle_deg);
      assert.ok(close(got.energyGain.value, gain.value), `${got.energyGain.value} vs ${gain.value}`);
    }
  });
}
