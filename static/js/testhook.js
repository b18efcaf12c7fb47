/**
 * `window.ndfshade`: a small API for tests and benchmarks (documented in static/README.md).
 * It reads float pixels and sets state directly, so tests need not hunt pixels through the
 * UI; painting and undo are still tested through real mouse events on the page.
 */

import { toBase64 } from "./material.js";
import { measureTiers } from "./ui/trade-panel.js";
import { timeFrames } from "./gl/timer.js";
import { displayImage } from "./gl/display.js";
import { createFloatTarget, readFloatTarget } from "./gl/context.js";
import { makeVariant } from "./gl/variant.js";
import { PrefilteredBuilder } from "./env/prefiltered-builder.js";
import { MAP_SCALES } from "./env/prefiltered.js";
import { prefilterRequest } from "./app/prefiltered-view.js";
import { contentBox } from "./app/view-paint.js";

const nextFrame = () => new Promise((resolve) => requestAnimationFrame(() => resolve()));
const pause = (ms) => new Promise((resolve) => setTimeout(resolve, ms));
const FRAME_WAIT_MS = 10;

/**
 * A canvas size a test fixed before the page loaded (`window.ndfshadeCanvasSize = [w, h]` from an
 * init script), applied before the first frame: a slow first frame at the window's size (seconds
 * under an environment in software GL) would otherwise come before the test can shrink it.
 */
export function applyPresetCanvasSize(editor) {
  const preset = window.ndfshadeCanvasSize;
  if (Array.isArray(preset) && preset.length === 2) editor.fixedSize = [preset[0], preset[1]];
}

export function installTestHook(editor) {
  const hook = {
    version: 1,
    /**
     * Resolves once no mesh or environment is loading and a frame has been drawn with the
     * current state and is complete (its time shown), at full resolution unless a drag goes on;
     * progressive refinement may go on (its passes are not frames of a new state).
     */
    async idle() {
      for (let k = 0; k < 600; k++) {
        if (editor.meshLoad) await editor.meshLoad.promise;
        if (editor.envLoad) await editor.envLoad.promise;
        while (editor.frameInFlight()) await pause(FRAME_WAIT_MS);  // a slow frame in flight does not use up the tries
        await nextFrame();
        await nextFrame();
        if (editor.autoTier.pending) await editor.autoTier.decide();  // no waiting out the pause: decide now
        if (!editor.meshLoad && !editor.envLoad && !editor.framePending && !editor.ndfDirty && editor.renderer.mesh && !editor.autoTier.pending
          && !editor.masking.pending && !editor.frameInFlight() && (editor.drawn?.scale === 1 || editor.drag.active)) return editor.frameCount;
      }
      throw new Error("editor did not become idle");
    },
    /** Fix the canvas's pixel size (e.g. 1280×720 for benchmarks); null restores automatic sizing. */
    setCanvasSize(width, height) {
      editor.fixedSize = width ? [width, height] : null;
      editor.invalidate();
    },
    /** A snapshot of the state (plain JSON). */
    getState() {
      const n = editor.normalized;
      return structuredClone({
        params: editor.params, scene: editor.scene, view: editor.view, render: editor.render,
        ndf: { width: editor.ndf.width, height: editor.ndf.height },
        normalization: n ? { scale: n.scale, integral: n.integral, peak: n.peak, error: editor.ndfError } : null,
        isotropic: editor.isotropic, variant: editor.variant(), reasons: editor.selection().reasons, frameCount: editor.frameCount,
        canUndo: editor.history.canUndo, canRedo: editor.history.canRedo,
        meshVertexCount: editor.renderer.mesh?.vertexCount ?? 0,
        draftId: editor.draftId, openedFrom: editor.openedFrom, warnings: editor.advice.warnings, shareBlock: editor.advice.shareBlock,
      });
    },
    /**
     * Patch the state: { params, scene, view, render } (each a partial object).
     * @param {{ params?: object, scene?: object, view?: object, render?: object }} [patch]
     */
    setState({ params, scene, view, render } = {}) {
      if (params) Object.entries(params).forEach(([k, v]) => editor.setParam(k, v));
      if (scene) {
        if (scene.mesh?.builtin) editor.setBuiltinMesh(scene.mesh.builtin);
        const { mesh, lights, ...rest } = scene;
        editor.scene = { ...editor.scene, ...rest };
        if (lights) editor.setLights(lights);
      }
      if (view) editor.setView({ ...editor.view, ...view });
      if (render) editor.setRender(render);
      editor.changed();
    },
    loadPreset: (name, params) => editor.loadPreset(name, params),
    /** Float32 H×W×4 linear RGB + coverage of the current view (row 0 top), base64; `full`: no term eliminated. */
    renderFloat(width, height, tier, full = false) {
      const pixels = editor.renderFloat(width, height, tier ?? editor.tier(), full);
      return toBase64(new Uint8Array(pixels.buffer));
    },
    /**
     * { pixels (base64 float32 H×W×4, as renderFloat), ms }: the current view drawn with the
     * `prefiltered` environment method, its M and table built in the worker (ms: that build), as
     * ndfshade_core/render/gl.py builds them (the tangent axis turned into the environment's frame).
     */
    async renderFloatPrefiltered(width, height, tier) {
      editor.updateNdf();
      const spec = editor.frameSpec(tier ?? editor.tier());
      const variant = makeVariant({ ...spec.variant, envPrefiltered: true });
      const request = prefilterRequest({ ...spec, variant }, editor.renderer.ndfState);
      const builder = new PrefilteredBuilder();
      try {
        const built = await builder.build(request);
        editor.renderer.setPrefiltered(built);
        const target = createFloatTarget(editor.gl, width, height);
        try {
          editor.renderer.draw(target, { ...spec, variant });
          return { pixels: toBase64(new Uint8Array(readFloatTarget(editor.gl, target).buffer)), ms: built.ms };
        } finally {
          target.dispose();
        }
      } finally {
        builder.terminate();
      }
    },
    /**
     * { workerMs, gpuMs }: the prefiltered build of the current view, as after a stroke: its CPU part
     * in a fresh worker, and M's GPU passes (median of `passes` builds, each waited for by reading one
     * texel of every layer; a bench's measurement, never on the frame path).
     */
    async benchPrefilter(passes = 3) {
      editor.updateNdf();
      const spec = editor.frameSpec();
      const variant = makeVariant({ ...spec.variant, envPrefiltered: true });
      const builder = new PrefilteredBuilder();
      try {
        const built = await builder.build(prefilterRequest({ ...spec, variant }, editor.renderer.ndfState));
        const gl = editor.gl, framebuffer = gl.createFramebuffer(), previous = gl.getParameter(gl.FRAMEBUFFER_BINDING);
        const times = [];
        for (let k = 0; k <= passes; k++) {  // the first compiles the program: not counted
          const began = performance.now();
          const map = editor.renderer.drawPrefilteredMap(built);
          gl.bindFramebuffer(gl.FRAMEBUFFER, framebuffer);
          for (let layer = 0; layer < MAP_SCALES.length; layer++) {
            gl.framebufferTextureLayer(gl.FRAMEBUFFER, gl.COLOR_ATTACHMENT0, map, 0, layer);
            gl.readPixels(0, 0, 1, 1, gl.RGBA, gl.FLOAT, new Float32Array(4));
          }
          gl.bindFramebuffer(gl.FRAMEBUFFER, previous);
          if (k > 0) times.push(performance.now() - began);
          gl.deleteTexture(map);
        }
        gl.deleteFramebuffer(framebuffer);
        times.sort((a, b) => a - b);
        return { workerMs: built.ms, gpuMs: times[Math.floor(times.length / 2)] };
      } finally {
        builder.terminate();
      }
    },
    /** The canvas's displayed 8-bit RGBA pixels (row 0 top), base64; draws a frame first. */
    readCanvas() {
      const gl = editor.gl;
      editor.frame();
      const { width, height } = editor.canvas;
      const bottomUp = new Uint8Array(width * height * 4);
      gl.bindFramebuffer(gl.FRAMEBUFFER, null);
      gl.readPixels(0, 0, width, height, gl.RGBA, gl.UNSIGNED_BYTE, bottomUp);
      const out = new Uint8Array(bottomUp.length);
      for (let i = 0; i < height; i++) out.set(bottomUp.subarray((height - 1 - i) * width * 4, (height - i) * width * 4), i * width * 4);
      return { width, height, base64: toBase64(out) };
    },
    /** The NDF bitmap's 16-bit texels (H×W×3), base64. */
    ndfTexels: () => toBase64(new Uint8Array(editor.ndf.texels.slice().buffer)),
    /** Client coordinates of a disk point (x, y) on the paint canvas. */
    ndfToClient: (x, y) => editor.paintPanel.clientPoint(x, y),
    /** The lights the disk gives no marker (behind the point facing the viewer), as the disk's foot names them. */
    lightsWithoutMarker: () => [...(editor.paintPanel.lightsWithoutMarker ?? [])],
    /** The paint disk's labels as drawn: { text, left, top, right, bottom } in CSS pixels of the disk canvas. */
    diskLabels: () => structuredClone(editor.paintPanel.labelBoxes ?? []),
    sceneJson: (width, height) => editor.sceneJson(width, height),
    materialJson: () => editor.materialJson(),
    share: () => editor.share(),
    /** Save the draft now; resolves when it is stored (pending debounced saves included). */
    saveNow: () => editor.saveDraft(),
    measureTiers: () => measureTiers(editor),
    /** The analysis panel's last lobe ({ anglesDeg, incidence, perpendicular, fit, surface }), θh/θd image and fit answer ({ key, fits | error }). */
    analysis: () => structuredClone({ lobe: editor.analysisPanel.lobe, halfDiff: editor.analysisPanel.halfDiff, fits: editor.analysisPanel.fits }),
    /** The auto tier's state: its choice (server JSON), the tier drawn, decisions asked for, whether one is pending. */
    autoTier: () => structuredClone({ choice: editor.autoTier.choice, tier: editor.tier(), requests: editor.autoTier.requests,
      pending: editor.autoTier.pending, error: editor.autoTier.error }),
    /** How long scene changes must pause before auto decides again (ms; 400 by default). */
    setAutoPause: (ms) => { editor.autoTier.pauseMs = ms; },
    /** The NDF masking's state: the masking shown ("ndf" | "vgroove"), whether its table is current, A/B flipped. */
    masking: () => ({ shown: editor.masking.shown(), ready: editor.masking.current() !== null, flipped: editor.masking.flipped,
      error: editor.masking.error }),
    /** [rows, columns] of the G1 table the view holds ([91, 1] by θ alone), or null. */
    maskingTableShape: () => {
      const table = editor.masking.current();
      return table === null ? null : [table.length, Array.isArray(table[0]) ? table[0].length : 1];
    },
    /** The view's prefiltered build: { builds (completed), drawable, current (the held build is the drawn lobe's), ms }. */
    prefilter: () => {
      const spec = editor.frameSpec();
      return { builds: editor.prefilter.builds, drawable: editor.prefilter.drawable(), current: editor.prefilter.isCurrent(spec),
        ms: editor.prefilter.lastMs, error: editor.prefilter.error };
    },
    /** Progressive refinement: { available, samples (a pixel, so far), passes, shown (the view shows the accumulation) }. */
    progressive: () => ({ available: editor.progressive.available, samples: editor.progressive.samples(),
      passes: editor.progressive.passes, shown: editor.progressive.shown(), refining: editor.progressive.spec !== null }),
    /** { samples, pixels }: the accumulated float image (base64 float32 H×W×4, row 0 top, as renderFloat), or null before a pass. */
    readAccumulated: () => {
      const { target, passes } = editor.progressive;
      if (!target || !passes) return null;
      return { samples: editor.progressive.samples(), pixels: toBase64(new Uint8Array(readFloatTarget(editor.gl, target).buffer)) };
    },
    /** Frames drawn so far (paint-latency measurements count these). */
    frameCount: () => editor.frameCount,
    /** The last completed frame's time in ms, as the overlay shows it (GPU or wall; null before one completed). */
    lastFrameMs: () => editor.timer.lastMs,
    /** The last frame drawn: { width, height, fullWidth, fullHeight, scale, tier, envSamples, envPrefiltered, ndfVersion }. */
    drawnFrame: () => structuredClone(editor.drawn),
    /**
     * Start recording frames as they complete ({ count, ms, scale, width, height, ndfVersion })
     * and the paint canvas's pointer moves during a stroke ({ version: the NDF edit it made,
     * completed: frames complete by then, points: its coalesced events }); `frameTrace()` returns both.
     */
    startFrameTrace() {
      const trace = { completions: [], moves: [] };
      editor.onFrameComplete((info, ms) => {
        trace.completions.push({ count: editor.framesCompleted, ms, scale: info.scale, width: info.width, height: info.height, ndfVersion: info.ndfVersion });
      });
      editor.paintPanel.canvas.addEventListener("pointermove", (event) => {  // after the panel's own listener: the edit is made
        if (editor.paintPanel.stroke) trace.moves.push({ version: editor.ndfVersion, completed: editor.framesCompleted, points: event.getCoalescedEvents().length });
      });
      hook.frameTrace = () => structuredClone(trace);
    },
    /** Median ms of a whole editor frame (the tier drawn straight to the canvas), each waited for. */
    benchFrame(tier, frames = 10) {
      const [width, height] = editor.canvasSize();
      const spec = editor.frameSpec(tier);
      return timeFrames(editor.gl, () => editor.renderer.drawToScreen(width, height, spec, editor.scene.exposure), frames);
    },
    /**
     * Start measuring paint latency: for every pointermove of a stroke on the paint canvas,
     * the number of display frames (requestAnimationFrame batches, told apart by their
     * timestamps) until and including the one that drew that NDF edit. 1 = the next frame.
     */
    startStrokeProbe() {
      const probe = { stamps: [], pending: [], latencies: [] };
      const now = () => document.timeline.currentTime;
      const tick = (stamp) => {
        probe.stamps.push(stamp);
        if (!probe.stopped) requestAnimationFrame(tick);
      };
      requestAnimationFrame(tick);
      editor.paintPanel.canvas.addEventListener("pointermove", () => {
        if (editor.paintPanel.stroke) probe.pending.push({ time: now(), version: editor.ndfVersion });
      });
      editor.onFrame(() => {
        const drawn = now();
        probe.pending = probe.pending.filter((p) => {
          if (editor.drawnNdfVersion < p.version) return true;
          probe.latencies.push(probe.stamps.filter((t) => t > p.time && t < drawn).length + 1);
          return false;
        });
      });
      hook.strokeLatencies = () => [...probe.latencies];
      hook.stopStrokeProbe = () => { probe.stopped = true; };
    },
    /**
     * 8-bit RGBA (base64) of a linear Float32 H×W×4 image (base64, row 0 top) through
     * display.glsl's tone map after ×2^exposure: the pass the server runs for its PNGs.
     */
    displayImage(base64, width, height, toneMap, exposure = 0) {
      const bytes = Uint8Array.from(atob(base64), (c) => c.charCodeAt(0));
      const rgba = new Float32Array(bytes.buffer);
      return toBase64(displayImage(editor.gl, editor.renderer.chunks, rgba, width, height, toneMap, exposure));
    },
    /** Client coordinates of the centre of canvas pixel (column j, row i from the top). */
    viewToClient(j, i) {
      const { left, top, scale } = contentBox(editor.canvas, ...editor.canvasSize());
      return { x: left + (j + 0.5) * scale, y: top + (i + 0.5) * scale };
    },
  };
  window.ndfshade = hook;
  window.dispatchEvent(new Event("ndfshade-ready"));
}
