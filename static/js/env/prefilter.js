/**
 * What the GL tiers read of an environment, the port of ndfshade_core/environment/prefilter.py
 * step for step (tests/vectors/env_prefilter.json holds both to the same numbers): the split
 * of the reference tier (`lighting.quadrature_set`: the brightest texels, at most SPARSE_MAX,
 * above SPARSE_RATIO × the mean luminance, become directional lights of radiance E Ω), the
 * mip chain (2×2 means, GL's sizes) and the irradiance map of the smooth rest (a map coarser
 * than the blocks supersampled first, as `lighting.supersampled`).
 */

import { LUMINANCE_WEIGHTS } from "../ndf/normalize.js";
import { rowSolidAngles, texelDirections } from "./mapping.js";

export const SPARSE_RATIO = 20;
export const SPARSE_MAX = 64;
export const BLOCK_ROWS = 64;
export const BLOCK_COLUMNS = 128;
export const IRRADIANCE_HEIGHT = 32;
export const IRRADIANCE_WIDTH = 64;
export const BLURRED_BACKGROUND_WIDTH = 32;

const lum = (data, k) => data[3 * k] * LUMINANCE_WEIGHTS[0] + data[3 * k + 1] * LUMINANCE_WEIGHTS[1] + data[3 * k + 2] * LUMINANCE_WEIGHTS[2];

/**
 * { smooth (H·W·3 Float64Array), directions (K·3, environment frame), power (K·3, E Ω) } of
 * an H×W×3 map: its sparse texels, brightest first, taken out of `smooth`.
 */
export function splitEnvironment(data, width, height) {
  const omega = rowSolidAngles(height, width);
  const count = width * height;
  let total = 0;
  for (let k = 0; k < count; k++) total += lum(data, k) * omega[Math.floor(k / width)];
  const mean = total / (4 * Math.PI);
  const order = Array.from({ length: count }, (_, k) => k);
  order.sort((a, b) => lum(data, b) - lum(data, a) || b - a);
  const chosen = mean > 0 ? order.slice(0, SPARSE_MAX).filter((k) => lum(data, k) > SPARSE_RATIO * mean) : [];
  const smooth = Float64Array.from(data);
  const centres = texelDirections(height, width);
  const directions = new Float64Array(chosen.length * 3);
  const power = new Float64Array(chosen.length * 3);
  chosen.forEach((k, n) => {
    const w = omega[Math.floor(k / width)];
    for (let c = 0; c < 3; c++) {
      directions[3 * n + c] = centres[3 * k + c];
      power[3 * n + c] = data[3 * k + c] * w;
      smooth[3 * k + c] = 0;
    }
  });
  return { smooth, directions, power, count: chosen.length };
}

/** Levels 0 … 1×1 of an H×W×3 map: [{ width, height, data (Float64Array H·W·3) }], level 0 the map. */
export function mipChain(data, width, height) {
  const levels = [{ width, height, data: Float64Array.from(data) }];
  while (levels.at(-1).width > 1 || levels.at(-1).height > 1) {
    let { width: w, height: h, data: level } = levels.at(-1);
    if (h > 1) {
      const rows = Math.floor(h / 2);
      const next = new Float64Array(rows * w * 3);
      for (let i = 0; i < rows; i++) {
        for (let k = 0; k < w * 3; k++) next[i * w * 3 + k] = (level[2 * i * w * 3 + k] + level[(2 * i + 1) * w * 3 + k]) * 0.5;
      }
      level = next;
      h = rows;
    }
    if (w > 1) {
      const columns = Math.floor(w / 2);
      const next = new Float64Array(h * columns * 3);
      for (let i = 0; i < h; i++) {
        for (let j = 0; j < columns; j++) {
          for (let c = 0; c < 3; c++) {
            next[(i * columns + j) * 3 + c] = (level[(i * w + 2 * j) * 3 + c] + level[(i * w + 2 * j + 1) * 3 + c]) * 0.5;
          }
        }
      }
      level = next;
      w = columns;
    }
    levels.push({ width: w, height: h, data: level });
  }
  return levels;
}

/** Start indices of `blocks` runs of whole texels covering `count`: floor(k · count / blocks). */
const blockEdges = (count, blocks) => Array.from({ length: blocks }, (_, k) => Math.floor((k * count) / blocks));

/** [r, g, b] of the map's bilinear interpolant at (u, v): u wraps, v clamps (`lighting.bilinear_uv`). */
export function bilinearUV(data, width, height, u, v) {
  const px = u * width - 0.5;
  const py = v * height - 0.5;
  const x0 = Math.floor(px);
  const y0 = Math.floor(py);
  const fx = px - x0;
  const fy = py - y0;
  const c0 = ((x0 % width) + width) % width;
  const c1 = (((x0 + 1) % width) + width) % width;
  const r0 = Math.min(Math.max(y0, 0), height - 1) * width;
  const r1 = Math.min(Math.max(y0 + 1, 0), height - 1) * width;
  const out = [0, 0, 0];
  for (let c = 0; c < 3; c++) {
    const top = data[3 * (r0 + c0) + c] * (1 - fx) + data[3 * (r0 + c1) + c] * fx;
    const bottom = data[3 * (r1 + c0) + c] * (1 - fx) + data[3 * (r1 + c1) + c] * fx;
    out[c] = top * (1 - fy) + bottom * fy;
  }
  return out;
}

/** 1 if size ≥ minimum, else the smallest even k with k · size ≥ minimum (`lighting._factor`). */
const factor = (size, minimum) => {
  if (size >= minimum) return 1;
  const k = Math.ceil(minimum / size);
  return k + (k % 2);
};

/**
 * { data, width, height }: the map, or where it is coarser than minHeight × minWidth, its bilinear
 * interpolant at the sub-texel centres of a grid at least that fine (`lighting.supersampled`).
 */
export function supersampled(data, width, height, minHeight, minWidth) {
  const rows = factor(height, minHeight);
  const cols = factor(width, minWidth);
  if (rows === 1 && cols === 1) return { data: Float64Array.from(data), width, height };
  const w = width * cols;
  const h = height * rows;
  const out = new Float64Array(h * w * 3);
  for (let i = 0; i < h; i++) {
    for (let j = 0; j < w; j++) out.set(bilinearUV(data, width, height, (j + 0.5) / w, (i + 0.5) / h), (i * w + j) * 3);
  }
  return { data: out, width: w, height: h };
}

/** IRRADIANCE_HEIGHT·IRRADIANCE_WIDTH·3 Float64Array: the irradiance of the map (intensity not applied). */
export function irradianceMap(source, sourceWidth, sourceHeight) {
  const { data, width, height } = supersampled(source, sourceWidth, sourceHeight, BLOCK_ROWS, BLOCK_COLUMNS);
  const omega = rowSolidAngles(height, width);
  const centres = texelDirections(height, width);
  const rows = blockEdges(height, Math.min(height, BLOCK_ROWS));
  const columns = blockEdges(width, Math.min(width, BLOCK_COLUMNS));
  const sums = [];
  const directions = [];
  for (let bi = 0; bi < rows.length; bi++) {
    const rowEnd = bi + 1 < rows.length ? rows[bi + 1] : height;
    for (let bj = 0; bj < columns.length; bj++) {
      const columnEnd = bj + 1 < columns.length ? columns[bj + 1] : width;
      const sum = [0, 0, 0];
      const direction = [0, 0, 0];
      for (let i = rows[bi]; i < rowEnd; i++) {
        for (let j = columns[bj]; j < columnEnd; j++) {
          const k = i * width + j;
          const weight = lum(data, k) * omega[i];
          for (let c = 0; c < 3; c++) {
            sum[c] += data[3 * k + c] * omega[i];
            direction[c] += weight * centres[3 * k + c];
          }
        }
      }
      const length = Math.hypot(direction[0], direction[1], direction[2]);
      if (length > 0) {
        sums.push(sum);
        directions.push(direction.map((x) => x / length));
      }
    }
  }
  const normals = texelDirections(IRRADIANCE_HEIGHT, IRRADIANCE_WIDTH);
  const out = new Float64Array(IRRADIANCE_HEIGHT * IRRADIANCE_WIDTH * 3);
  for (let o = 0; o < IRRADIANCE_HEIGHT * IRRADIANCE_WIDTH; o++) {
    for (let b = 0; b < sums.length; b++) {
      const d = directions[b];
      const cosine = Math.max(normals[3 * o] * d[0] + normals[3 * o + 1] * d[1] + normals[3 * o + 2] * d[2], 0);
      for (let c = 0; c < 3; c++) out[3 * o + c] += cosine * sums[b][c];
    }
  }
  return out;
}

/** The mip level of the "blurred" background: the one about BLURRED_BACKGROUND_WIDTH texels wide. */
export const blurredBackgroundLod = (width) => Math.max(0, Math.log2(width / BLURRED_BACKGROUND_WIDTH));
