/**
 * The view's `prefiltered` environment method: keeps the renderer's split-sum build (M and the
 * directional table, env/prefiltered.js) in step with the NDF, the environment, its rotation and
 * the terms: its CPU part off the main thread (env/prefiltered-builder.js), M drawn on the GPU
 * (Renderer.drawPrefilteredMap). Frames never wait for it: until the first build for an environment
 * arrives they draw `sampled` at a small N, and while a newer NDF is being built they keep the last
 * build (the lights already show the new lobe). While the user drags (a stroke, a slider, a turn of
 * the environment) a held build is kept and the next one asked for when the drag ends, so the
 * GPU's passes over M (~0.1-0.6 s each in software GL) never compete with the drag's frames.
 */

import { PrefilteredBuilder } from "../env/prefiltered-builder.js";

/** N of the `sampled` frames drawn until the first build for an environment arrives. */
export const INTERIM_ENV_SAMPLES = 16;

/**
 * The worker's request for a frame spec (editor.frameSpec) and the NDF the renderer holds: the
 * tangent axis turned into the environment's frame, as ndfshade_core/render/gl.py turns it.
 */
export function prefilterRequest(spec, ndfState) {
  const { variant } = spec;
  const angle = -(spec.environment.rotationDeg * Math.PI) / 180;
  const [ax, ay, az] = spec.material.tangentAxis;
  return {
    ndf: { data: ndfState.normalized.data, width: ndfState.width, height: ndfState.height },
    tangentAxis: variant.anisotropic
      ? [Math.cos(angle) * ax + Math.sin(angle) * az, ay, -Math.sin(angle) * ax + Math.cos(angle) * az] : null,
    terms: { shadowing: variant.shadowing, specularConvention: variant.specularMicrofacet ? "microfacet" : "seed",
      masking: spec.masking ?? null, dropS: variant.tier === "ndf" },
  };
}

/** What a build depends on, compared by identity (the NDF, environment and G1 table objects) and value. */
function buildKey(request, environment) {
  const { terms, tangentAxis } = request;
  return [environment, request.ndf.data, terms.masking, JSON.stringify([tangentAxis, terms.shadowing,
    terms.specularConvention, terms.dropS])];
}

const sameKey = (a, b) => Boolean(a && b) && a.length === b.length && a.every((x, i) => x === b[i]);

export class PrefilteredView {
  constructor(editor, makeBuilder = () => new PrefilteredBuilder()) {
    this.editor = editor;
    this.makeBuilder = makeBuilder;
    this.builder = null;
    this.builtKey = null;      // the key of what the renderer holds
    this.inFlight = false;     // a build is in the worker
    this.failedKey = null;     // the key of a build that failed (not asked again)
    this.builds = 0;           // builds completed (tests, the tier line)
    this.lastMs = null;        // the last build's time in the worker
    this.deferred = false;     // a build waits for the drag to end
    this.error = null;
  }

  /** True when the view draws the prefiltered method: it is chosen and the renderer holds a build for the shown environment. */
  drawable() {
    const { editor } = this, { renderer } = editor;
    return editor.render.envMethod === "prefiltered" && editor.environmentShown() && renderer.prefiltered !== null
      && this.builtKey?.[0] === renderer.environment;
  }

  /** True when `spec` lights a specular term by an environment and the method is `prefiltered`. */
  wanted(spec) {
    return this.editor.render.envMethod === "prefiltered" && Boolean(spec.environment) && spec.variant.environment
      && (spec.variant.envSamples > 0 || spec.variant.envPrefiltered);
  }

  /** True when the held build is the one `spec` needs (not a stale lobe). */
  isCurrent(spec) {
    const renderer = this.editor.renderer;
    return spec.variant.envPrefiltered && sameKey(this.builtKey, buildKey(prefilterRequest(spec, renderer.ndfState), renderer.environment));
  }

  /**
   * Ask for a build when `spec` needs one the renderer does not hold. One build at a time: a
   * stroke's edits meanwhile are built together once it is done (its result is drawn at once, the
   * next frame asks again), so the worker never works through a queue of superseded lobes.
   */
  ensure(spec) {
    if (!this.wanted(spec) || this.inFlight) return;
    const renderer = this.editor.renderer;
    const request = prefilterRequest(spec, renderer.ndfState);
    const key = buildKey(request, renderer.environment);
    this.deferred = false;
    if (sameKey(key, this.builtKey) || sameKey(key, this.failedKey)) return;
    if (this.editor.drag.active && this.builtKey?.[0] === renderer.environment) {
      this.deferred = true;  // the drag's frames keep the held build; its end draws a frame that asks again
      return;
    }
    this.inFlight = true;
    this.builder ??= this.makeBuilder();
    this.builder.build(request).then((built) => {
      this.inFlight = false;
      if (built && renderer.environment === key[0]) {  // else the environment changed meanwhile: its own build follows
        renderer.setPrefiltered(built);
        this.builtKey = key;
        this.builds += 1;
        this.lastMs = built.ms;
        this.error = null;
      }
      this.editor.invalidate();
    }, (error) => {
      this.inFlight = false;
      this.failedKey = key;
      this.error = error.message;
      this.editor.showError(`The prefiltered environment could not be built: ${error.message}`);
    });
  }

  /** The tier line's words for how `variant` lights the environment. */
  describe(variant, spec) {
    if (variant.envPrefiltered) {
      const time = this.lastMs === null ? "" : `, built in ${Math.round(this.lastMs)} ms`;
      if (this.isCurrent(spec)) return `environment prefiltered (split sum${time})`;
      return this.deferred ? "environment prefiltered (rebuilt for the new lobe when the drag ends)"
        : "environment prefiltered (rebuilding for the new lobe…)";
    }
    if (variant.envSamples <= 0) return "";
    return this.wanted(spec) ? `environment sampled with N = ${variant.envSamples} until the prefilter is built`
      : `environment sampled with N = ${variant.envSamples}`;
  }
}
