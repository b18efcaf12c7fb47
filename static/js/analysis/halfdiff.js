/**
 * The θh/θd image of the analysis panel (Rusinkiewicz 1998, "A new change of variables for
 * efficient BRDF representation", as Disney's BRDF Explorer shows it): the BRDF f(l,v) over
 * the half angle θh (columns, 0…90°) and the difference angle θd (rows, 0…90°) for one
 * difference azimuth φd (90° by default) and a chosen half azimuth φh, in the NDF's frame.
 */

import { reflected } from "./brdf.js";

const DEG = Math.PI / 180;

/** (l, v) of the half/difference angles (degrees): h at (θh, φh), l at (θd, φd) about h, v its mirror about h. */
export function halfDiffDirections(thetaH, phiH, thetaD, phiD) {
  const th = thetaH * DEG, ph = phiH * DEG, td = thetaD * DEG, pd = phiD * DEG;
  const d = [Math.sin(td) * Math.cos(pd), Math.sin(td) * Math.sin(pd), Math.cos(td)];
  // rotate d by θh about the y axis, then by φh about n (z): the half vector's frame to the NDF's
  const x1 = Math.cos(th) * d[0] + Math.sin(th) * d[2], z1 = -Math.sin(th) * d[0] + Math.cos(th) * d[2];
  const l = [Math.cos(ph) * x1 - Math.sin(ph) * d[1], Math.sin(ph) * x1 + Math.cos(ph) * d[1], z1];
  const h = [Math.sin(th) * Math.cos(ph), Math.sin(th) * Math.sin(ph), Math.cos(th)];
  const hl = h[0] * l[0] + h[1] * l[1] + h[2] * l[2];
  const v = [2 * hl * h[0] - l[0], 2 * hl * h[1] - l[1], 2 * hl * h[2] - l[2]];
  return { l, v, h };
}

/**
 * f(l,v) per channel (Li = 1, diffuse + specular) on a size × size grid: row i is θd =
 * 90 (i + 0.5) / size, column j θh = 90 (j + 0.5) / size; 0 where l or v is below the horizon
 * (the BRDF is not seen there). { size, phiH, phiD, values: Float64Array size²×3, peak (luminance) }.
 */
export function halfDiffImage(ndf, m, phiH = 0, phiD = 90, size = 64) {
  const values = new Float64Array(size * size * 3);
  const out = [0, 0, 0];
  let peak = 0;
  for (let i = 0; i < size; i++) {
    for (let j = 0; j < size; j++) {
      const { l, v } = halfDiffDirections(90 * (j + 0.5) / size, phiH, 90 * (i + 0.5) / size, phiD);
      if (!(l[2] > 0 && v[2] > 0)) continue;
      reflected(l, v, ndf, m, out);
      const o = (i * size + j) * 3;
      for (let ch = 0; ch < 3; ch++) values[o + ch] = out[ch] / l[2];  // f, not f (n·l)
      peak = Math.max(peak, 0.2126 * values[o] + 0.7152 * values[o + 1] + 0.0722 * values[o + 2]);
    }
  }
  return { size, phiH, phiD, values, peak };
}
