/**
 * NDF normalization identical to `ndfshade_core.ndf.normalize`: texels outside the unit
 * disk are zeroed and the disk integral of what the renderers sample (the bilinear
 * interpolant, Σ w · raw with the weights of ./weights.js) is made 1.
 * Modes: luminance (Rec. 709, one scale), per-channel, none. A zero integral is an error.
 */

import { diskMask } from "./projection.js";
import { diskWeights } from "./weights.js";

export const LUMINANCE_WEIGHTS = [0.2126, 0.7152, 0.0722];
export const NORMALIZE_MODES = ["luminance", "per-channel", "none"];
/** The largest normalized texel: GL float32 shading stays finite below it (see normalize.py). */
export const MAX_PEAK = 1e18;

/** An NDF that cannot be normalized (empty, a dead channel, bad values), with its field. */
export class NdfError extends Error {
  constructor(message, field = "ndf.image") {
    super(message);
    this.field = field;
  }
}

/**
 * Normalize raw linear RGB texels (Float64Array/Float32Array, H×W×3 row-major).
 * Returns { data: Float64Array H×W×3 (0 outside the disk), scale [3], integral [3], mode, peak }.
 * Sums are float64 like numpy's; the summation order differs, so the two agree to a 1e-12
 * relative tolerance (tests/vectors/ndf_normalization.json), not bit for bit.
 */
export function normalizeNdf(raw, width, height, mode = "luminance") {
  if (!NORMALIZE_MODES.includes(mode)) {
    throw new NdfError(`unknown normalization mode '${mode}' (use one of ${NORMALIZE_MODES.join(", ")})`, "ndf.normalize");
  }
  if (raw.length !== width * height * 3) throw new NdfError(`NDF must be ${width}×${height}×3 values, got ${raw.length}`);
  const inside = diskMask(height, width);
  const weights = diskWeights(height, width);
  const sums = [0, 0, 0];
  for (let p = 0; p < width * height; p++) {
    for (let c = 0; c < 3; c++) {
      const v = raw[p * 3 + c];
      if (!Number.isFinite(v)) throw new NdfError("NDF image contains NaN or Inf values");
      if (v < 0) throw new NdfError("NDF image contains negative values");
      if (inside[p]) sums[c] += weights[p] * v;
    }
  }
  const channelIntegrals = sums;
  let integral;
  let scale;
  if (mode === "per-channel") {
    const dead = [0, 1, 2].filter((c) => !(channelIntegrals[c] > 0)).map((c) => "RGB"[c]);
    if (dead.length) {
      throw new NdfError(`NDF channel ${dead.join(", ")} is zero inside the disk; per-channel normalization needs every channel painted (or use luminance)`);
    }
    integral = channelIntegrals;
    scale = integral.map((s) => 1 / s);
  } else {
    const lum = channelIntegrals.reduce((acc, s, c) => acc + s * LUMINANCE_WEIGHTS[c], 0);
    if (!(lum > 0)) throw new NdfError("NDF is empty: its integral over the unit disk is 0 (paint inside the circle)");
    integral = [lum, lum, lum];
    scale = mode === "luminance" ? [1 / lum, 1 / lum, 1 / lum] : [1, 1, 1];
  }
  const data = new Float64Array(width * height * 3);
  let peak = 0;
  for (let p = 0; p < width * height; p++) {
    if (!inside[p]) continue;
    for (let c = 0; c < 3; c++) {
      const v = raw[p * 3 + c] * scale[c];
      data[p * 3 + c] = v;
      if (v > peak) peak = v;
    }
  }
  if (peak > MAX_PEAK) {
    throw new NdfError(`NDF peak ${peak.toPrecision(3)} is above ${MAX_PEAK.toExponential(0)}, where GL float32 shading would overflow (normalize: ${mode}); use luminance or per-channel, or scale the image`);
  }
  return { data, scale, integral, mode, peak };
}
