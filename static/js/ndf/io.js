/**
 * Decoded PNG samples → raw linear NDF texels, as `ndfshade_core.ndf.io.decode_ndf_bytes`:
 * values / (2^bits − 1), grey repeated to RGB, optional sRGB decode of colour, then alpha
 * multiplies the colour (a transparent texel holds no microfacets).
 */

import { srgbToLinear } from "../colour.js";
import { decodePng } from "../png.js";

/** Raw linear H×W×3 Float64Array from a decoded PNG ({width, height, channels, maxValue, samples}). */
export function rawFromDecoded({ width, height, channels, maxValue, samples }, encoding = "linear") {
  const hasAlpha = channels === 2 || channels === 4;
  const colourChannels = hasAlpha ? channels - 1 : channels;
  const out = new Float64Array(width * height * 3);
  for (let p = 0; p < width * height; p++) {
    const alpha = hasAlpha ? samples[p * channels + channels - 1] / maxValue : 1;
    for (let c = 0; c < 3; c++) {
      let v = samples[p * channels + (colourChannels === 1 ? 0 : c)] / maxValue;
      if (encoding === "srgb") v = srgbToLinear(v);
      out[p * 3 + c] = hasAlpha ? v * alpha : v;
    }
  }
  return out;
}

/** Decode PNG bytes into { width, height, raw } (raw linear texels, alpha multiplied). */
export async function decodeNdfPng(bytes, encoding = "linear") {
  const decoded = await decodePng(bytes);
  return { width: decoded.width, height: decoded.height, raw: rawFromDecoded(decoded, encoding) };
}
