/**
 * Integration weights of the NDF as the renderers sample it: the port of
 * `ndfshade_core.ndf.weights`, step for step. w[i·W + j] integrates texel (i, j)'s bilinear
 * basis (GL LINEAR, CLAMP_TO_EDGE) over the unit disk, so Σ w·p = ∫_disk p dx dy for the
 * interpolant the renderers read; texels with their centre outside the disk get 0. Cells
 * inside the disk are exact; cells the rim crosses use 8-point Gauss–Legendre in θ = asin u
 * (u = −y), split where the rim meets a cell side.
 */

import { diskMask } from "./projection.js";

// The same literals as ndfshade_core/ndf/weights.py.
const GAUSS_NODES = [-0.9602898564975362, -0.7966664774136267, -0.525532409916329, -0.18343464249564978,
  0.18343464249564978, 0.525532409916329, 0.7966664774136267, 0.9602898564975362];
const GAUSS_WEIGHTS = [0.10122853629037706, 0.22238103445337443, 0.3137066458778869, 0.36268378337836166,
  0.36268378337836166, 0.3137066458778869, 0.22238103445337443, 0.10122853629037706];

/** [-1, c_0, …, c_{n-1}, 1]: texel centres along one axis with the image's borders (ndf/weights.py cell_edges). */
export function cellEdges(count) {
  const edges = new Float64Array(count + 2);
  edges[0] = -1;
  for (let k = 0; k < count; k++) edges[k + 1] = (2 * k + 1) / count - 1;
  edges[count + 1] = 1;
  return edges;
}

/** ∫∫ 1, fx, fu, fx·fu over [x0, x1] × [u0, u1] ∩ disk, for a cell the rim crosses. */
function crossingMoments(x0, x1, u0, u1) {
  const a = Math.asin(Math.max(u0, -1));
  const b = Math.asin(Math.min(u1, 1));
  const clip = (t) => Math.min(Math.max(t, a), b);
  const points = [a, b, clip(Math.acos(Math.abs(x0))), clip(-Math.acos(Math.abs(x0))),
    clip(Math.acos(Math.abs(x1))), clip(-Math.acos(Math.abs(x1)))].sort((p, q) => p - q);
  const m = [0, 0, 0, 0];
  for (let p = 0; p + 1 < points.length; p++) {
    const mid = (points[p + 1] + points[p]) / 2;
    const half = (points[p + 1] - points[p]) / 2;
    for (let q = 0; q < GAUSS_NODES.length; q++) {
      const theta = mid + half * GAUSS_NODES[q];
      const halfWidth = Math.cos(theta);
      const weight = half * GAUSS_WEIGHTS[q] * Math.cos(theta);
      const lo = Math.max(x0, -halfWidth);
      const hi = Math.min(x1, halfWidth);
      const length = Math.max(hi - lo, 0);
      const first = length > 0 ? ((hi - x0) ** 2 - (lo - x0) ** 2) / (2 * (x1 - x0)) : 0;
      const fu = (Math.sin(theta) - u0) / (u1 - u0);
      m[0] += weight * length;
      m[1] += weight * first;
      m[2] += weight * fu * length;
      m[3] += weight * fu * first;
    }
  }
  return m;
}

const cache = new Map();

/** Float64Array H×W of the weights (cached per size; do not modify). */
export function diskWeights(height, width) {
  const key = `${height}x${width}`;
  if (cache.has(key)) return cache.get(key);
  const ex = cellEdges(width);
  const eu = cellEdges(height);
  const weights = new Float64Array(height * width);
  for (let k = 0; k <= height; k++) {
    const u0 = eu[k];
    const u1 = eu[k + 1];
    const nearU = u0 <= 0 && u1 >= 0 ? 0 : Math.min(Math.abs(u0), Math.abs(u1));
    const farU = Math.max(Math.abs(u0), Math.abs(u1));
    const rowLow = Math.max(k - 1, 0);
    const rowHigh = Math.min(k, height - 1);
    for (let c = 0; c <= width; c++) {
      const x0 = ex[c];
      const x1 = ex[c + 1];
      const nearX = x0 <= 0 && x1 >= 0 ? 0 : Math.min(Math.abs(x0), Math.abs(x1));
      const farX = Math.max(Math.abs(x0), Math.abs(x1));
      let m;
      if (farX ** 2 + farU ** 2 <= 1) {
        const area = (x1 - x0) * (u1 - u0);
        m = [area, area / 2, area / 2, area / 4];
      } else if (nearX ** 2 + nearU ** 2 < 1) {
        m = crossingMoments(x0, x1, u0, u1);
      } else {
        continue;
      }
      const colLow = Math.max(c - 1, 0);
      const colHigh = Math.min(c, width - 1);
      weights[rowLow * width + colLow] += m[0] - m[1] - m[2] + m[3];
      weights[rowLow * width + colHigh] += m[1] - m[3];
      weights[rowHigh * width + colLow] += m[2] - m[3];
      weights[rowHigh * width + colHigh] += m[3];
    }
  }
  const inside = diskMask(height, width);
  for (let p = 0; p < height * width; p++) if (!inside[p]) weights[p] = 0;
  if (cache.size >= 16) cache.delete(cache.keys().next().value);
  cache.set(key, weights);
  return weights;
}
