/**
 * sRGB transfer and the display transform shared with `ndfshade_core.colour`, plus the
 * error metrics of `ndfshade_core.metrics` (PSNR on display values, mean absolute error).
 */

/** IEC 61966-2-1 decode of a value in [0, 1]. */
export function srgbToLinear(c) {
  return c <= 0.04045 ? c / 12.92 : ((c + 0.055) / 1.055) ** 2.4;
}

/** IEC 61966-2-1 encode; the input is clipped to [0, 1] first. */
export function linearToSrgb(x) {
  const c = Math.min(1, Math.max(0, x));
  return c <= 0.0031308 ? c * 12.92 : 1.055 * c ** (1 / 2.4) - 0.055;
}

/** Display values of linear RGBA floats (alpha dropped): ×2^exposure, clip, sRGB. */
export function displayValues(rgba, exposure = 0) {
  const gain = 2 ** exposure;
  const out = new Float64Array((rgba.length / 4) * 3);
  for (let i = 0, o = 0; i < rgba.length; i += 4, o += 3) {
    out[o] = linearToSrgb(rgba[i] * gain);
    out[o + 1] = linearToSrgb(rgba[i + 1] * gain);
    out[o + 2] = linearToSrgb(rgba[i + 2] * gain);
  }
  return out;
}

/** PSNR in dB of two equally long arrays of display values in [0, 1] (Infinity if equal). */
export function psnr(test, ref) {
  if (test.length !== ref.length) throw new Error(`psnr: lengths differ (${test.length} vs ${ref.length})`);
  let sum = 0;
  for (let i = 0; i < test.length; i++) {
    const d = test[i] - ref[i];
    sum += d * d;
  }
  const mse = sum / test.length;
  return mse === 0 ? Infinity : 10 * Math.log10(1 / mse);
}

/** Mean absolute difference of the RGB channels of two linear RGBA float images. */
export function meanAbsRgb(test, ref) {
  if (test.length !== ref.length) throw new Error(`meanAbs: lengths differ (${test.length} vs ${ref.length})`);
  let sum = 0;
  for (let i = 0; i < test.length; i += 4) {
    sum += Math.abs(test[i] - ref[i]) + Math.abs(test[i + 1] - ref[i + 1]) + Math.abs(test[i + 2] - ref[i + 2]);
  }
  return sum / ((test.length / 4) * 3);
}

/** "#rrggbb" → linear RGB triple (colour pickers show sRGB). */
export function hexToLinear(hex) {
  const v = parseInt(hex.slice(1), 16);
  return [(v >> 16) & 255, (v >> 8) & 255, v & 255].map((c) => srgbToLinear(c / 255));
}

/** Linear RGB triple → "#rrggbb" for a colour picker (values above 1 are clipped). */
export function linearToHex(rgb) {
  return `#${rgb.map((c) => Math.round(linearToSrgb(c) * 255).toString(16).padStart(2, "0")).join("")}`;
}
