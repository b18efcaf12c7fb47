// How the browser's analysis reads a G1 table (static/js/analysis/brdf.js ndfMasking), as
// shading.ndf_masking does: values clamped to [0, 1] before interpolation, so a table from
// elsewhere (an older server's, above 1 for an off-centre NDF) keeps G ≤ 1.
import { test } from "node:test";
import assert from "node:assert/strict";
import { ndfMasking } from "../../static/js/analysis/brdf.js";

const cosine = (deg) => Math.cos((deg * Math.PI) / 180);
const near = (a, b, eps = 1e-9) => assert.ok(Math.abs(a - b) < eps, `${a} vs ${b}`);

test("a table by θ is read clamped: 3, −1, 3, … reads as 1, 0, 1, …", () => {
  const table = Array.from({ length: 91 }, (_, i) => (i % 2 === 0 ? 3 : -1));
  near(ndfMasking(table, cosine(10)), 1);
  near(ndfMasking(table, cosine(10.25)), 0.75);
  near(ndfMasking(table, cosine(11)), 0);
});

test("a table by azimuth of 6e21 reads as 1 at every azimuth", () => {
  const table = Array.from({ length: 91 }, () => [6e21, 6e21, 6e21, 6e21]);
  for (const phi of [0, 100, 300]) near(ndfMasking(table, cosine(10.25), phi), 1);
});

test("a table inside [0, 1] is read unchanged, bilinear in θ and φ", () => {
  const table = Array.from({ length: 91 }, (_, i) => [0, 1, 2, 3].map((j) => (4 * i + j) / 364));
  near(ndfMasking(table, cosine(10.5), 45), (table[10][0] + table[10][1] + table[11][0] + table[11][1]) / 4, 1e-6);
});
