/**
 * Importance samples of the painted NDF, the port of `ndfshade_core/environment/sampling.py`
 * step for step: h drawn with density p(h)(n·h) dω_h = p dx dy, p the bilinear interpolant of
 * the normalized texels (luminance), through a marginal CDF over the cells between texel
 * centres and a conditional CDF within the row, then the bilinear patch inverted in closed
 * form. One Hammersley set serves every pixel (Křivánek & Colbert, GPU Gems 3 ch. 20).
 * tests/vectors/env_sampling.json holds both ports to the same numbers.
 */

import { LUMINANCE_WEIGHTS } from "../ndf/normalize.js";
import { cellEdges } from "../ndf/weights.js";

export const MAX_ENV_SAMPLES = 1024;

const clampIndex = (i, n) => Math.min(Math.max(i, 0), n - 1);

/**
 * Tables of a normalized NDF (`data`: H·W·3 Float64Array, row-major): { width, height, xEdges,
 * uEdges, corners ((H+1)(W+1)·4), rowCdf (H+1), columnCdf ((H+1)(W+1)), total }.
 */
export function buildTables(data, width, height) {
  const lum = new Float64Array(width * height);
  for (let k = 0; k < width * height; k++) {
    lum[k] = data[3 * k] * LUMINANCE_WEIGHTS[0] + data[3 * k + 1] * LUMINANCE_WEIGHTS[1] + data[3 * k + 2] * LUMINANCE_WEIGHTS[2];
  }
  const xEdges = cellEdges(width);
  const uEdges = cellEdges(height);
  const cw = width + 1;
  const ch = height + 1;
  const corners = new Float64Array(cw * ch * 4);
  const columnCdf = new Float64Array(cw * ch);
  const rowCdf = new Float64Array(ch);
  let rowSum = 0;
  for (let k = 0; k < ch; k++) {
    const r0 = clampIndex(k - 1, height);
    const r1 = clampIndex(k, height);
    let sum = 0;
    for (let m = 0; m < cw; m++) {
      const c0 = clampIndex(m - 1, width);
      const c1 = clampIndex(m, width);
      const a = lum[r0 * width + c0];
      const b = lum[r0 * width + c1];
      const c = lum[r1 * width + c0];
      const d = lum[r1 * width + c1];
      const o = (k * cw + m) * 4;
      corners[o] = a; corners[o + 1] = b; corners[o + 2] = c; corners[o + 3] = d;
      const area = (uEdges[k + 1] - uEdges[k]) * (xEdges[m + 1] - xEdges[m]);
      sum += area * (((a + b) + (c + d)) * 0.25);
      columnCdf[k * cw + m] = sum;
    }
    rowSum += sum;
    rowCdf[k] = rowSum;
  }
  if (!(rowSum > 0)) throw new Error("the NDF's luminance is 0 everywhere: nothing to sample");
  return { width, height, xEdges, uEdges, corners, rowCdf, columnCdf, total: rowSum };
}

/** N×2 points in [0, 1)²: ((i + ½)/N, radical inverse base 2 of i + 1/(2N)). */
export function hammersley(count) {
  const points = new Float64Array(count * 2);
  for (let i = 0; i < count; i++) {
    let bits = 0;
    let scale = 0.5;
    for (let value = i; value > 0; value = Math.floor(value / 2)) {
      bits += (value % 2) * scale;
      scale *= 0.5;
    }
    points[2 * i] = (i + 0.5) / count;
    points[2 * i + 1] = bits + 0.5 / count;
  }
  return points;
}

/** t in [0, 1] with density ∝ (1 − t) a + t b at CDF value xi (pbrt-v4's SampleLinear). */
export function sampleLinear(xi, a, b) {
  const denominator = a + Math.sqrt((1 - xi) * a * a + xi * b * b);
  return denominator > 0 ? (xi * (a + b)) / denominator : xi;
}

/** The first index whose cumulative value exceeds `target` in cdf[start, start + n). */
function firstAbove(cdf, start, n, target) {
  let lo = 0;
  let hi = n;
  while (lo < hi) {
    const mid = (lo + hi) >> 1;
    if (cdf[start + mid] <= target) lo = mid + 1;
    else hi = mid;
  }
  return lo;
}

const clamp01 = (t) => Math.min(Math.max(t, 0), 1);

/** N×3 Float64Array (x, y, density per dx dy; 0 outside the disk): the Hammersley set through the tables. */
export function drawSamples(tables, count, offset = [0, 0]) {
  const xi = rotated(hammersley(count), offset);
  const cw = tables.width + 1;
  const out = new Float64Array(count * 3);
  for (let i = 0; i < count; i++) {
    const target = xi[2 * i] * tables.total;
    const row = firstAbove(tables.rowCdf, 0, tables.height + 1, target);
    const below = row > 0 ? tables.rowCdf[row - 1] : 0;
    const xiU = clamp01((target - below) / (tables.rowCdf[row] - below));
    const rowTotal = tables.columnCdf[row * cw + cw - 1];
    const columnTarget = xi[2 * i + 1] * rowTotal;
    const column = firstAbove(tables.columnCdf, row * cw, cw, columnTarget);
    const left = column > 0 ? tables.columnCdf[row * cw + column - 1] : 0;
    const xiX = clamp01((columnTarget - left) / (tables.columnCdf[row * cw + column] - left));
    const o = (row * cw + column) * 4;
    const [a, b, c, d] = [tables.corners[o], tables.corners[o + 1], tables.corners[o + 2], tables.corners[o + 3]];
    const fu = sampleLinear(xiU, a + b, c + d);
    const fx = sampleLinear(xiX, (1 - fu) * a + fu * c, (1 - fu) * b + fu * d);
    const x0 = tables.xEdges[column];
    const x1 = tables.xEdges[column + 1];
    const u0 = tables.uEdges[row];
    const u1 = tables.uEdges[row + 1];
    const x = x0 + fx * (x1 - x0);
    const y = -(u0 + fu * (u1 - u0));
    const value = (1 - fu) * ((1 - fx) * a + fx * b) + fu * ((1 - fx) * c + fx * d);
    out[3 * i] = x;
    out[3 * i + 1] = y;
    out[3 * i + 2] = x * x + y * y < 1 ? value / tables.total : 0;
  }
  return out;
}

/**
 * The points `xi` (x0, y0, x1, y1, …) shifted by `offset` modulo 1 (a Cranley–Patterson rotation):
 * another stratified set of the same quality, so sets drawn with different offsets average to
 * the integral (progressive refinement); offset [0, 0] leaves them as they are.
 */
/**
 * @param {Float64Array} xi
 * @param {number[]} offset
 */
function rotated(xi, [du, dv]) {
  if (du === 0 && dv === 0) return xi;
  return xi.map((value, k) => (value + (k % 2 ? dv : du)) % 1);
}

/**
 * The GL sample texture's texels: Float32Array N×4 (x, y, density, 0), the Hammersley set rotated
 * by `offset`, drawn through `tables` (`buildTables` of the NDF: built once per NDF by the caller
 * that draws many sets of one NDF, progressive refinement's passes).
 */
export function ndfSamples(data, width, height, count, offset = [0, 0], tables = buildTables(data, width, height)) {
  const samples = drawSamples(tables, count, offset);
  const texels = new Float32Array(count * 4);
  for (let i = 0; i < count; i++) {
    texels[4 * i] = samples[3 * i];
    texels[4 * i + 1] = samples[3 * i + 1];
    texels[4 * i + 2] = samples[3 * i + 2];
  }
  return texels;
}
