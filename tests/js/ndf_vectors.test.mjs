// The shared normalization vectors (tests/vectors/ndf_normalization.json, made by the
// Python core) checked against the browser's PNG decoder, normalization and isotropy ports, to
// the file's relative tolerance (1e-12; the sums run in different orders, so not bit for bit).
import { test } from "node:test";
import assert from "node:assert/strict";
import { readFileSync } from "node:fs";
import { decodeNdfPng } from "../../static/js/ndf/io.js";
import { normalizeNdf, NdfError } from "../../static/js/ndf/normalize.js";
import { isotropyError, isIsotropic } from "../../static/js/ndf/symmetry.js";
import { diskWeights } from "../../static/js/ndf/weights.js";
import { sampleBilinear } from "../../static/js/ndf/sampling.js";

const vectors = JSON.parse(readFileSync(new URL("../vectors/ndf_normalization.json", import.meta.url)));
const close = (a, b) => Math.abs(a - b) <= vectors.relative_tolerance * Math.max(Math.abs(a), Math.abs(b), 1e-300);

test("the vector file has cases, errors among them", () => {
  assert.ok(vectors.cases.length >= 10);
  assert.ok(vectors.cases.some((c) => "error" in c.expected));
});

for (const c of vectors.cases) {
  test(`normalization vector: ${c.name}`, async () => {
    const { width, height, raw } = await decodeNdfPng(Buffer.from(c.png_base64, "base64"), c.encoding);
    const e = c.expected;
    if ("error" in e) {
      assert.throws(() => normalizeNdf(raw, width, height, c.mode), (err) => err instanceof NdfError && err.message === e.error && err.field === e.field);
      return;
    }
    assert.deepEqual([width, height], [e.width, e.height]);
    const result = normalizeNdf(raw, width, height, c.mode);
    result.scale.forEach((s, i) => assert.ok(close(s, e.scale[i]), `scale ${s} vs ${e.scale[i]}`));
    result.integral.forEach((s, i) => assert.ok(close(s, e.integral[i]), `integral ${s} vs ${e.integral[i]}`));
    assert.ok(close(result.peak, e.peak), `peak ${result.peak} vs ${e.peak}`);
    for (const t of e.texels) {
      for (let ch = 0; ch < 3; ch++) {
        const got = result.data[(t.row * width + t.col) * 3 + ch];
        assert.ok(close(got, t.rgb[ch]), `texel ${t.row},${t.col}[${ch}] ${got} vs ${t.rgb[ch]}`);
      }
    }
    for (const s of e.samples) {
      const got = sampleBilinear(result.data, width, height, 3, s.x, s.y);
      got.forEach((v, ch) => assert.ok(close(v, s.rgb[ch]) || Math.abs(v - s.rgb[ch]) < 1e-300, `sample (${s.x}, ${s.y})[${ch}] ${v} vs ${s.rgb[ch]}`));
    }
  });
}

test("the isotropy verdicts of the vector file: the painted glint keeps the tangent frame", async () => {
  const verdicts = [];
  for (const c of vectors.cases.filter((k) => !("error" in k.expected))) {
    const { width, height, raw } = await decodeNdfPng(Buffer.from(c.png_base64, "base64"), c.encoding);
    const { data } = normalizeNdf(raw, width, height, c.mode);
    const err = isotropyError(data, width, height);
    assert.ok(Math.abs(err - c.expected.isotropy_error) <= 1e-9, `${c.name}: ${err} vs ${c.expected.isotropy_error}`);
    assert.equal(isIsotropic(data, width, height), c.expected.isotropic, c.name);
    verdicts.push([c.name, c.expected.isotropic]);
  }
  assert.ok(verdicts.some(([name, iso]) => /glint/.test(name) && iso === false));
  assert.ok(verdicts.some(([, iso]) => iso === true));
});

test("the sampled NDF integrates to 1: Σ weights · p over the disk for the rim-only case", async () => {
  const c = vectors.cases.find((k) => k.name === "rim only");
  const { width, height, raw } = await decodeNdfPng(Buffer.from(c.png_base64, "base64"), c.encoding);
  const { data } = normalizeNdf(raw, width, height, c.mode);
  const w = diskWeights(height, width);
  let lum = 0;
  for (let p = 0; p < width * height; p++) lum += w[p] * (0.2126 * data[p * 3] + 0.7152 * data[p * 3 + 1] + 0.0722 * data[p * 3 + 2]);
  assert.ok(Math.abs(lum - 1) < 1e-12, `${lum}`);
});
