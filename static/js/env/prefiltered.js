/**
 * The `prefiltered` environment method's builds on the CPU, the port of
 * ndfshade_core/render/env_prefiltered.py step for step (tests/vectors/env_prefiltered.json
 * holds them to the same numbers): what M, the painted lobe's mean of E around each direction of
 * an equirectangular map, is drawn from on the GPU (its lobe table and texel frames), and the
 * directional table of A, B and the lobe's centroid over n·v (and the view's azimuth for an
 * anisotropic NDF). docs/environment.md, "Prefiltered environment", says
 * what the split sum approximates.
 */

import { LUMINANCE_WEIGHTS } from "../ndf/normalize.js";
import { sampleBilinear } from "../ndf/sampling.js";
import { EPSILON, specularFactor } from "../analysis/brdf.js";
import { axisTangent } from "../math.js";
import { texelDirections } from "./mapping.js";
import { buildTables, drawSamples } from "./sampling.js";

export const MAP_SAMPLES = 256;
export const MAP_SCALES = [1, 2 ** -0.5, 0.5, 2 ** -1.5];
export const MAP_WIDTHS = [64, 128, 256];
export const TABLE_SAMPLES = 2048;
export const TABLE_ANGLES = 32;
export const TABLE_AZIMUTHS = 16;

const median = (values) => {
  const sorted = Float64Array.from(values).sort();
  const middle = sorted.length >> 1;
  return sorted.length % 2 ? sorted[middle] : (sorted[middle - 1] + sorted[middle]) / 2;
};

/** The lobe's narrower width (radians) from samples (x, y, density): 2 × 1.4826 × the smaller median of |x|, |y|. */
export function lobeWidth(samples) {
  const xs = [], ys = [];
  for (let k = 0; k < samples.length / 3; k++) {
    if (samples[3 * k + 2] > 0) { xs.push(Math.abs(samples[3 * k])); ys.push(Math.abs(samples[3 * k + 1])); }
  }
  return 2 * 1.4826 * Math.min(median(xs), median(ys));
}

/** M's width: the smallest of MAP_WIDTHS whose texel (2π / W) is at most half the lobe's width. */
export function mapWidth(samples) {
  const width = lobeWidth(samples);
  return MAP_WIDTHS.find((w) => 2 * Math.PI / w <= 0.5 * width) ?? MAP_WIDTHS.at(-1);
}

/** env.glsl's envFrame (Duff et al. 2017): [t, b = n × t] around unit n. */
function isotropicFrame(n) {
  const s = n[2] >= 0 ? 1 : -1;
  const a = -1 / (s + n[2]);
  const c = n[0] * n[1] * a;
  return [[1 + s * n[0] * n[0] * a, s * c, -s * n[0]], [c, s + n[1] * n[1] * a, -n[1]]];
}

/**
 * Write the lobe samples at n = v = z narrowed by `scale` (at (s x, s y), density / s², same weights)
 * into level `level` of `lobes` (prefiltered.py lobe_samples and map_lobes): row 0 (l, the shorter
 * side of the sample's footprint), row 1 (weight p / density, 1); a sample not kept stays 0.
 */
function writeLobe(samples, ndf, scale, level, lobes) {
  const p = [0, 0, 0];
  for (let k = 0; k < MAP_SAMPLES; k++) {
    const original = samples[3 * k + 2];
    const x = scale * samples[3 * k], y = scale * samples[3 * k + 1], density = original / (scale * scale);
    const z = Math.sqrt(Math.max(1 - x * x - y * y, 0));
    const l = [2 * z * x, 2 * z * y, 2 * z * z - 1];
    if (!(density > 0 && l[2] > 0)) continue;
    sampleBilinear(ndf.data, ndf.width, ndf.height, 3, samples[3 * k], samples[3 * k + 1], p);
    const weight = [p[0] / original, p[1] / original, p[2] / original];
    if (!(weight[0] > 0 || weight[1] > 0 || weight[2] > 0)) continue;
    // env.glsl's footprint at v = n: dl = 2 ((dh·v) h + (h·v) dh), dh/dx = t − (x/z) n, dh/dy = b − (y/z) n
    const sideX = Math.hypot(-x / z * x + z, -x / z * y, -x / z * z + z * (-x / z));
    const sideY = Math.hypot(-y / z * x, -y / z * y + z, -y / z * z + z * (-y / z));
    const row = (2 * level * MAP_SAMPLES + k) * 4, next = row + 4 * MAP_SAMPLES;
    lobes.set([...l, 2 * Math.min(sideX, sideY) / Math.sqrt(MAP_SAMPLES * density)], row);
    lobes.set([...weight, 1], next);
  }
}

/**
 * M's width and lobe table (prefiltered.py map_lobes): { width, lobes: Float64Array of
 * MAP_SCALES.length × 2 × MAP_SAMPLES × 4 }, what env_prefilter.frag draws M from on the GPU
 * (gl/renderer.js `drawPrefilteredMap`). `ndf` { data, width, height } normalized.
 */
export function mapLobes(ndf) {
  const samples = drawSamples(buildTables(ndf.data, ndf.width, ndf.height), MAP_SAMPLES);
  const lobes = new Float64Array(MAP_SCALES.length * 2 * MAP_SAMPLES * 4);
  MAP_SCALES.forEach((scale, level) => writeLobe(samples, ndf, scale, level, lobes));
  return { width: mapWidth(samples), lobes };
}

/**
 * The tangent t of the frame M's lobe is laid out in at each texel of a W × W/2 level (prefiltered.py
 * texel_tangents): Float64Array (W/2)·W·3, the isotropic frame's, or `tangentAxis` (environment frame) projected.
 */
export function texelTangents(width, tangentAxis = null) {
  const rows = width / 2;
  const normals = texelDirections(rows, width);
  const out = new Float64Array(rows * width * 3);
  for (let i = 0; i < rows * width; i++) {
    const n = [normals[3 * i], normals[3 * i + 1], normals[3 * i + 2]];
    out.set(tangentAxis ? axisTangent(n, tangentAxis) : isotropicFrame(n)[0], 3 * i);
  }
  return out;
}

/**
 * The directional table: Float64Array TABLE_ANGLES × azimuths × 4 × 3 (A with F = 1, B with
 * F = (1 − h·v)⁵, the lobe's unit centroid (t, b, n), (level, tap, 0) of `lobeSpread`), rows at
 * θv = (i + ½)/TABLE_ANGLES × 90°, columns at φ_v = 2πj/azimuths (one, φ = 0, for an isotropic NDF).
 * `terms`: { shadowing, specularConvention, masking (the G1 table or null), dropS (the ndf tier) }.
 */
export function directionalTable(ndf, terms, anisotropic) {
  const samples = drawSamples(buildTables(ndf.data, ndf.width, ndf.height), TABLE_SAMPLES);
  const kept = [];
  for (let k = 0; k < TABLE_SAMPLES; k++) {
    const x = samples[3 * k], y = samples[3 * k + 1], density = samples[3 * k + 2];
    if (!(density > 0)) continue;
    const p = sampleBilinear(ndf.data, ndf.width, ndf.height, 3, x, y);
    kept.push({ h: [x, y, Math.sqrt(Math.max(1 - x * x - y * y, 0))], p, density });
  }
  const m = { ks: [1, 1, 1], f0: [1, 1, 1], fresnel: false, shadowing: terms.shadowing,
    specularConvention: terms.specularConvention, masking: terms.masking ?? null };
  const azimuths = anisotropic ? TABLE_AZIMUTHS : 1;
  const table = new Float64Array(TABLE_ANGLES * azimuths * 12);
  const spreads = new Float64Array(TABLE_ANGLES * 2);
  const directions = new Float64Array(kept.length * 3), weights = new Float64Array(kept.length);
  const factor = [0, 0, 0], l = [0, 0, 0];
  for (let i = 0; i < TABLE_ANGLES; i++) {
    const cosine = Math.cos((i + 0.5) / TABLE_ANGLES * Math.PI / 2);
    const sine = Math.sqrt(1 - cosine * cosine);
    for (let j = 0; j < azimuths; j++) {
      const phi = 2 * Math.PI * j / azimuths;
      const v = [sine * Math.cos(phi), sine * Math.sin(phi), cosine];
      const a = [0, 0, 0], bias = [0, 0, 0], centroid = [0, 0, 0];
      let count = 0;
      for (const { h, p, density } of kept) {
        const hv = h[0] * v[0] + h[1] * v[1] + h[2] * v[2];
        for (let c = 0; c < 3; c++) l[c] = 2 * hv * h[c] - v[c];
        if (terms.dropS) {
          const nl = l[2] > 0 && v[2] > 0 && h[2] > 0 ? l[2] : 0;
          factor[0] = factor[1] = factor[2] = nl;
        } else {
          specularFactor(l, v, h, m, factor);
        }
        const weight = 4 * Math.max(hv, 0) / Math.max(h[2], EPSILON) / density;
        const fresnel = Math.min(Math.max(1 - hv, 0), 1) ** 5;
        let luminance = 0;
        for (let c = 0; c < 3; c++) {
          const contribution = factor[c] * p[c] * weight;
          a[c] += contribution;
          bias[c] += contribution * fresnel;
          luminance += contribution * LUMINANCE_WEIGHTS[c];
        }
        for (let c = 0; c < 3; c++) centroid[c] += luminance * l[c];
        directions[3 * count] = l[0]; directions[3 * count + 1] = l[1]; directions[3 * count + 2] = l[2];
        weights[count++] = luminance;
      }
      const o = (i * azimuths + j) * 12;
      const length = Math.hypot(...centroid);
      for (let c = 0; c < 3; c++) {
        table[o + c] = a[c] / TABLE_SAMPLES;
        table[o + 3 + c] = bias[c] / TABLE_SAMPLES;
        table[o + 6 + c] = length > 0 ? centroid[c] / length : (c === 2 ? cosine : -v[c]);
      }
      if (!anisotropic) {
        const [along, across] = spreadsAbout(directions, weights, [table[o + 6], table[o + 7], table[o + 8]], phi);
        spreads[2 * i] = along;
        spreads[2 * i + 1] = across;
      }
    }
  }
  // env.glsl reads an anisotropic lobe's M at the level n.v gives, without taps: (level, tap) stay 0
  if (!anisotropic) lobeSpread(spreads).forEach((value, k) => { table[12 * (k >> 1) + 9 + (k & 1)] = value; });
  return table;
}

const cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];

/** The weighted standard deviations (radians) of `directions` (flat x, y, z) about the unit `centre`, along
 * the plane of incidence (of n and the view at azimuth phi) and across it (prefiltered.py _spreads). */
function spreadsAbout(directions, weights, centre, phi) {
  let across = [-Math.sin(phi), Math.cos(phi), 0];
  const along = cross(across, centre);
  const norm = Math.hypot(...along);
  for (let c = 0; c < 3; c++) along[c] /= norm;
  across = cross(centre, along);
  let total = 0;
  for (let k = 0; k < weights.length; k++) total += weights[k];
  if (!(total > 0)) return [0, 0];
  return [along, across].map((axis) => {
    let first = 0, second = 0;
    for (let k = 0; k < weights.length; k++) {
      const offset = directions[3 * k] * axis[0] + directions[3 * k + 1] * axis[1] + directions[3 * k + 2] * axis[2];
      first += weights[k] * offset;
      second += weights[k] * offset * offset;
    }
    const mean = first / total;
    return Math.sqrt(Math.max(second / total - mean * mean, 0));
  });
}

/**
 * [level, tap] per entry (Float64Array, pairs) from the S-weighted lobe's spreads along and across the
 * plane of incidence (pairs): M's level whose isotropic lobe is as narrow as the view's across, against
 * the first entry's, and √3 × the spread along the plane left over after that level's (prefiltered.py lobe_spread).
 */
export function lobeSpread(spreads) {
  const along0 = spreads[0], across0 = spreads[1];
  const out = new Float64Array(spreads.length);
  for (let k = 0; k < spreads.length; k += 2) {
    const ratio = across0 > 0 ? Math.max(spreads[k + 1] / across0, 1e-12) : 1;
    const level = Math.min(Math.max(-2 * Math.log2(ratio), 0), MAP_SCALES.length - 1);
    const kept = along0 * 2 ** (-level / 2);
    out[k] = level;
    out[k + 1] = Math.sqrt(3 * Math.max(spreads[k] ** 2 - kept * kept, 0));
  }
  return out;
}

/**
 * The table as the GL texture's texels: { width: 3 × (azimuths + 1), height: TABLE_ANGLES, data
 * (Float32Array RGBA) }, three blocks, (A, the centroid's t), (B, its b), (level, tap, 0, 0), each
 * block's first column repeated after its last so the GL's bilinear filter wraps the azimuth inside
 * the block (env.glsl envDirectionalCoords rebuilds the centroid's n ≥ 0 from t and b;
 * ndfshade_core/render/gl_environment.py upload_prefiltered lays it out the same way).
 */
export function directionalTexels(table, azimuths) {
  const block = azimuths + 1, width = 3 * block, height = TABLE_ANGLES;
  const data = new Float32Array(width * height * 4);
  for (let i = 0; i < height; i++) {
    for (let b = 0; b < 3; b++) {
      for (let j = 0; j <= azimuths; j++) {
        const o = ((i * width) + b * block + j) * 4, entry = (i * azimuths + (j % azimuths)) * 12;
        for (let c = 0; c < 3; c++) data[o + c] = table[entry + b * 3 + c];
        data[o + 3] = b < 2 ? table[entry + 6 + b] : 0;
      }
    }
  }
  return { width, height, data };
}
