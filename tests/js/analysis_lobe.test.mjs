// Lobe slices of the analysis worker (static/js/analysis/lobe.js): the closed form at normal
// incidence, the mirror peak's place, and finite values for degenerate NDFs at grazing angles.
import { test } from "node:test";
import assert from "node:assert/strict";
import { lobeSlices, lobeSurface, incoming } from "../../static/js/analysis/lobe.js";
import { normalizeNdf } from "../../static/js/ndf/normalize.js";
import { beckmann } from "../../static/js/ndf/presets.js";
import { sampleBilinear } from "../../static/js/ndf/sampling.js";

const normalized = (raw, size) => ({ data: normalizeNdf(raw, size, size).data, width: size, height: size });
const material = { kd: [0.1, 0.2, 0.3], ks: [1, 1, 1], f0: [0.04, 0.04, 0.04], shadowing: false, fresnel: false, specularConvention: "microfacet" };

test("at normal incidence the lobe's centre is kd/π + ks p(n)/4 (l = v = n)", () => {
  const ndf = normalized(beckmann(64, 0.3), 64);
  const lobe = lobeSlices(ndf, material, 0, 0, 181);
  const p0 = sampleBilinear(ndf.data, 64, 64, 3, 0, 0)[0];
  for (const plane of [lobe.incidence, lobe.perpendicular]) {
    plane[90].forEach((value, ch) => assert.ok(Math.abs(value - (material.kd[ch] / Math.PI + p0 / 4)) < 1e-12, `${value}`));
  }
  const seed = lobeSlices(ndf, { ...material, specularConvention: "seed" }, 0, 0, 181);
  assert.ok(Math.abs(seed.incidence[90][0] - (material.kd[0] / Math.PI + p0 / Math.PI)) < 1e-12);
});

test("the specular peak sits near the mirror direction in the plane of incidence (off-specular by 1/(n·v))", () => {
  const ndf = normalized(beckmann(64, 0.1), 64);
  const lobe = lobeSlices(ndf, { ...material, kd: [0, 0, 0] }, 40, 30, 181);
  const values = lobe.incidence.map((rgb) => rgb[0]);
  const peak = values.indexOf(Math.max(...values));
  assert.ok(lobe.anglesDeg[peak] <= -40 && lobe.anglesDeg[peak] >= -44, `peak at ${lobe.anglesDeg[peak]}°`);
  const l = incoming(40, 30);
  assert.ok(Math.abs(Math.hypot(...l) - 1) < 1e-12);
});

test("single-texel and rim-only NDFs give finite, non-negative lobes at grazing angles", () => {
  const size = 128;
  const single = new Float64Array(size * size * 3);
  single.fill(1, (64 * size + 70) * 3, (64 * size + 70) * 3 + 3);
  const rim = new Float64Array(size * size * 3);
  for (let i = 0; i < size; i++) for (let j = 0; j < size; j++) {
    const x = (2 * j + 1) / size - 1, y = 1 - (2 * i + 1) / size, r = Math.hypot(x, y);
    if (r <= 1 && r > 1 - 2 / size) rim.fill(1, (i * size + j) * 3, (i * size + j) * 3 + 3);
  }
  for (const raw of [single, rim]) {
    const ndf = normalized(raw, size);
    for (const theta of [0, 60, 89, -89]) {
      for (const m of [material, { ...material, shadowing: true, fresnel: true, specularConvention: "seed" }]) {
        const lobe = lobeSlices(ndf, m, theta, 10, 91);
        for (const rgb of [...lobe.incidence, ...lobe.perpendicular]) {
          rgb.forEach((value) => assert.ok(Number.isFinite(value) && value >= 0, `${value} at θi ${theta}`));
        }
      }
    }
  }
});

test("the 3D lobe's meridians through l's azimuth are the plane-of-incidence slice", () => {
  const ndf = normalized(beckmann(64, 0.25, 0.4), 64);
  const m = { ...material, shadowing: true, fresnel: true };
  const rings = 18, segments = 36;
  const surface = lobeSurface(ndf, m, 35, 20, rings, segments);
  const slice = lobeSlices(ndf, m, 35, 20, 2 * rings + 1);   // ψ = −90…90 in 5° steps
  for (let i = 0; i <= rings; i++) {
    const towards = surface.values[i * segments];                    // φv = φi, θv = 5 i
    const away = surface.values[i * segments + segments / 2];        // φv = φi + 180°
    towards.forEach((value, ch) => assert.ok(Math.abs(value - slice.incidence[rings + i][ch]) <= 1e-9 * Math.max(1, value)));
    away.forEach((value, ch) => assert.ok(Math.abs(value - slice.incidence[rings - i][ch]) <= 1e-9 * Math.max(1, value)));
  }
  for (const v of surface.directions) assert.ok(Math.abs(Math.hypot(...v) - 1) < 1e-12 && v[2] >= -1e-12);
});
