/**
 * Paint operations on an NDF bitmap: 16-bit linear RGB texels (value/65535 is the raw NDF,
 * exactly what the exported 16-bit PNG holds, so browser and server see the same data).
 *
 * A stroke blends towards its colour (or 0 for the eraser) by opacity × coverage, where
 * coverage is the *maximum* brush footprint over all dabs and symmetric copies so far, so
 * opacity never builds up within one stroke or where symmetric copies overlap.
 */

import { centreX, centreY, columnOf, rowOf } from "./projection.js";

export const MAX_VALUE = 65535;
export const SYMMETRIES = ["none", "mirror-x", "mirror-y", "both", "radial", "rotational"];

/** An empty (all zero) NDF bitmap. */
export function blankNdf(width = 256, height = width) {
  return { width, height, texels: new Uint16Array(width * height * 3) };
}

/** A copy of a bitmap (for undo snapshots). */
export const cloneNdf = (ndf) => ({ width: ndf.width, height: ndf.height, texels: ndf.texels.slice() });

/** Raw linear float64 texels of a bitmap, the input of normalizeNdf. */
export function rawTexels(ndf) {
  const out = new Float64Array(ndf.texels.length);
  for (let k = 0; k < out.length; k++) out[k] = ndf.texels[k] / MAX_VALUE;
  return out;
}

/** A bitmap holding linear float texels scaled so their maximum becomes 1 (presets). */
export function ndfFromRaw(raw, width, height, peakToOne = true) {
  let peak = 0;
  for (const v of raw) if (v > peak) peak = v;
  const gain = peakToOne && peak > 0 ? 1 / peak : 1;
  const texels = new Uint16Array(raw.length);
  for (let k = 0; k < raw.length; k++) texels[k] = Math.round(Math.min(1, Math.max(0, raw[k] * gain)) * MAX_VALUE);
  return { width, height, texels };
}

/**
 * The symmetric copies of a disk point: mirror-x flips x (left ↔ right), mirror-y flips y,
 * both does both, radial gives `folds` rotations. Rotational is handled as a ring instead.
 */
export function symmetricPoints(x, y, symmetry, folds = 6) {
  switch (symmetry) {
    case "mirror-x": return [[x, y], [-x, y]];
    case "mirror-y": return [[x, y], [x, -y]];
    case "both": return [[x, y], [-x, y], [x, -y], [-x, -y]];
    case "radial": {
      const points = [];
      for (let k = 0; k < folds; k++) {
        const a = (2 * Math.PI * k) / folds;
        points.push([x * Math.cos(a) - y * Math.sin(a), x * Math.sin(a) + y * Math.cos(a)]);
      }
      return points;
    }
    default: return [[x, y]];
  }
}

/** Brush footprint at distance d (disk units): 1 inside radius·hardness, smooth to 0 at radius. */
export function brushFalloff(d, radius, hardness) {
  if (d >= radius) return 0;
  const inner = radius * Math.min(Math.max(hardness, 0), 1);
  if (d <= inner) return 1;
  const t = (d - inner) / (radius - inner);
  return 1 - t * t * (3 - 2 * t);
}

/** One stroke in progress: the bitmap before it, and the coverage painted so far. */
export class Stroke {
  /**
   * @param ndf the bitmap painted into (modified in place)
   * @param brush radius (disk units), hardness 0..1, opacity 0..1, colour [r,g,b] linear 0..1, erase, symmetry, folds
   */
  constructor(ndf, brush) {
    this.ndf = ndf;
    this.brush = { folds: 6, symmetry: "none", ...brush };
    this.base = ndf.texels.slice();
    this.coverage = new Float32Array(ndf.width * ndf.height);
    this.last = null;
  }

  /** Paint a dab at disk (x, y) and every symmetric copy of it. */
  dab(x, y) {
    const { radius, hardness, symmetry, folds } = this.brush;
    if (symmetry === "rotational") {
      const rho = Math.hypot(x, y);
      this.cover([-1, 1, -1, 1], (px, py) => brushFalloff(Math.abs(Math.hypot(px, py) - rho), radius, hardness));
      return;
    }
    for (const [cx, cy] of symmetricPoints(x, y, symmetry, folds)) {
      this.cover([cx - radius, cx + radius, cy - radius, cy + radius], (px, py) => brushFalloff(Math.hypot(px - cx, py - cy), radius, hardness));
    }
  }

  /** Continue the stroke to (x, y) with dabs a quarter radius apart. */
  lineTo(x, y) {
    if (!this.last) {
      this.dab(x, y);
    } else {
      const [lx, ly] = this.last;
      const steps = Math.max(1, Math.ceil(Math.hypot(x - lx, y - ly) / (this.brush.radius / 4)));
      for (let s = 1; s <= steps; s++) this.dab(lx + ((x - lx) * s) / steps, ly + ((y - ly) * s) / steps);
    }
    this.last = [x, y];
  }

  /** Lift the pen: the next lineTo starts a new line with a dab instead of joining this one. */
  lift() {
    this.last = null;
  }

  /** Raise coverage in the box [x0, x1, y0, y1] to fn(px, py) and re-blend those texels. */
  cover([x0, x1, y0, y1], fn) {
    const { width, height, texels } = this.ndf;
    const { opacity, colour, erase } = this.brush;
    const target = erase ? [0, 0, 0] : colour.map((c) => Math.round(Math.min(1, Math.max(0, c)) * MAX_VALUE));
    const j0 = Math.max(0, Math.floor(columnOf(x0, width)));
    const j1 = Math.min(width - 1, Math.ceil(columnOf(x1, width)));
    const i0 = Math.max(0, Math.floor(rowOf(y1, height)));
    const i1 = Math.min(height - 1, Math.ceil(rowOf(y0, height)));
    for (let i = i0; i <= i1; i++) {
      const py = centreY(i, height);
      for (let j = j0; j <= j1; j++) {
        const p = i * width + j;
        const c = fn(centreX(j, width), py);
        if (c <= this.coverage[p]) continue;
        this.coverage[p] = c;
        const a = opacity * c;
        for (let k = 0; k < 3; k++) {
          const b = this.base[p * 3 + k];
          texels[p * 3 + k] = Math.round(b + (target[k] - b) * a);
        }
      }
    }
  }
}

/** Separable Gaussian blur of the whole bitmap (σ in texels), clamped at the edges. */
export function blurNdf(ndf, sigma) {
  const { width, height, texels } = ndf;
  const reach = Math.max(1, Math.ceil(3 * sigma));
  const weights = Array.from({ length: 2 * reach + 1 }, (_, k) => Math.exp(-((k - reach) ** 2) / (2 * sigma * sigma)));
  const total = weights.reduce((a, b) => a + b, 0);
  const pass = (src, horizontal) => {
    const out = new Float64Array(src.length);
    for (let i = 0; i < height; i++) {
      for (let j = 0; j < width; j++) {
        for (let c = 0; c < 3; c++) {
          let sum = 0;
          for (let k = -reach; k <= reach; k++) {
            const ii = horizontal ? i : Math.min(height - 1, Math.max(0, i + k));
            const jj = horizontal ? Math.min(width - 1, Math.max(0, j + k)) : j;
            sum += src[(ii * width + jj) * 3 + c] * weights[k + reach];
          }
          out[(i * width + j) * 3 + c] = sum / total;
        }
      }
    }
    return out;
  };
  const blurred = pass(pass(texels, true), false);
  for (let k = 0; k < texels.length; k++) texels[k] = Math.round(blurred[k]);
}

/** Set every texel to 0. */
export const clearNdf = (ndf) => ndf.texels.fill(0);
