/**
 * Directional albedo A(θv) = ∫ f(l,v)(n·l) dl per RGB channel and term, as
 * `ndfshade_core.analysis.albedo` computes it: the specular integral over the NDF's disk
 * (l = 2(h·v)h − v, dl = 4(h·v) dx dy/(n·h)) on a grid aligned with the bilinear cells.
 */

import { sampleBilinear } from "../ndf/sampling.js";
import { EPSILON, specularFactor, viewMasking } from "./brdf.js";

export const DEFAULT_ANGLES_DEG = Array.from({ length: 90 }, (_, i) => i);

/** The painted samples of the disk grid: { x, y, p (×3), cell } (albedo.disk_grid, zeros dropped). */
export function diskSamples(ndf, subdivisions = 2) {
  const { width, height } = ndf;
  const nx = width * subdivisions, ny = height * subdivisions;
  const xs = [], ys = [], ps = [];
  const p = [0, 0, 0];
  for (let i = 0; i < ny; i++) {
    const y = 1 - (i + 0.5) * 2 / ny;
    for (let j = 0; j < nx; j++) {
      const x = -1 + (j + 0.5) * 2 / nx;
      if (!(x * x + y * y < 1)) continue;
      sampleBilinear(ndf.data, width, height, 3, x, y, p);
      if (p[0] > 0 || p[1] > 0 || p[2] > 0) { xs.push(x); ys.push(y); ps.push(p[0], p[1], p[2]); }
    }
  }
  return { x: Float64Array.from(xs), y: Float64Array.from(ys), p: Float64Array.from(ps), cell: 4 / (width * height * subdivisions ** 2) };
}

/** Unit v at polar angle θ from n and azimuth φ from t (albedo.view_direction). */
export function viewDirection(thetaDeg, phiDeg = 0) {
  const t = thetaDeg * Math.PI / 180, f = phiDeg * Math.PI / 180;
  return [Math.sin(t) * Math.cos(f), Math.sin(t) * Math.sin(f), Math.cos(t)];
}

/** ∫ ks S p (n·l) dl for one v (albedo.specular_albedo), from `diskSamples`; [3]. */
export function specularAlbedo(samples, v, m) {
  const sum = [0, 0, 0], factor = [0, 0, 0], h = [0, 0, 0], l = [0, 0, 0];
  const viewG1 = viewMasking(m, v);   // the same for every l
  for (let k = 0; k < samples.x.length; k++) {
    const x = samples.x[k], y = samples.y[k];
    const nh = Math.sqrt(Math.max(1 - x * x - y * y, 0));
    h[0] = x; h[1] = y; h[2] = nh;
    const hv = x * v[0] + y * v[1] + nh * v[2];
    l[0] = 2 * hv * x - v[0]; l[1] = 2 * hv * y - v[1]; l[2] = 2 * hv * nh - v[2];
    specularFactor(l, v, h, m, factor, viewG1);
    const jacobian = 4 * Math.max(hv, 0) / Math.max(nh, EPSILON) * samples.cell;
    for (let ch = 0; ch < 3; ch++) sum[ch] += factor[ch] * jacobian * samples.p[k * 3 + ch];
  }
  return sum;
}

/** ∫ (kd/π)(n·l) dl by the same midpoint quadrature in θ as albedo.diffuse_albedo; [3]. */
export function diffuseAlbedo(kd, count = 256) {
  let sum = 0;
  for (let i = 0; i < count; i++) {
    const theta = (i + 0.5) * (Math.PI / 2) / count;
    sum += Math.max(Math.cos(theta), 0) * Math.sin(theta);
  }
  const w = 2 * Math.PI * (Math.PI / 2) / count;
  return kd.map((k) => k / Math.PI * sum * w);
}

/**
 * A(θv) per term: { anglesDeg, diffuse: [[3]...], specular: [[3]...], energyGain: null |
 * { angleDeg, value } } (the largest total above 1), like albedo.Albedo.to_json.
 */
export function directionalAlbedo(ndf, m, anglesDeg = DEFAULT_ANGLES_DEG, phiDeg = 0, subdivisions = 2) {
  const samples = diskSamples(ndf, subdivisions);
  const d = diffuseAlbedo(m.kd);
  const specular = anglesDeg.map((a) => specularAlbedo(samples, viewDirection(a, phiDeg), m));
  let gain = null;
  specular.forEach((s, k) => {
    const top = Math.max(...s.map((x, ch) => x + d[ch]));
    if (top > 1 && (!gain || top > gain.value)) gain = { angleDeg: anglesDeg[k], value: top };
  });
  return { anglesDeg: [...anglesDeg], diffuse: anglesDeg.map(() => [...d]), specular, energyGain: gain };
}
