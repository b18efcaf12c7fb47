/**
 * The isotropy rule of `ndfshade_core.ndf.symmetry`: the largest change, relative to the
 * peak, that looking the NDF up at (r, 0), r = sqrt(x² + y²), makes at any texel centre in
 * the disk. At most 1 % of the peak and the renderers may drop tangents; a maximum, so a
 * painted glint taller than that always keeps the tangent frame.
 */

import { centreX, centreY } from "./projection.js";
import { sampleBilinear } from "./sampling.js";

export const ISOTROPY_TOLERANCE = 0.01;
export const ISOTROPY_MODES = ["auto", "anisotropic"];

/** max_disk |p(x, y) − p(r, 0)| / max_disk p for H×W×3 texels (0 for an empty NDF). */
export function isotropyError(data, width, height) {
  const radial = new Float64Array(3);
  let worst = 0;
  let peak = 0;
  for (let i = 0; i < height; i++) {
    const y = centreY(i, height);
    for (let j = 0; j < width; j++) {
      const x = centreX(j, width);
      if (x * x + y * y > 1) continue;
      sampleBilinear(data, width, height, 3, Math.sqrt(x * x + y * y), 0, radial);
      for (let c = 0; c < 3; c++) {
        const v = data[(i * width + j) * 3 + c];
        if (v > peak) peak = v;
        const d = Math.abs(v - radial[c]);
        if (d > worst) worst = d;
      }
    }
  }
  return peak > 0 ? worst / peak : 0;
}

/** True when the isotropic shortcut changes no texel by more than `tolerance` × peak. */
export const isIsotropic = (data, width, height, tolerance = ISOTROPY_TOLERANCE) => isotropyError(data, width, height) <= tolerance;

/** Whether a render needs the tangent frame: the material asks for it, or the NDF is not isotropic. */
export const needsTangentFrame = (isotropy, isotropicNdf) => isotropy === "anisotropic" || !isotropicNdf;
