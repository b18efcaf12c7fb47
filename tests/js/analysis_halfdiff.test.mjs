// The θh/θd image of the analysis worker (static/js/analysis/halfdiff.js): the Rusinkiewicz
// change of variables round-trips, and each pixel is the model's f(l,v) at its directions.
import { test } from "node:test";
import assert from "node:assert/strict";
import { halfDiffDirections, halfDiffImage } from "../../static/js/analysis/halfdiff.js";
import { reflected } from "../../static/js/analysis/brdf.js";
import { normalizeNdf } from "../../static/js/ndf/normalize.js";
import { beckmann, ggx } from "../../static/js/ndf/presets.js";

const DEG = Math.PI / 180;
const dot = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
const normalized = (raw, size) => ({ data: normalizeNdf(raw, size, size).data, width: size, height: size });
const material = { kd: [0.1, 0.2, 0.3], ks: [1, 1, 1], f0: [0.9, 0.5, 0.2], shadowing: true, fresnel: true, specularConvention: "seed" };

test("(θh, φh, θd, φd) → (l, v) → back: h = normalize(l + v) at (θh, φh), and l is θd from h", () => {
  for (const [th, ph, td, pd] of [[0, 0, 30, 90], [20, 40, 10, 90], [60, 200, 45, 30], [5, 300, 80, 90]]) {
    const { l, v, h } = halfDiffDirections(th, ph, td, pd);
    const sum = [l[0] + v[0], l[1] + v[1], l[2] + v[2]];
    const length = Math.hypot(...sum);
    sum.forEach((c, k) => assert.ok(Math.abs(c / length - h[k]) < 1e-12, `h ${k}`));
    assert.ok(Math.abs(Math.acos(h[2]) - th * DEG) < 1e-12);
    if (th > 0) assert.ok(Math.abs((((Math.atan2(h[1], h[0]) / DEG) % 360) + 360) % 360 - ph) < 1e-9);
    assert.ok(Math.abs(Math.acos(Math.min(1, dot(l, h))) - td * DEG) < 1e-12);
    assert.ok(Math.abs(Math.hypot(...l) - 1) < 1e-12 && Math.abs(Math.hypot(...v) - 1) < 1e-12);
  }
});

test("every pixel is f(l,v) of brdf.js at its directions; below the horizon is 0 (never at φd = 90°)", () => {
  const ndf = normalized(ggx(64, 0.2, 0.5), 64);
  for (const phiD of [90, 0]) {
    const image = halfDiffImage(ndf, material, 30, phiD, 16);
    const out = [0, 0, 0];
    let hidden = 0;
    for (let i = 0; i < 16; i++) for (let j = 0; j < 16; j++) {
      const { l, v } = halfDiffDirections(90 * (j + 0.5) / 16, 30, 90 * (i + 0.5) / 16, phiD);
      const o = (i * 16 + j) * 3;
      if (!(l[2] > 0 && v[2] > 0)) {
        hidden += 1;
        assert.deepEqual([...image.values.subarray(o, o + 3)], [0, 0, 0]);
        continue;
      }
      reflected(l, v, ndf, material, out);
      out.forEach((value, ch) => assert.ok(Math.abs(image.values[o + ch] - value / l[2]) <= 1e-12 * value / l[2]));
    }
    if (phiD === 90) assert.equal(hidden, 0);
    else assert.ok(hidden > 0 && hidden < 16 * 16, `${hidden} hidden pixels`);
  }
});

test("an isotropic NDF's image does not depend on φh, an anisotropic one's does", () => {
  const round = normalized(beckmann(64, 0.3), 64);
  const long = normalized(ggx(64, 0.1, 0.5), 64);
  const m = { ...material, fresnel: false, shadowing: false };
  const differs = (ndf) => {
    const a = halfDiffImage(ndf, m, 0, 90, 16).values, b = halfDiffImage(ndf, m, 90, 90, 16).values;
    return Math.max(...a.map((x, k) => Math.abs(x - b[k]))) / Math.max(...a);
  };
  assert.ok(differs(round) < 0.02, `isotropic: ${differs(round)}`);
  assert.ok(differs(long) > 0.3, `anisotropic: ${differs(long)}`);
});
