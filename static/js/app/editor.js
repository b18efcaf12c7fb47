/**
 * The editor: owns the material (parameters + NDF bitmap + diffuse texture), scene, view
 * and render options; turns them into frames on demand (one requestAnimationFrame per
 * change, so a paint stroke shows on the next frame); loads meshes with exactly the
 * attributes the current shader variant reads; saves the session to localStorage.
 */

import * as api from "../api.js";
import { byId, fmt } from "../ui/dom.js";
import { createFloatTarget, readFloatTarget } from "../gl/context.js";
import { makeVariant, variantAttributes } from "../gl/variant.js";
import { FrameTimer } from "../gl/timer.js";
import { normalizeNdf } from "../ndf/normalize.js";
import { isIsotropic, needsTangentFrame } from "../ndf/symmetry.js";
import { rawTexels, ndfFromRaw, blankNdf, cloneNdf } from "../ndf/paint.js";
import { sampleBilinear } from "../ndf/sampling.js";
import { History } from "../ndf/history.js";
import { PRESETS } from "../ndf/presets.js";
import { rawFromDecoded } from "../ndf/io.js";
import { decodePng } from "../png.js";
import { DEFAULT_PARAMETERS, decodeNdfBitmap, encodeNdfPng, materialFromJson, materialToJson } from "../material.js";
import { BUILTIN_MESHES, CLOSED_BUILTINS, checkViewState, defaultRender, defaultScene, encodeViewFragment, framingView, sceneJson, viewCamera } from "./state.js";

const SESSION_KEY = "ndfshade.session/1";
const SAVE_DELAY_MS = 400;

export class Editor {
  constructor({ gl, timerExt, canvas, renderer }) {
    this.gl = gl;
    this.canvas = canvas;
    this.renderer = renderer;
    this.timer = new FrameTimer(gl, timerExt);
    this.params = structuredClone(DEFAULT_PARAMETERS);
    this.ndf = blankNdf(256);
    this.diffusePng = null;
    this.diffuseImage = null;
    this.scene = defaultScene();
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
    this.meshesWithoutUv = new Set();
    this.failedLoadKey = null;
  }

  /** Register fn(editor) called after every frame (panels refresh readouts there). */
  onFrame(fn) { this.listeners.push(fn); }

  // ---- messages ----
  showError(message) {
    byId("error-text").textContent = message;
    byId("error").hidden = false;
  }

  clearError() { byId("error").hidden = true; }

  status(message) { byId("status").textContent = message; }

  // ---- derived state ----
  camera() {
    return viewCamera(this.view ?? framingView({ centre: [0, 0, 0], radius: 1 }));
  }

  /** The shader variant the current state needs (tier override for the trade panel/tests). */
  variant(tier = this.render.tier) {
    return makeVariant({
      tier,
      lights: this.scene.lights.length,
      anisotropic: needsTangentFrame(this.params.isotropy, this.isotropic),
      tangentFromUv: this.params.tangentSource === "uv",
      diffuseTexture: Boolean(this.diffuseImage) && !this.meshesWithoutUv.has(this.meshKey()),
      shadowing: this.params.shadowing,
      fresnel: this.params.fresnel,
      clampS: this.render.clampS,
      vertexNdfCoords: this.render.vertexNdfCoords,
    });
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
    return {
      variant: this.variant(tier),
      cullBackFaces: this.canCullBackFaces(camera),
      camera,
      lights: this.scene.lights,
      material: this.params,
      background: this.scene.background,
    };
  }

  // ---- frames ----
  invalidate() {
    if (this.framePending) return;
    this.framePending = true;
    requestAnimationFrame(() => {
      this.framePending = false;
      this.frame();
    });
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
    this.renderer.setNdf(this.normalized, width, height);
  }

  canvasSize() {
    if (this.fixedSize) return this.fixedSize;
    const ratio = window.devicePixelRatio || 1;
    return [Math.max(1, Math.round(this.canvas.clientWidth * ratio)), Math.max(1, Math.round(this.canvas.clientHeight * ratio))];
  }

  frame() {
    this.updateNdf();
    const [width, height] = this.canvasSize();
    if (this.canvas.width !== width || this.canvas.height !== height) {
      this.canvas.width = width;
      this.canvas.height = height;
    }
    const spec = this.frameSpec();
    if (!this.renderer.meshServes(spec.variant) || this.meshKeyLoaded !== this.meshKey()) this.ensureMesh();
    this.timer.measure(() => {
      this.renderer.drawToScreen(width, height, spec, this.scene.exposure);
    });
    this.frameCount += 1;
    this.drawnNdfVersion = this.uploadedNdfVersion;
    const ms = this.timer.lastMs;
    byId("frame-time").textContent = ms === null ? `${width}×${height}` : `${width}×${height} · ${fmt(ms, 3)} ms (${this.timer.kind}) · ${spec.variant.tier}`;
    this.listeners.forEach((fn) => fn(this));
  }

  /** Render the current state into a fresh float target and read it back (row 0 top). */
  renderFloat(width, height, tier = this.render.tier) {
    this.updateNdf();
    const target = createFloatTarget(this.gl, width, height);
    try {
      this.renderer.draw(target, this.frameSpec(tier));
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

  /** Load the scene's mesh with the attributes the variant reads (and the ones it has). */
  ensureMesh() {
    const key = this.meshKey();
    const attributes = new Set(variantAttributes(this.variant()));
    if (this.meshKeyLoaded === key && this.renderer.mesh) this.renderer.mesh.attributes.forEach((a) => attributes.add(a));
    const wanted = [...attributes].filter((a) => a !== "position");
    const loadKey = `${key}|${wanted.sort().join(",")}|${this.params.tangentAxis.join(",")}`;
    if (this.meshLoad?.key === loadKey) return this.meshLoad.promise;
    if (this.failedLoadKey === loadKey) return Promise.resolve();
    const m = this.scene.mesh;
    this.status(`loading ${m.id ? m.name || "uploaded mesh" : m.builtin}…`);
    const extra = wanted.includes("tangent") ? { tangent_axis: this.params.tangentAxis.join(",") } : {};
    const promise = (m.id ? api.fetchMesh(m.id, wanted, extra) : api.fetchBuiltinMesh(m.builtin, wanted, { ...m.params, ...extra }))
      .then((mesh) => {
        if (this.meshLoad?.key !== loadKey) return;
        const isNew = this.meshKeyLoaded !== key;
        this.renderer.setMesh(mesh);
        this.meshKeyLoaded = key;
        if (isNew && !this.keepViewOnMeshLoad) this.view = framingView(mesh.bounds, this.view?.yfovDeg ?? 30);
        this.keepViewOnMeshLoad = false;
        this.meshLoad = null;
        this.status(`${m.id ? m.name || "uploaded mesh" : m.builtin}: ${mesh.vertexCount} vertices, ${mesh.indexCount / 3} triangles`);
        this.invalidate();
      })
      .catch((error) => {
        if (this.meshLoad?.key === loadKey) this.meshLoad = null;
        if (error.field === "attributes" && wanted.includes("uv")) {
          // As on the server: a mesh without texture coordinates is drawn without the texture.
          this.meshesWithoutUv.add(key);
          this.status("this mesh has no texture coordinates, so the diffuse texture is not applied");
          this.invalidate();
          return;
        }
        this.failedLoadKey = loadKey;
        this.showError(`Mesh could not be loaded: ${error.message}`);
        if (m.id && this.meshKeyLoaded !== key) this.setBuiltinMesh("sphere");
      });
    this.meshLoad = { key: loadKey, promise };
    return promise;
  }

  setBuiltinMesh(name) {
    this.failedLoadKey = null;
    this.scene = { ...this.scene, mesh: { builtin: name, params: { ...BUILTIN_MESHES[name] } } };
    this.changed();
  }

  /** Upload a mesh file through the server; a bad file leaves the current mesh in place. */
  async uploadMeshFile(file) {
    this.status(`uploading ${file.name}…`);
    this.failedLoadKey = null;
    try {
      const info = await api.uploadMesh(file);
      this.clearError();
      this.scene = { ...this.scene, mesh: { id: info.id, name: file.name } };
      this.changed();
      await this.ensureMesh();
    } catch (error) {
      this.status("");
      this.showError(`Mesh upload failed (${file.name}): ${error.message}`);
    }
  }

  // ---- NDF edits ----
  beginNdfEdit() { this.history.push(this.ndf); }

  /** The bitmap changed (during a stroke: redraw next frame; final: also save). */
  ndfChanged({ final = false } = {}) {
    this.ndfDirty = true;
    this.ndfVersion += 1;
    this.paintPanel?.draw(this.ndf);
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
    this.showNdfSize();
    this.ndfChanged({ final: true });
  }

  /** Show the bitmap's size in the size selector (adding an entry for an imported size). */
  showNdfSize() {
    const select = byId("ndf-size");
    const label = this.ndf.width === this.ndf.height ? String(this.ndf.width) : `${this.ndf.width}×${this.ndf.height}`;
    if (![...select.options].some((o) => o.value === label)) select.append(new Option(label, label));
    select.value = label;
  }

  undo() {
    const previous = this.history.undo(this.ndf);
    if (previous) {
      this.ndf = previous;
      this.ndfChanged({ final: true });
    }
  }

  redo() {
    const next = this.history.redo(this.ndf);
    if (next) {
      this.ndf = next;
      this.ndfChanged({ final: true });
    }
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

  async exportNdf() {
    const bytes = await encodeNdfPng(this.ndf);
    const link = document.createElement("a");
    link.href = URL.createObjectURL(new Blob([bytes], { type: "image/png" }));
    link.download = `${this.params.name.replace(/[^\w.-]+/g, "_") || "ndf"}.png`;
    link.click();
    setTimeout(() => URL.revokeObjectURL(link.href), 10000);
  }

  // ---- parameters, lights, render options ----
  setParam(key, value) {
    this.params = { ...this.params, [key]: value };
    if (key === "normalize") this.ndfDirty = true;
    this.changed();
  }

  setLights(lights, rebuild = true) {
    this.scene = { ...this.scene, lights };
    this.changed({ rebuildLights: rebuild });
  }

  setRender(patch) {
    this.render = { ...this.render, ...patch };
    this.changed();
  }

  setExposure(exposure) {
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

  async setDiffuseFile(file) {
    try {
      await this.setDiffusePng(new Uint8Array(await file.arrayBuffer()));
      this.clearError();
    } catch (error) {
      this.showError(`Diffuse texture ${file.name} could not be read: ${error.message}`);
    }
  }

  /** Set (PNG bytes) or clear (null) the diffuse texture: sRGB decoded to linear, alpha multiplied. */
  async setDiffusePng(bytes) {
    if (bytes) {
      const decoded = await decodePng(bytes);
      this.diffuseImage = { width: decoded.width, height: decoded.height, texels: rawFromDecoded(decoded, "srgb") };
    } else {
      this.diffuseImage = null;
    }
    this.diffusePng = bytes;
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
    byId("redo").disabled = !this.history.canRedo;
    this.syncRenderControls();
    this.invalidate();
    this.scheduleSave();
  }

  syncRenderControls() {
    document.querySelectorAll('input[name="tier"]').forEach((r) => { r.checked = r.value === this.render.tier; });
    byId("clamp-s").checked = this.render.clampS;
    byId("vertex-ndf-coords").checked = this.render.vertexNdfCoords;
    byId("exposure").value = String(this.scene.exposure);
    byId("exposure-value").textContent = fmt(this.scene.exposure, 2);
    const mesh = byId("mesh");
    if (this.scene.mesh.builtin) mesh.value = this.scene.mesh.builtin;
    else {
      let option = mesh.querySelector("option[data-uploaded]");
      if (!option) {
        option = document.createElement("option");
        option.dataset.uploaded = "1";
        mesh.append(option);
      }
      option.value = "uploaded";
      option.textContent = `uploaded: ${this.scene.mesh.name || this.scene.mesh.id}`;
      mesh.value = "uploaded";
    }
  }

  // ---- material JSON, sessions, sharing ----
  materialJson() { return materialToJson(this.params, this.ndf, this.diffusePng); }

  /** Apply a material JSON (from the server or storage). */
  async applyMaterial(json) {
    const { params, ndf, diffusePng } = await materialFromJson(json);
    this.params = params;
    this.ndf = ndf;
    this.showNdfSize();
    this.history = new History();
    await this.setDiffusePng(diffusePng);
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
    this.saveTimer = setTimeout(() => this.saveSession(), SAVE_DELAY_MS);
  }

  async saveSession() {
    try {
      const session = { format: SESSION_KEY, openedFrom: this.openedFrom ?? null, material: await this.materialJson(), ...this.viewState() };
      localStorage.setItem(SESSION_KEY, JSON.stringify(session));
    } catch (error) {
      this.status(`not saved locally: ${error.message}`);
    }
  }

  /**
   * Restore the autosaved session; false when there is none (or it is unreadable). With
   * `sharedId`, only a session that was itself opened from that share link is restored, so
   * reloading /m/{id} keeps the edits made since, and another link is never overridden.
   */
  async restoreSession(sharedId = null) {
    try {
      const text = localStorage.getItem(SESSION_KEY);
      if (!text) return false;
      const session = JSON.parse(text);
      if (sharedId && session.openedFrom !== sharedId) return false;
      this.openedFrom = session.openedFrom ?? null;
      await this.applyMaterial(session.material);
      if (session.view) this.applyViewState(session);
      return true;
    } catch (error) {
      this.status(`local session ignored: ${error.message}`);
      return false;
    }
  }

  /** Store the material on the server and return the share link (with the view in its fragment). */
  async share() {
    const json = await this.materialJson();
    const answer = await api.saveMaterial(json);
    return `${location.origin}/m/${answer.id}${encodeViewFragment(this.viewState())}`;
  }

  /** The server's scene JSON of the current view at a size (for POST /api/render). */
  sceneJson(width, height) { return sceneJson(this.scene, this.view ?? framingView({ centre: [0, 0, 0], radius: 1 }), width, height); }

  /** A copy of the bitmap (test hook). */
  ndfSnapshot() { return cloneNdf(this.ndf); }
}

