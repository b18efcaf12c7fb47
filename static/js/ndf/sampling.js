/**
 * Bilinear NDF lookup with GL LINEAR + CLAMP_TO_EDGE semantics at disk coordinates,
 * as `ndfshade_core.ndf.sampling.sample_bilinear` (float64).
 */

/**
 * Sample channel-interleaved `image` (H×W×C) at disk (x, y) into `out` (length C).
 * @param {ArrayLike<number>} image
 * @param {number} width
 * @param {number} height
 * @param {number} channels
 * @param {number} x
 * @param {number} y
 * @param {Float64Array | Float32Array | number[]} [out]
 */
export function sampleBilinear(image, width, height, channels, x, y, out = new Float64Array(channels)) {
  const px = ((x + 1) / 2) * width - 0.5;
  const py = ((1 - y) / 2) * height - 0.5;
  const x0 = Math.floor(px);
  const y0 = Math.floor(py);
  const fx = px - x0;
  const fy = py - y0;
  const c0 = Math.min(Math.max(x0, 0), width - 1);
  const c1 = Math.min(Math.max(x0 + 1, 0), width - 1);
  const r0 = Math.min(Math.max(y0, 0), height - 1);
  const r1 = Math.min(Math.max(y0 + 1, 0), height - 1);
  for (let c = 0; c < channels; c++) {
    const a = image[(r0 * width + c0) * channels + c];
    const b = image[(r0 * width + c1) * channels + c];
    const d = image[(r1 * width + c0) * channels + c];
    const e = image[(r1 * width + c1) * channels + c];
    const top = a * (1 - fx) + b * fx;
    const bottom = d * (1 - fx) + e * fx;
    out[c] = top * (1 - fy) + bottom * fy;
  }
  return out;
}
