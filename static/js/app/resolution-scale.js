/**
 * Interactive level of detail: the resolution scale at which a frame drawn while the user
 * drags holds the frame budget, from what the frames completed so far cost per pixel. A
 * frame's cost is taken as proportional to its pixels, s = √(budget / (ms per pixel × pixels));
 * fixed costs make one estimate short, and each measured frame corrects the next, so the
 * scale settles where the measured frame time meets the budget.
 */

import { clamp } from "../math.js";

export const DEFAULT_FRAME_BUDGET_MS = 50;
export const MIN_SCALE = 1 / 8;
const SCALE_STEP = 1 / 64;  // scales are rounded down to steps, so a steady drag keeps one drawing-buffer size

export class ResolutionScale {
  constructor() {
    this.msPerPixel = null;  // smoothed over frames (geometric mean with the previous estimate), so one late frame does not halve the scale
  }

  /** A frame of `pixels` pixels took `ms` to complete. */
  note(ms, pixels) {
    if (!(ms > 0 && pixels > 0)) return;
    const estimate = ms / pixels;
    this.msPerPixel = this.msPerPixel === null ? estimate : Math.sqrt(this.msPerPixel * estimate);
  }

  /** The scale (MIN_SCALE … 1) at which a frame of `pixels` full-resolution pixels should take at most `budgetMs`. */
  scale(pixels, budgetMs) {
    if (this.msPerPixel === null) return 1;
    const ideal = Math.sqrt(budgetMs / (this.msPerPixel * pixels));
    return clamp(Math.floor(ideal / SCALE_STEP) * SCALE_STEP, MIN_SCALE, 1);
  }
}
