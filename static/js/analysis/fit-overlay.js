/**
 * The analytic fit drawn over the lobe plots: the fitted GGX or Beckmann of `POST /api/fit`
 * (ndfshade_core.analysis.fit) sampled at the painted NDF's texel centres and normalized as
 * the painting is (luminance), so its lobe comes from the same evaluation as the painting's.
 */

import { beckmann, ggx } from "../ndf/presets.js";
import { normalizeNdf } from "../ndf/normalize.js";

const SAMPLERS = { ggx, beckmann };
let cached = null;

/** { data, width, height } of `fit` ({ model, alpha_x, alpha_y, rotation_deg }) on a size² grid; null for a non-square NDF. */
export function fittedNdf(fit, width, height) {
  if (width !== height || !(fit.model in SAMPLERS)) return null;
  const key = JSON.stringify([fit.model, fit.alpha_x, fit.alpha_y, fit.rotation_deg, width]);
  if (cached?.key !== key) {
    const raw = SAMPLERS[fit.model](width, fit.alpha_x, fit.alpha_y, fit.rotation_deg);
    cached = { key, ndf: { data: normalizeNdf(raw, width, height, "luminance").data, width, height } };
  }
  return cached.ndf;
}
