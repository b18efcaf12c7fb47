/**
 * Progressive refinement of the view under an environment: while nothing changes, one pass of
 * PASS_SAMPLES importance samples per animation frame, each with the Hammersley set rotated
 * anew (R2 offsets), blended into a float target as the running mean, so the view converges
 * toward the reference; shown once it holds SHOW_AFTER samples (before that the prefiltered
 * frame is better than a few samples). Any frame of a changed state starts it again.
 */

import { createFloatTarget } from "../gl/context.js";

export const PASS_SAMPLES = 8;
export const MAX_PASSES = 128;     // 1 024 samples a pixel: the sampled method's N = 1024
export const SHOW_AFTER = 64;      // samples in all before the accumulation replaces the frame
const PLASTIC = 1.324717957244746; // the R2 sequence's generator (Roberts 2018): offsets that fill the square evenly

/** The sample set's offset of pass `k` (0-based): frac(k / g, k / g²). */
export function passOffset(k) {
  return [(k / PLASTIC) % 1, (k / (PLASTIC * PLASTIC)) % 1];
}

export class Progressive {
  constructor(editor) {
    this.editor = editor;
    this.available = Boolean(editor.gl.getExtension("EXT_float_blend"));  // blending into float targets
    this.target = null;
    this.spec = null;      // the frame refined: the last full-resolution frame's spec
    this.passes = 0;
    this.scheduled = false;
  }

  /** Samples a pixel accumulated so far. */
  samples() { return this.passes * PASS_SAMPLES; }

  /** True when the view shows the accumulation (not the frame it started from). */
  shown() { return this.spec !== null && this.samples() >= SHOW_AFTER; }

  /** A frame was drawn: refine it from scratch when it is full resolution and lit by an environment, else stop. */
  restart(spec, width, height, fullResolution) {
    this.passes = 0;
    const lit = spec.environment && spec.variant.environment && (spec.variant.envSamples > 0 || spec.variant.envPrefiltered);
    this.spec = this.available && fullResolution && lit && this.editor.render.progressive ? spec : null;
    if (this.spec && (this.target?.width !== width || this.target?.height !== height)) {
      this.target?.dispose();
      this.target = createFloatTarget(this.editor.gl, width, height);
    }
  }

  /** Ask for the next pass on an animation frame (the editor calls this when no frame is in flight). */
  schedule() {
    if (this.scheduled || !this.spec || this.passes >= MAX_PASSES) return;
    this.scheduled = true;
    requestAnimationFrame(() => {
      this.scheduled = false;
      this.step();
    });
  }

  /** One pass, unless a frame is due or in flight (an edit, a drag): those come first and start it again. */
  step() {
    const editor = this.editor;
    if (!this.spec || editor.framePending || editor.timer.pending || editor.drag.active || this.passes >= MAX_PASSES) return;
    const gl = editor.gl, renderer = editor.renderer;
    if (this.passes === 0) {
      gl.bindFramebuffer(gl.FRAMEBUFFER, this.target.framebuffer);
      gl.clearColor(0, 0, 0, 0);
      gl.clear(gl.COLOR_BUFFER_BIT);
    }
    this.passes += 1;
    const frame = { ...this.spec, variant: { ...this.spec.variant, envSamples: PASS_SAMPLES, envPrefiltered: false } };
    const show = this.shown();
    editor.timer.measure(() => {
      renderer.accumulate(this.target, frame, { offset: passOffset(this.passes - 1), samples: this.samples(), weight: 1 / this.passes });
      if (show) renderer.showAccumulated(this.target, this.spec, editor.scene.exposure);
    }, { ...editor.drawn, progressive: this.samples(), shown: show });
    editor.watchFrames();
  }
}
