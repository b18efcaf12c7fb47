/**
 * The editor: owns the material (parameters + NDF bitmap + diffuse texture), scene, view
 * and render options; turns them into frames on demand (one requestAnimationFrame per
 * change, so a paint stroke shows on the next frame), never waiting for one: a frame is
 * drawn only once the previous one is complete (its fence polled, gl/timer.js), so input
 * arriving meanwhile is merged into the next frame; while the user drags, frames are drawn
 * at the resolution scale that holds the frame budget (app/resolution-scale.js) and the
 * full-resolution frame follows when the drag ends; loads meshes with exactly the
 * attributes the current shader variant reads; records every material and scene edit for
 * undo; saves the work as a draft in IndexedDB (`drafts.js`).
 */

import * as api from "../api.js";
import { byId, fmt } from "../ui/dom.js";
import { meshPartName } from "../ui/mesh-files.js";
import { createFloatTarget, readFloatTarget } from "../gl/context.js";
import { variantAttributes } from "../gl/variant.js";
import { selectTerms, stateVariant } from "./view-variant.js";
import { FrameTimer } from "../gl/timer.js";
import { BusyIndicator } from "../ui/busy.js";
import { DragWatch } from "../ui/drag-watch.js";
import { ResolutionScale } from "./resolution-scale.js";
import { normalizeNdf } from "../ndf/normalize.js";
import { isIsotropic } from "../ndf/symmetry.js";
import { rawTexels, ndfFromRaw, blankNdf, cloneNdf } from "../ndf/paint.js";
import { sampleBilinear } from "../ndf/sampling.js";
import { History } from "../ndf/history.js";
import { PRESETS } from "../ndf/presets.js";
import { DEFAULT_PARAMETERS, dataUriBytes, decodeDiffuseImage, decodeNdfBitmap, encodeNdfPng, imageType, materialFromJson, materialToJson, toBase64 } from "../material.js";
import { BUILTIN_MESHES, CLOSED_BUILTINS, DEFAULT_ENV_SAMPLES, checkViewState, defaultRender, defaultScene, encodeViewFragment, framingView, sceneJson, viewCamera } from "./state.js";
import { claimDraft, getDraft, newDraftId, putDraft, releaseDraft, setTabDraftId } from "./drafts.js";
import { ndfWarnings } from "./ndf-warnings.js";
import { AutoTier } from "./auto-tier.js";
import { NdfMasking } from "./masking.js";
import { isByAzimuth } from "../gl/masking-table.js";
import { INTERIM_ENV_SAMPLES, PrefilteredView } from "./prefiltered-view.js";
import { Progressive } from "./progressive.js";
import { FileNames } from "./file-names.js";

/** The autosaved session of earlier versions (one localStorage slot); imported once as a draft. */
export const LEGACY_SESSION_KEY = "ndfshade.session/1";
const SAVE_DELAY_MS = 400;
const DRAFT_FORMAT = "ndfshade.draft/1";
const FRAME_POLL_MS = 4;  // how often an incomplete frame's fence is looked at
/** Whether two plain values (numbers, arrays, small objects) are equal: an edit to the same value is no undo step. */
const same = (a, b) => JSON.stringify(a) === JSON.stringify(b);

export class Editor {
  constructor({ gl, timerExt, canvas, renderer }) {
    this.gl = gl;
    this.canvas = canvas;
    this.renderer = renderer;
    this.timer = new FrameTimer(gl, timerExt);
    this.busy = new BusyIndicator(byId("busy"));
    this.frameWatch = null;   // the timeout polling the frames in flight
    this.afterFrames = null;  // what runs once no frame is in flight (the next frame's request)
    this.drawn = null;        // the last frame drawn: { width, height, fullWidth, fullHeight, scale, tier, envSamples, envPrefiltered, ndfVersion }
    this.framesCompleted = 0;
    this.completedListeners = [];
    this.resolution = new ResolutionScale();
    this.drag = new DragWatch(window, () => { if (this.drawn && (this.drawn.scale < 1 || this.prefilter.deferred)) this.invalidate(); });
    this.params = structuredClone(DEFAULT_PARAMETERS);
    this.ndf = blankNdf(256);
    this.diffuse = null;
    this.diffuseImage = null;
    this.scene = defaultScene(null);
    this.view = null;
    this.render = defaultRender();
    this.history = new History();
    this.normalized = null;
    this.ndfError = null;
    this.isotropic = true;
    this.ndfDirty = true;
    this.ndfVersion = 0;
    this.uploadedNdfVersion = 0;
    this.drawnNdfVersion = 0;
    this.fixedSize = null;
    this.frameCount = 0;
    this.framePending = false;
    this.meshKeyLoaded = null;
    this.meshLoad = null;
    this.keepViewOnMeshLoad = false;
    this.saveTimer = null;
    this.listeners = [];
    this.openedFrom = null;
    this.shareNote = null;  // what the last share did differently (no parent), for the status line
    this.draftId = null;
    this.ndfSnap = null;
    this.advice = { warnings: [], shareBlock: null };
    this.uploadedMeshes = new Map();
    this.fileNames = new FileNames();
    this.statusCause = null;
    this.savePromise = Promise.resolve();
    this.savesHeld = false;  // true while a draft is being opened: the state is not yet that draft's
    this.meshesWithoutUv = new Set();
    this.failedLoadKey = null;
    this.autoTier = new AutoTier(this);
    this.masking = new NdfMasking(this);
    this.prefilter = new PrefilteredView(this);
    this.progressive = new Progressive(this);
  }

  /** True while a frame of the view (not a refinement pass, app/progressive.js) is on the GPU. */
  frameInFlight() { return this.timer.frames.some((frame) => !frame.info?.progressive); }

  /** Register fn(editor) called after every frame (panels refresh readouts there). */
  onFrame(fn) { this.listeners.push(fn); }

  /** Register fn(info, ms) called as each frame is seen complete (info as in `drawn`; ms null when unknown). */
  onFrameComplete(fn) { this.completedListeners.push(fn); }

  // ---- messages ----
  showError(message) {
    byId("error-text").textContent = message;
    byId("error").hidden = false;
  }

  clearError() { byId("error").hidden = true; }

  /**
   * One line of status (cut short with an ellipsis where the bar has no room; the whole text is
   * its tooltip). `cause` names what the line reports (an upload, the environment's load), so
   * `endStatus(cause)` takes it away when that ends, and no line outlives its cause.
   */
  status(message, cause = null) {
    const status = byId("status");
    status.textContent = message;
    status.title = message;
    this.statusCause = cause;
  }

  /** Clear the status line if it still reports `cause`. */
  endStatus(cause) {
    if (this.statusCause === cause) this.status("");
  }

  /** What the artist calls the environment `e`: the builtin's name or the uploaded file's. */
  environmentName(e) { return e.builtin ?? this.fileNames.name(e.image, "uploaded environment"); }

  // ---- derived state ----
  camera() {
    return viewCamera(this.view ?? framingView({ centre: [0, 0, 0], radius: 1 }));
  }

  /** The GL tier the view draws: the render tier, or what `auto` chose for this scene (app/auto-tier.js). */
  tier() { return this.render.tier === "auto" ? this.autoTier.tier() : this.render.tier; }

  /** The shader variant the current state needs (tier override for the trade panel/tests). */
  variant(tier = this.tier()) { return this.selection(tier).variant; }

  /** `fullVariant` less the terms that are exact no-ops here: { variant, lights, reasons } (gl/variant.js `eliminate`). */
  selection(tier = this.tier()) {
    const environmentIntensity = this.environmentShown() ? this.scene.environment.intensity : 0;
    return selectTerms(this.fullVariant(tier), this.params, this.scene, environmentIntensity);
  }

  /**
   * The variant of the current switches with every term and light kept. Under the `prefiltered`
   * method it reads the renderer's build, or until one arrives samples the environment at
   * INTERIM_ENV_SAMPLES (app/prefiltered-view.js).
   */
  fullVariant(tier = this.tier()) {
    const diffuseTexture = Boolean(this.diffuseImage) && !this.meshesWithoutUv.has(this.meshKey());
    const masking = this.masking.current();
    const chosen = this.render.envSamples === "auto" ? (this.autoTier.envSamples() ?? DEFAULT_ENV_SAMPLES)
      : (this.render.envSamples ?? DEFAULT_ENV_SAMPLES);
    const prefiltered = this.render.envMethod === "prefiltered";
    return stateVariant({ tier, params: this.params, scene: this.scene, render: this.render, isotropic: this.isotropic,
      diffuseTexture, ndfMasking: masking !== null, maskingByAzimuth: isByAzimuth(masking), environment: this.environmentShown(),
      envSamples: prefiltered ? Math.min(chosen, INTERIM_ENV_SAMPLES) : chosen, envPrefiltered: this.prefilter.drawable() });
  }

  // ---- environment ----
  /** The key of the scene environment's radiance source, or null without one. */
  environmentKey() {
    const e = this.scene.environment;
    return e ? (e.builtin ? `builtin:${e.builtin}` : e.image) : null;
  }

  /** True when the scene has an environment and the renderer holds its radiance. */
  environmentShown() {
    return Boolean(this.scene.environment) && this.environmentLoaded === this.environmentKey();
  }

  /** Fetch and upload the scene environment's radiance when its source changed (frames draw without it meanwhile). */
  ensureEnvironment() {
    const key = this.environmentKey();
    if (key === this.environmentLoaded || this.envLoad?.key === key || this.failedEnvironmentKey === key) return;
    if (!key) {
      this.renderer.setEnvironment(null);
      this.environmentLoaded = null;
      return;
    }
    const e = this.scene.environment;
    this.status(`loading environment ${this.environmentName(e)}…`, "environment");
    const promise = (e.builtin ? api.fetchBuiltinEnvironment(e.builtin) : api.fetchEnvironment(e.image.slice("env:".length)))
      .then(({ width, height, radiance }) => {
        if (this.envLoad?.key !== key) return;
        this.renderer.setEnvironment(radiance, width, height);
        this.environmentLoaded = key;
        this.envLoad = null;
        this.status(`environment ${this.environmentName(e)}: ${width}×${height}`, "environment");
        this.invalidate();
      })
      .catch((error) => {
        if (this.envLoad?.key === key) this.envLoad = null;
        this.failedEnvironmentKey = key;
        this.endStatus("environment");
        this.showError(error.message);
      });
    this.envLoad = { key, promise };
  }

  /** Set the scene's environment (null: none), recorded for undo; `control` names what changed it
   * (`environment:source`, `:intensity`, …), so only a run of one control's edits is one undo step
   * (a gesture records its first change only: it is one step however long it takes). */
  setEnvironment(environment, control = "environment:source", { record = true } = {}) {
    if (record && !same(this.scene.environment, environment)) this.record(control);
    this.scene = { ...this.scene, environment };
    this.failedEnvironmentKey = null;
    if (!environment) this.endStatus("environment");
    this.changed();
  }

  /**
   * Back faces may be culled when that cannot change the image: a closed, outward-facing
   * mesh seen from outside its bounding sphere, where the first surface along every ray is
   * front-facing (the reference renders back faces; here they are never visible).
   */
  canCullBackFaces(camera) {
    const mesh = this.renderer.mesh;
    if (!mesh || !CLOSED_BUILTINS.has(this.scene.mesh.builtin) || this.meshKeyLoaded !== this.meshKey()) return false;
    const { centre, radius } = mesh.bounds;
    return Math.hypot(...camera.eye.map((c, i) => c - centre[i])) > radius * 1.0001;
  }

  frameSpec(tier) {
    const camera = this.camera();
    const selection = this.selection(tier);
    return {
      variant: selection.variant,
      cullBackFaces: this.canCullBackFaces(camera),
      camera,
      lights: selection.lights.map((i) => this.scene.lights[i]),
      material: this.params,
      background: this.scene.background,
      toneMap: this.render.toneMap,
      masking: this.masking.current(),
      environment: this.environmentShown() ? this.scene.environment : null,
    };
  }

  // ---- frames ----
  /** Draw a frame soon: on the next animation frame, or the first one after the frame in flight completes. */
  invalidate() {
    if (this.framePending) return;
    this.framePending = true;
    const request = () => requestAnimationFrame(() => {
      this.framePending = false;
      this.frame();
    });
    if (this.timer.pending) this.afterFrames = request;
    else request();
  }

  /**
   * Poll the frames in flight until none is: learn each one's cost per pixel, show its time,
   * keep the busy indicator current, then run `afterFrames`.
   */
  watchFrames() {
    if (this.frameWatch !== null) return;
    const tick = () => {
      this.frameWatch = null;
      const completed = this.timer.poll();
      for (const { info, ms } of completed) {
        if (info.progressive) continue;  // a refinement pass: not a frame of the view's cost or a test's trace
        this.resolution.note(ms, info.width * info.height);
        this.framesCompleted += 1;
        this.completedListeners.forEach((fn) => fn(info, ms));
      }
      if (completed.length) this.showFrameTime();
      this.busy.frame(this.timer.inFlightSince);
      if (this.timer.pending) {
        this.frameWatch = setTimeout(tick, FRAME_POLL_MS);
        return;
      }
      const next = this.afterFrames;
      this.afterFrames = null;
      if (next) next();
      else this.progressive.schedule();
    };
    this.frameWatch = setTimeout(tick, FRAME_POLL_MS);
  }

  /**
   * The frame-time overlay, of the last completed frame (the last drawn before one completed):
   * its size and resolution scale, its time, the tier and environment samples it drew with.
   */
  showFrameTime() {
    const { width, height, fullWidth, fullHeight, scale, tier, envSamples, envPrefiltered } = this.timer.lastInfo ?? this.drawn;
    const ms = this.timer.lastMs;
    const size = scale < 1 ? `${width}×${height} (scale ${fmt(scale, 2)} of ${fullWidth}×${fullHeight} while dragging)` : `${width}×${height}`;
    const method = envPrefiltered ? ", prefiltered" : envSamples > 0 ? `, N = ${envSamples}` : "";
    const drew = `${this.render.tier === "auto" ? "auto → " : ""}${tier}${method}`;
    const info = this.timer.lastInfo;
    const refined = info?.progressive ? ` · ${info.shown ? "refined" : "refining"}: ${info.progressive} samples` : "";
    byId("frame-time").textContent = ms === null ? size : `${size} · ${fmt(ms, 3)} ms (${this.timer.kind}) · ${drew}${refined}`;
  }

  /**
   * The tier line: what the view draws with `variant` — auto's choice and its error, or the
   * fixed tier — and under a sampled environment the N it really uses.
   */
  describeDrawn(variant, spec) {
    const environment = this.prefilter.describe(variant, spec);
    if (this.render.tier === "auto") {
      const sampled = this.render.envMethod === "prefiltered" ? 0 : variant.envSamples;  // auto's N is not drawn then
      return [this.autoTier.describe(sampled, variant.envPrefiltered), environment].filter(Boolean).join(" · ");
    }
    return environment ? `drawing ${variant.tier}, ${environment}` : "";
  }

  /** Normalize and upload the NDF if it changed; decide isotropy (tangents or not). */
  updateNdf() {
    if (!this.ndfDirty) return;
    this.ndfDirty = false;
    this.uploadedNdfVersion = this.ndfVersion;
    const { width, height } = this.ndf;
    try {
      this.normalized = normalizeNdf(rawTexels(this.ndf), width, height, this.params.normalize);
      this.ndfError = null;
      this.isotropic = isIsotropic(this.normalized.data, width, height);
    } catch (error) {
      this.normalized = { data: new Float64Array(width * height * 3), peak: 0, scale: [0, 0, 0], integral: [0, 0, 0] };
      this.ndfError = error.message;
    }
    this.advice = ndfWarnings(this.ndf, this.normalized, this.ndfError, this.params.normalize);
    this.renderer.setNdf(this.normalized, width, height);
  }

  canvasSize() {
    if (this.fixedSize) return this.fixedSize;
    const ratio = window.devicePixelRatio || 1;
    return [Math.max(1, Math.round(this.canvas.clientWidth * ratio)), Math.max(1, Math.round(this.canvas.clientHeight * ratio))];
  }

  /** The resolution scale of the next frame: 1, or while the user drags the one that holds the frame budget. */
  frameScale(pixels) {
    return this.drag.active ? this.resolution.scale(pixels, this.render.frameBudgetMs) : 1;
  }

  frame() {
    this.updateNdf();
    const [fullWidth, fullHeight] = this.canvasSize();
    const scale = this.frameScale(fullWidth * fullHeight);
    const width = Math.max(1, Math.round(fullWidth * scale));
    const height = Math.max(1, Math.round(fullHeight * scale));
    if (this.canvas.width !== width || this.canvas.height !== height) {
      this.canvas.width = width;
      this.canvas.height = height;
    }
    this.ensureEnvironment();
    const spec = this.frameSpec();
    if (!this.renderer.meshServes(spec.variant) || this.meshKeyLoaded !== this.meshKey()) this.ensureMesh();
    this.prefilter.ensure(spec);
    this.drawn = { width, height, fullWidth, fullHeight, scale, tier: spec.variant.tier, envSamples: spec.variant.envSamples,
      envPrefiltered: spec.variant.envPrefiltered, ndfVersion: this.uploadedNdfVersion };
    this.timer.measure(() => {
      this.renderer.drawToScreen(width, height, spec, this.scene.exposure);
    }, this.drawn);
    this.watchFrames();
    this.progressive.restart(spec, width, height, scale === 1);
    this.frameCount += 1;
    this.drawnNdfVersion = this.uploadedNdfVersion;
    this.showFrameTime();
    byId("masking-shown").textContent = this.masking.describe();
    byId("auto-choice").textContent = this.describeDrawn(spec.variant, spec);
    this.listeners.forEach((fn) => fn(this));
  }

  /**
   * Render the current state into a fresh float target and read it back (row 0 top); with
   * `full`, in the variant that keeps every term and light (for comparing eliminations).
   */
  renderFloat(width, height, tier = this.tier(), full = false) {
    this.updateNdf();
    const target = createFloatTarget(this.gl, width, height);
    const spec = this.frameSpec(tier);
    try {
      this.renderer.draw(target, full ? { ...spec, variant: this.fullVariant(tier), lights: this.scene.lights } : spec);
      return readFloatTarget(this.gl, target);
    } finally {
      target.dispose();
    }
  }

  // ---- meshes ----
  meshKey() {
    const m = this.scene.mesh;
    return m.id ? `id:${m.id}` : `builtin:${m.builtin}:${JSON.stringify(m.params)}`;
  }

  /** Load the scene's mesh with the attributes the variant reads (and the ones it has, and `more`). */
  ensureMesh(more = []) {
    const key = this.meshKey();
    const attributes = new Set([...variantAttributes(this.variant()), ...more]);
    if (this.meshKeyLoaded === key && this.renderer.mesh) this.renderer.mesh.attributes.forEach((a) => attributes.add(a));
    const wanted = [...attributes].filter((a) => a !== "position");
    const loadKey = `${key}|${wanted.sort().join(",")}|${this.params.tangentAxis.join(",")}`;
    if (this.meshLoad?.key === loadKey) return this.meshLoad.promise;
    if (this.failedLoadKey === loadKey) return Promise.resolve();
    const m = this.scene.mesh;
    this.status(`loading ${m.id ? m.name || "uploaded mesh" : m.builtin}…`, "mesh");
    const extra = wanted.includes("tangent") ? { tangent_axis: this.params.tangentAxis.join(",") } : {};
    const promise = (m.id ? api.fetchMesh(m.id, wanted, extra) : api.fetchBuiltinMesh(m.builtin, wanted, { ...m.params, ...extra }))
      .then((mesh) => {
        if (this.meshLoad?.key !== loadKey) return;
        const isNew = this.meshKeyLoaded !== key;
        this.renderer.setMesh(mesh);
        this.meshKeyLoaded = key;
        if (isNew && !this.keepViewOnMeshLoad) this.view = framingView(mesh.bounds, this.view?.yfovDeg ?? 30, this.aspect());
        this.keepViewOnMeshLoad = false;
        this.meshLoad = null;
        this.status(`${m.id ? m.name || "uploaded mesh" : m.builtin}: ${mesh.vertexCount} vertices, ${mesh.indexCount / 3} triangles`, "mesh");
        if (wanted.includes("uv") && !mesh.attributes.uv) {
          // The server leaves out attributes a mesh lacks (X-Absent-Attributes); as there, a mesh
          // without texture coordinates is drawn without the diffuse texture.
          this.meshesWithoutUv.add(key);
          this.status("this mesh has no texture coordinates, so the diffuse texture is not applied");
        }
        this.invalidate();
      })
      .catch((error) => {
        if (this.meshLoad?.key === loadKey) this.meshLoad = null;
        this.failedLoadKey = loadKey;
        this.endStatus("mesh");
        this.showError(`Mesh could not be loaded: ${error.message}`);
        if (m.id && this.meshKeyLoaded !== key) this.setBuiltinMesh("sphere", { record: false });
      });
    this.meshLoad = { key: loadKey, promise };
    return promise;
  }

  /** Width / height of the view (for framing a mesh so that it is never cropped). */
  aspect() {
    const [width, height] = this.canvasSize();
    return width / height;
  }

  /**
   * The view changed shape (window, phone rotation, the big paint disk): scale the camera
   * distance by what framing needs at the new shape, so the mesh stays as whole as it was.
   */
  refitView(previousAspect) {
    const bounds = this.renderer.mesh?.bounds;
    if (!this.view || !bounds) return;
    const needed = (a) => framingView(bounds, this.view.yfovDeg, a).distance;
    this.setView({ ...this.view, distance: (this.view.distance * needed(this.aspect())) / needed(previousAspect) });
  }

  setBuiltinMesh(name, { record = true } = {}) {
    if (record) this.record();
    this.failedLoadKey = null;
    this.scene = { ...this.scene, mesh: { builtin: name, params: { ...BUILTIN_MESHES[name] } } };
    this.changed();
  }

  /** Show an uploaded mesh again (the mesh menu lists every mesh uploaded here). */
  selectUploadedMesh(id) {
    if (this.scene.mesh.id === id) return;
    this.record();
    this.failedLoadKey = null;
    this.scene = { ...this.scene, mesh: { id, name: this.uploadedMeshes.get(id) ?? id } };
    this.changed();
  }

  /**
   * Upload a mesh through the server (with the upload options): `parts` are `{ name, file }`, the
   * mesh file and the files its glTF names (`ui/mesh-files.js`); a bad file leaves the current mesh in place.
   */
  async uploadMeshFiles(parts, options = {}) {
    const name = meshPartName(parts);
    this.status(`uploading ${name}${parts.length > 1 ? ` with ${parts.length - 1} more file(s)` : ""}…`);
    this.failedLoadKey = null;
    try {
      const info = await api.uploadMesh(parts, options);
      this.clearError();
      this.record();
      this.uploadedMeshes.set(info.id, name);
      this.scene = { ...this.scene, mesh: { id: info.id, name } };
      this.changed();
      await this.ensureMesh();
    } catch (error) {
      this.status("");
      this.showError(`Mesh upload failed (${name}): ${error.message}`);
    }
  }

  // ---- the edited document and its history ----
  /**
   * Everything an edit can change — material parameters, NDF bitmap, diffuse image, scene,
   * render options — as a snapshot that later edits never mutate (the bitmap is copied once
   * per version, so parameter edits share it).
   */
  snapshot() {
    if (this.ndfSnap?.version !== this.ndfVersion || this.ndfSnap.ndf.width !== this.ndf.width) this.ndfSnap = { version: this.ndfVersion, ndf: cloneNdf(this.ndf) };
    return { params: structuredClone(this.params), scene: structuredClone(this.scene), render: { ...this.render }, ndf: this.ndfSnap.ndf, diffuse: this.diffuse };
  }

  /** Remember the state before an edit (`key` merges consecutive edits of one control). */
  record(key = null) {
    this.history.record(this.snapshot(), key);
  }

  /** Show a snapshot (undo, redo, a draft): the mesh reloads only if it changed. */
  async applySnapshot(doc) {
    this.params = structuredClone(doc.params);
    this.scene = { environment: null, ...structuredClone(doc.scene) };
    this.render = { ...defaultRender(), ...doc.render };  // drafts of earlier versions lack newer options
    this.ndf = cloneNdf(doc.ndf);
    this.failedLoadKey = null;
    if (doc.scene.mesh.id && doc.scene.mesh.name) this.uploadedMeshes.set(doc.scene.mesh.id, doc.scene.mesh.name);
    if (doc.diffuse !== this.diffuse) await this.setDiffuse(doc.diffuse, { record: false });
    this.ndfChanged();
    this.changed();
  }

  undo() {
    const previous = this.history.undo(this.snapshot());
    if (previous) this.applySnapshot(previous);
  }

  redo() {
    const next = this.history.redo(this.snapshot());
    if (next) this.applySnapshot(next);
  }

  /** Take back the edit just begun without a redo step (a touch that became a pinch). */
  cancelEdit() {
    const previous = this.history.drop();
    if (previous) this.applySnapshot(previous);
  }

  // ---- NDF edits ----
  beginNdfEdit() { this.record(); }

  /** The bitmap changed (during a stroke: redraw next frame; final: also save). */
  ndfChanged({ final = false } = {}) {
    this.ndfDirty = true;
    this.ndfVersion += 1;
    this.showNdfSize();
    this.paintPanel?.scheduleDraw();
    this.invalidate();
    if (final) this.changed();
  }

  /** One undoable edit: fn(ndf) changes the bitmap in place. */
  editNdf(fn) {
    this.beginNdfEdit();
    fn(this.ndf);
    this.ndfChanged({ final: true });
  }

  /** Replace the bitmap as one undoable edit. */
  replaceNdf(ndf) {
    this.beginNdfEdit();
    this.ndf = ndf;
    this.ndfChanged({ final: true });
  }

  /** Show the bitmap's size in the size selector (adding an entry for an imported size). */
  showNdfSize() {
    const select = byId("ndf-size");
    const label = this.ndf.width === this.ndf.height ? String(this.ndf.width) : `${this.ndf.width}×${this.ndf.height}`;
    if (![...select.options].some((o) => o.value === label)) select.append(new Option(label, label));
    select.value = label;
  }

  loadPreset(name, params = {}) {
    const size = this.ndf.width;
    this.replaceNdf(ndfFromRaw(PRESETS[name].make(size, params), size, size));
  }

  /** Resample the bitmap to size² (bilinear, as the renderers filter). */
  resizeNdf(size) {
    const { width, height } = this.ndf;
    if (size === width && size === height) return;
    const source = rawTexels(this.ndf);
    const out = new Float64Array(size * size * 3);
    const texel = new Float64Array(3);
    for (let i = 0; i < size; i++) {
      for (let j = 0; j < size; j++) {
        sampleBilinear(source, width, height, 3, (2 * j + 1) / size - 1, 1 - (2 * i + 1) / size, texel);
        out.set(texel, (i * size + j) * 3);
      }
    }
    this.replaceNdf(ndfFromRaw(out, size, size, false));
  }

  async importNdf(file) {
    try {
      const ndf = await decodeNdfBitmap(new Uint8Array(await file.arrayBuffer()));
      this.clearError();
      this.replaceNdf(ndf);
    } catch (error) {
      this.showError(`NDF image ${file.name} could not be read: ${error.message}`);
    }
  }

  /**
   * Paint by example from a photo of a sphere (POST /api/jobs/infer with `sphere`, the status line
   * following the solve's steps): the circle [cx, cy, r]
   * in the photo's pixels, the lights as set, taken in the front view's frame (x right, y up, z to
   * the camera). The recovered NDF replaces the painting and ks takes the server's (what the NDF's
   * normalization took out), one undo step each; the readout under the row reports the solve.
   */
  async inferFromPhoto(file, circle) {
    this.status(`inferring the NDF from ${file.name}…`, "infer");
    try {
      const bytes = new Uint8Array(await file.arrayBuffer());
      const scene = this.sceneJson(64, 64);
      delete scene.environment;
      const answer = await api.inferNdfJob({
        scene,
        material: await this.materialJson(),
        image: `data:application/octet-stream;base64,${toBase64(bytes)}`,
        sphere: circle,
        size: Math.min(this.ndf.width, 128),
      }, (job) => this.status(`inferring the NDF from ${file.name}: ${job.phrase}…`, "infer"));
      this.clearError();
      this.setParam("ks", answer.material.ks);
      this.replaceNdf(await decodeNdfBitmap(dataUriBytes(answer.material.ndf.image, "ndf.image")));
      const r = answer.report;
      this.endStatus("infer");
      const readout = byId("infer-readout");
      readout.textContent = `inferred from ${file.name}: ${r.pixels_used} pixels, ${fmt(100 * r.disk_fraction_constrained, 2)}% of the disk seen, ${r.texels_filled} texels filled by the prior, re-render ${fmt(r.psnr_db, 3)} dB`;
      readout.hidden = false;
    } catch (error) {
      this.endStatus("infer");
      this.showError(`NDF could not be inferred from ${file.name}: ${error.message}`);
    }
  }

  async exportNdf() {
    const bytes = await encodeNdfPng(this.ndf);
    const link = document.createElement("a");
    link.href = URL.createObjectURL(new Blob([bytes], { type: "image/png" }));
    link.download = `${this.params.name.replace(/[^\w.-]+/g, "_") || "ndf"}.png`;
    link.click();
    setTimeout(() => URL.revokeObjectURL(link.href), 10000);
  }

  // ---- parameters, lights, render options ----
  setParam(key, value, { record = true } = {}) {
    if (record && !same(this.params[key], value)) this.record(`param:${key}`);
    this.params = { ...this.params, [key]: value };
    if (key === "normalize") this.ndfDirty = true;
    this.changed();
  }

  /** Replace the lights; `key` names the control so a drag is one undo step. */
  setLights(lights, rebuild = true, key = null) {
    if (!same(this.scene.lights, lights)) this.record(key);
    this.scene = { ...this.scene, lights };
    this.changed({ rebuildLights: rebuild });
  }

  setRender(patch) {
    if (Object.entries(patch).some(([k, v]) => !same(this.render[k], v))) this.record(`render:${Object.keys(patch).join(",")}`);
    this.render = { ...this.render, ...patch };
    this.changed();
  }

  setExposure(exposure) {
    if (exposure !== this.scene.exposure) this.record("exposure");
    this.scene = { ...this.scene, exposure };
    this.changed();
  }

  setView(view) {
    this.view = view;
    this.invalidate();
    this.scheduleSave();
    this.lightsPanel?.drawGizmos();
    this.paintPanel?.compose();
  }

  /** A PNG or JPEG file as the diffuse texture (one undoable edit). */
  async setDiffuseFile(file) {
    try {
      const bytes = new Uint8Array(await file.arrayBuffer());
      const mime = imageType(bytes);
      if (!mime) throw new Error("it is neither a PNG nor a JPEG file");
      await this.setDiffuse({ bytes, mime });
      this.clearError();
    } catch (error) {
      this.showError(`Diffuse texture ${file.name} could not be read: ${error.message}`);
    }
  }

  /**
   * Set ({ bytes, mime }) or clear (null) the diffuse texture: sRGB decoded to linear,
   * alpha multiplied. PNGs are decoded exactly (png.js); JPEGs by the browser.
   */
  async setDiffuse(diffuse, { record = true } = {}) {
    const image = diffuse ? await decodeDiffuseImage(diffuse) : null;
    if (record) this.record();
    this.diffuseImage = image;
    this.diffuse = diffuse;
    this.renderer.setDiffuse(this.diffuseImage);
    this.changed();
  }

  /** Something in the state changed: refresh panels, redraw next frame, save soon. */
  changed({ rebuildLights = true } = {}) {
    this.materialPanel?.render(this.params);
    this.paintPanel?.compose();
    document.title = `${this.params.name} · ndfshade`;
    if (rebuildLights) this.lightsPanel?.render();
    else this.lightsPanel?.drawGizmos();
    byId("undo").disabled = !this.history.canUndo;
    byId("share").title = this.advice.shareBlock ?? "Save this material on the server and copy a link that reopens it, with this view, anywhere";
    byId("redo").disabled = !this.history.canRedo;
    this.syncRenderControls();
    this.invalidate();
    this.scheduleSave();
  }

  syncRenderControls() {
    /** @type {NodeListOf<HTMLInputElement>} */ (document.querySelectorAll('input[name="tier"]')).forEach((r) => { r.checked = r.value === this.render.tier; });
    byId("clamp-s").checked = this.render.clampS;
    byId("vertex-ndf-coords").checked = this.render.vertexNdfCoords;
    byId("tone-map").value = this.render.toneMap;
    byId("exposure").value = String(this.scene.exposure);
    const budget = byId("frame-budget");
    if (document.activeElement !== budget) budget.value = String(this.render.frameBudgetMs);
    const exposureValue = byId("exposure-value");
    if (document.activeElement !== exposureValue) exposureValue.value = String(this.scene.exposure);
    this.syncMeshMenu();
  }

  /** The mesh menu: the builtins, then every mesh uploaded here (value `id:<id>`), showing the one in use. */
  syncMeshMenu() {
    const menu = byId("mesh");
    const current = this.scene.mesh;
    if (current.id) this.uploadedMeshes.set(current.id, current.name || this.uploadedMeshes.get(current.id) || current.id);
    for (const [id, name] of this.uploadedMeshes) {
      const value = `id:${id}`;
      if (![...menu.options].some((o) => o.value === value)) menu.append(new Option(`uploaded: ${name}`, value));
    }
    menu.value = current.id ? `id:${current.id}` : current.builtin;
  }

  // ---- material JSON, sessions, sharing ----
  materialJson() { return materialToJson(this.params, this.ndf, this.diffuse); }

  /** Apply a material JSON (from the server or storage). */
  async applyMaterial(json) {
    const { params, ndf, diffuse } = await materialFromJson(json);
    this.params = params;
    this.ndf = ndf;
    this.history = new History();
    await this.setDiffuse(diffuse, { record: false });
    this.ndfChanged();
    this.changed();
  }

  /** Apply a checked {scene, view, render}; the view is kept when the mesh then loads. */
  applyViewState(state) {
    const { scene, view, render } = checkViewState(structuredClone(state));
    this.scene = scene;
    this.view = view;
    this.render = render;
    this.keepViewOnMeshLoad = true;
    this.changed();
  }

  viewState() { return structuredClone({ scene: this.scene, view: this.view, render: this.render }); }

  scheduleSave() {
    clearTimeout(this.saveTimer);
    this.saveTimer = setTimeout(() => this.saveDraft(), SAVE_DELAY_MS);
  }

  /** Save the draft now (chained, so saves never overtake each other); dispatches `ndfshade-saved`. */
  saveDraft() {
    clearTimeout(this.saveTimer);
    if (!this.draftId || this.savesHeld) return this.savePromise;
    const record = {
      format: DRAFT_FORMAT, id: this.draftId, name: this.params.name, openedFrom: this.openedFrom ?? null,
      edited: this.history.canUndo || this.history.canRedo, doc: this.snapshot(), view: this.view, history: this.history.stored(),
    };
    this.savePromise = this.savePromise.then(() => putDraft(record)).then(() => {
      window.dispatchEvent(new CustomEvent("ndfshade-saved", { detail: { id: record.id } }));
    }).catch((error) => this.status(`not saved in this browser: ${error.message}`));
    return this.savePromise;
  }

  /**
   * Make this tab edit draft `id` (already claimed) from now on, letting go of the previous one;
   * `ndfshade-draft` tells the page, whose address and header follow the draft shown.
   */
  adoptDraft(id, openedFrom = null) {
    if (this.draftId && this.draftId !== id) releaseDraft(this.draftId);
    this.draftId = id;
    this.openedFrom = openedFrom;
    setTabDraftId(id);
    window.dispatchEvent(new CustomEvent("ndfshade-draft", { detail: { id, openedFrom } }));
  }

  /** Start a new draft with the current state (a fresh id; the old draft keeps its last save). */
  async startDraft(openedFrom = null) {
    const id = newDraftId();
    await claimDraft(id);
    this.adoptDraft(id, openedFrom);
    await this.saveDraft();
  }

  /**
   * Open a stored draft; false when it does not exist, is unreadable, or another tab edits
   * it (with `asCopy`, that one opens as a new draft with the same content and history).
   */
  async openDraft(id, { asCopy = false } = {}) {
    this.savesHeld = true;  // a save landing between adopting the id and applying the record would overwrite it
    let opened = false;
    try {
      const record = await getDraft(id);
      if (!record || record.format !== DRAFT_FORMAT) return false;
      const mine = await claimDraft(record.id);
      if (!mine && !asCopy) return false;
      if (mine) this.adoptDraft(record.id, record.openedFrom);
      else {
        const copy = newDraftId();
        await claimDraft(copy);
        this.adoptDraft(copy, record.openedFrom);
      }
      await this.applySnapshot(record.doc);
      this.history = new History(undefined, record.history);
      if (record.view) this.applyViewState({ scene: record.doc.scene, view: record.view, render: record.doc.render });
      opened = true;
    } catch (error) {
      this.status(`draft ignored: ${error.message}`);
    } finally {
      this.savesHeld = false;
      if (!opened) this.scheduleSave();  // an autosave held back meanwhile still belongs to this draft
    }
    if (opened) this.changed();          // schedules the save of the opened draft
    return opened;
  }

  /** The autosaved session of earlier versions, if any (applied; the caller makes it a draft). */
  async restoreLegacySession() {
    try {
      const text = localStorage.getItem(LEGACY_SESSION_KEY);
      if (!text) return false;
      const session = JSON.parse(text);
      await this.applyMaterial(session.material);
      if (session.view) this.applyViewState(session);
      this.openedFrom = session.openedFrom ?? null;
      return true;
    } catch (error) {
      this.status(`old local session ignored: ${error.message}`);
      return false;
    }
  }

  /**
   * Store the material on the server and return the share link (with the view in its fragment).
   * A draft opened from a share link sends that material as the parent (remix lineage); when the
   * server no longer has it, the material is shared without one and `shareNote` says so.
   */
  async share() {
    this.updateNdf();
    if (this.advice.shareBlock) throw new Error(this.advice.shareBlock);
    const json = await this.materialJson();
    let answer;
    this.shareNote = null;
    try {
      answer = await api.saveMaterial(json, this.openedFrom);
    } catch (error) {
      if (!(error instanceof api.ApiError && error.field === "parent")) throw error;
      answer = await api.saveMaterial(json);
      this.shareNote = "shared without its origin: the material this draft was opened from is not on this server";
    }
    return `${location.origin}/m/${answer.id}${encodeViewFragment(this.viewState())}`;
  }

  /** The server's scene JSON of the current view at a size (for POST /api/render). */
  sceneJson(width, height) { return sceneJson(this.scene, this.view ?? framingView({ centre: [0, 0, 0], radius: 1 }), width, height); }

  /** A copy of the bitmap (test hook). */
  ndfSnapshot() { return cloneNdf(this.ndf); }
}
