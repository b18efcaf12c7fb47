/**
 * The isotropy rule of `ndfshade_core.ndf.symmetry`: the relative L1 change of the NDF
 * when looked up at (r, 0), r = sqrt(x² + y²). Below 1 % the renderers may drop tangents.
 */

import { centreX, centreY } from "./projection.js";
import { sampleBilinear } from "./sampling.js";

export const ISOTROPY_TOLERANCE = 0.01;

/** Σ_disk |p(x, y) − p(r, 0)| / Σ_disk p for H×W×3 texels (0 for an empty NDF). */
export function isotropyError(data, width, height) {
  const radial = new Float64Array(3);
  let diff = 0;
  let total = 0;
  for (let i = 0; i < height; i++) {
    const y = centreY(i, height);
    for (let j = 0; j < width; j++) {
      const x = centreX(j, width);
      if (x * x + y * y > 1) continue;
      sampleBilinear(data, width, height, 3, Math.sqrt(x * x + y * y), 0, radial);
      for (let c = 0; c < 3; c++) {
        const v = data[(i * width + j) * 3 + c];
        total += v;
        diff += Math.abs(v - radial[c]);
      }
    }
  }
  return total > 0 ? diff / total : 0;
}

/** True when the isotropic shortcut changes the NDF by less than `tolerance`. */
export const isIsotropic = (data, width, height, tolerance = ISOTROPY_TOLERANCE) => isotropyError(data, width, height) < tolerance;
