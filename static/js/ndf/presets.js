/**
 * NDF presets: the formulas of `ndfshade_core.ndf.presets`, evaluated at pixel centres.
 * Each returns raw linear RGB texels (Float64Array size×size×3, 0 outside the disk);
 * analytic lobes are physical p(h), the seed materials are raw paintings.
 */

import { centreX, centreY } from "./projection.js";

/** Evaluate fn(x, y, z) → [r, g, b] at every pixel centre inside the disk. */
function grid(size, fn) {
  const out = new Float64Array(size * size * 3);
  for (let i = 0; i < size; i++) {
    const y = centreY(i, size);
    for (let j = 0; j < size; j++) {
      const x = centreX(j, size);
      const r2 = x * x + y * y;
      if (r2 > 1) continue;
      const rgb = fn(x, y, Math.sqrt(Math.max(0, 1 - r2)), i);
      const o = (i * size + j) * 3;
      out[o] = rgb[0];
      out[o + 1] = rgb[1];
      out[o + 2] = rgb[2];
    }
  }
  return out;
}

const grey = (v) => [v, v, v];
const tint = (v, c) => [v * c[0], v * c[1], v * c[2]];

/**
 * (x, y) in the lobe's axes when its first axis is turned by `rotationDeg` from t (the
 * convention of ndfshade_core.analysis.fit, whose fitted parameters the analysis panel draws).
 */
function turned(x, y, rotationDeg) {
  if (!rotationDeg) return [x, y];
  const r = rotationDeg * Math.PI / 180, c = Math.cos(r), s = Math.sin(r);
  return [c * x + s * y, -s * x + c * y];
}

/** Anisotropic Beckmann: exp(−(x²/mx² + y²/my²)/z²) / (π mx my z⁴); 0 where undefined. */
export function beckmann(size = 256, mx = 0.3, my = mx, rotationDeg = 0) {
  return grid(size, (x0, y0, z) => {
    const [x, y] = turned(x0, y0, rotationDeg);
    const z2 = z * z;
    const p = Math.exp(-(x * x / mx ** 2 + y * y / my ** 2) / z2) / (Math.PI * mx * my * z2 * z2);
    return grey(Number.isFinite(p) ? p : 0);
  });
}

/** Anisotropic GGX: 1 / (π ax ay (x²/ax² + y²/ay² + z²)²). */
export function ggx(size = 256, ax = 0.3, ay = ax, rotationDeg = 0) {
  return grid(size, (x0, y0, z) => {
    const [x, y] = turned(x0, y0, rotationDeg);
    return grey(1 / (Math.PI * ax * ay * (x * x / ax ** 2 + y * y / ay ** 2 + z * z) ** 2));
  });
}

/** Normalized Blinn–Phong lobe (e + 2)/(2π) z^e. */
export function cosinePower(size = 256, exponent = 50) {
  return grid(size, (x, y, z) => grey(((exponent + 2) / (2 * Math.PI)) * z ** exponent));
}

/** Velvet: dim centre, bright rim of near-horizon microfacets. */
export function velvet(size = 256) {
  return grid(size, (x, y) => tint(0.08 + 0.9 * Math.exp(-(((1 - Math.hypot(x, y)) / 0.12) ** 2)), [1, 0.92, 0.95]));
}

/** Star-shaped white highlight inside a broad green halo. */
export function star(size = 256, points = 6) {
  return grid(size, (x, y) => {
    const r = Math.hypot(x, y);
    const spike = 0.06 + 0.22 * Math.abs(Math.cos((points / 2) * Math.atan2(y, x))) ** 8;
    const core = Math.max(0, Math.min(1, 1 - r / spike)) ** 0.5;
    const halo = 0.05 * Math.exp(-((r / 0.4) ** 2));
    return [core + 0.1 * halo, core + halo, core + 0.15 * halo];
  });
}

/** Silk: a long thin lobe along y with two sheen peaks. */
export function silk(size = 256) {
  return grid(size, (x, y) => {
    const band = Math.exp(-((x / 0.06) ** 2));
    const sheen = 0.45 + 0.55 * (Math.exp(-(((y - 0.35) / 0.18) ** 2)) + Math.exp(-(((y + 0.35) / 0.18) ** 2)));
    return tint(band * sheen, [1, 0.95, 0.85]);
  });
}

/** numpy.random.default_rng(7).standard_normal(48): the striation knots of brushed_metal. */
const STRIATION_KNOTS = [
  0.0012301533574825742, 0.2987455375084699, -0.2741378553622176, -0.8905918387572742, -0.45467078517172255,
  -0.9916465549964624, 0.060143602597438485, 1.3402152455545335, -0.49220651855132963, -0.6204748998199404,
  0.4898420501851982, 0.35688700816006075, 0.10541424899789856, -0.9304680447082047, -0.02925182246327349,
  0.6953031944582878, -1.344214547285082, -0.45761576104021817, -1.901222739800844, -1.289537739784976,
  -1.8417350377917323, -0.23509113107468127, -1.2674464814437032, 0.2712643588217015, 0.15675108662422516,
  -0.18693094462995438, -2.516759710820513, -0.5386928958466366, -0.048500945401071985, 0.11330898600330756,
  -1.5301357655053935, -0.47775327603393064, -0.9785190780566395, -0.8088372394255993, 1.0608986233860787,
  -0.8075346753318965, -0.0325217049455206, 0.8843898673831739, -0.583600432743302, -0.11170194958415963,
  0.11046414324948059, 0.06378177425506196, -1.2250558264176934, 0.0761402303770081, 1.3588234217415376,
  -1.5471446781284823, 0.8593826880215982, 0.11935402569658124,
];

/** np.interp of the knots (at linspace(0, size−1, 48)) at row i. */
function striation(i, size) {
  const t = (i / (size - 1)) * (STRIATION_KNOTS.length - 1);
  const k = Math.min(Math.floor(t), STRIATION_KNOTS.length - 2);
  const f = t - k;
  return 1 + 0.35 * (STRIATION_KNOTS[k] * (1 - f) + STRIATION_KNOTS[k + 1] * f);
}

/** Brushed metal: a narrow streak along x with fine deterministic striations. */
export function brushedMetal(size = 256) {
  return grid(size, (x, y, z, i) => tint(Math.max(0, Math.exp(-((y / 0.035) ** 2) - (x / 0.55) ** 2) * striation(i, size)), [0.95, 0.97, 1]));
}

/** The presets the paint panel offers, with their labels and default parameters. */
export const PRESETS = {
  beckmann: { label: "Beckmann", make: (size, p = {}) => beckmann(size, p.mx ?? 0.3, p.my ?? p.mx ?? 0.3) },
  ggx: { label: "anisotropic GGX", make: (size, p = {}) => ggx(size, p.ax ?? 0.15, p.ay ?? 0.45) },
  cosine_power: { label: "Blinn–Phong", make: (size, p = {}) => cosinePower(size, p.exponent ?? 50) },
  velvet: { label: "velvet", make: (size) => velvet(size) },
  star: { label: "star", make: (size) => star(size) },
  silk: { label: "silk", make: (size) => silk(size) },
  brushed_metal: { label: "brushed metal", make: (size) => brushedMetal(size) },
};
