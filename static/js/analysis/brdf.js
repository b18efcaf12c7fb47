/**
 * The model's BRDF at one (l, v) pair in the NDF's own frame (n = z, t = x, b = y), float64,
 * for the analysis panel's worker (no GL there). It evaluates exactly
 * `ndfshade_core.shading.specular_factor` and `diffuse` with Li = 1; the shared vector file
 * tests/vectors/albedo.json holds the two to 1e-9.
 */

import { sampleBilinear } from "../ndf/sampling.js";

export const EPSILON = 1e-4;                 // shading.EPSILON
const HALF_VECTOR_MIN_LENGTH = 1e-12;        // shading.HALF_VECTOR_MIN_LENGTH
/** shading.SPECULAR_CONVENTIONS: S's constant c. */
export const SPECULAR_CONVENTIONS = { seed: Math.PI, microfacet: 4 };

/**
 * ks S(l,v) (n·l) per channel into `out` (length 3), without p(h): 0 where the specular term
 * is undefined. `m`: { ks, f0, shadowing, fresnel, specularConvention, masking }, `masking` the
 * G1 table of `"shadowing": "ndf"` (θ = 0…90°; for an anisotropic NDF 91 rows by azimuth) or null
 * for the V-groove G. `viewG1`: G1(v) from `viewMasking`, where the caller holds v fixed.
 */
export function specularFactor(l, v, h, m, out, viewG1 = null) {
  const nl = l[2], nv = v[2], nh = h[2];
  if (!(nl > 0 && nv > 0 && nh > 0)) { out[0] = out[1] = out[2] = 0; return out; }
  const hv = h[0] * v[0] + h[1] * v[1] + h[2] * v[2];
  const hvFloor = Math.max(hv, EPSILON);
  let g = 1;
  if (m.shadowing && m.masking) {
    g = tableMasking(m.masking, l) * (viewG1 ?? tableMasking(m.masking, v));
  } else if (m.shadowing) {
    g = Math.min(1, Math.min(2 * nh * nv / hvFloor, 2 * nh * nl / hvFloor));
  }
  const c = SPECULAR_CONVENTIONS[m.specularConvention ?? "seed"];
  const s = g / (c * Math.max(nl, EPSILON) * Math.max(nv, EPSILON)) * Math.max(nl, 0);
  const q = Math.min(Math.max(1 - hv, 0), 1);
  const q5 = q * q * q * q * q;
  for (let ch = 0; ch < 3; ch++) {
    const f = m.fresnel ? m.f0[ch] + (1 - m.f0[ch]) * q5 : 1;
    out[ch] = m.ks[ch] * s * f;
  }
  return out;
}

/**
 * G1(k) from the NDF masking table of `m` (the azimuth is read by a table by azimuth only); 1
 * without one. An integral over l for one v (albedo) passes G1(v) to `specularFactor` once.
 */
export function viewMasking(m, k) {
  return m.shadowing && m.masking ? tableMasking(m.masking, k) : 1;
}

function tableMasking(table, k) {
  return ndfMasking(table, k[2], Array.isArray(table[0]) ? maskingAzimuth(k) : 0);
}

/** shading.masking_azimuth in this frame: atan2(k·b, k·t) in degrees in [0, 360). */
export function maskingAzimuth(k) {
  return (((Math.atan2(k[1], k[0]) * 180) / Math.PI) % 360 + 360) % 360;
}

/**
 * shading.ndf_masking: G1 at the polar angle acos(c), linear in θ between the table's whole degrees;
 * for a table by azimuth (rows of columns 360°/width apart) also linear in φ, the last column wrapping to the first.
 * The table's values are clamped to [0, 1] as read (a table from elsewhere keeps G ≤ 1).
 */
export function ndfMasking(table, c, azimuthDeg = 0) {
  const theta = Math.acos(Math.min(Math.max(c, 0), 1)) * 180 / Math.PI;
  const index = Math.min(Math.floor(theta), table.length - 2);
  const unit = (g) => Math.min(Math.max(g, 0), 1);
  let g0 = table[index], g1 = table[index + 1];
  if (Array.isArray(g0)) {
    const count = g0.length;
    const step = azimuthDeg * (count / 360);
    const column = Math.floor(step);
    const left = column % count, right = (column + 1) % count, fraction = step - column;
    const at = (row, col) => unit(table[row][col]);
    g0 = at(index, left) + fraction * (at(index, right) - at(index, left));
    g1 = at(index + 1, left) + fraction * (at(index + 1, right) - at(index + 1, left));
  } else {
    g0 = unit(g0);
    g1 = unit(g1);
  }
  return g0 + (theta - index) * (g1 - g0);
}

/** h = normalize(l + v) into `out`; false where l = −v (shading.half_vector). */
export function halfVector(l, v, out) {
  const x = l[0] + v[0], y = l[1] + v[1], z = l[2] + v[2];
  const length = Math.hypot(x, y, z);
  if (!(length > HALF_VECTOR_MIN_LENGTH)) return false;
  out[0] = x / length; out[1] = y / length; out[2] = z / length;
  return true;
}

/**
 * f(l,v)(n·l) per channel (diffuse + specular, Li = 1) into `out`, terms separately in
 * `parts` ({ diffuse, specular }, each length 3) when given. `ndf`: { data, width, height }.
 */
export function reflected(l, v, ndf, m, out, parts = null) {
  const nl = Math.max(l[2], 0);
  const h = [0, 0, 0], spec = [0, 0, 0], p = [0, 0, 0];
  let defined = halfVector(l, v, h);
  if (defined) {
    specularFactor(l, v, h, m, spec);
    sampleBilinear(ndf.data, ndf.width, ndf.height, 3, h[0], h[1], p);
  }
  for (let ch = 0; ch < 3; ch++) {
    const d = m.kd[ch] / Math.PI * nl;
    const s = defined ? spec[ch] * p[ch] : 0;
    out[ch] = d + s;
    if (parts) { parts.diffuse[ch] = d; parts.specular[ch] = s; }
  }
  return out;
}
