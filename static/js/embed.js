/**
 * The embed viewer (`/embed/{id}`, for iframes): a stored material lit on its mesh with the
 * editor's renderer and shaders, orbit and zoom through `ui/orbit.js`, no panels. The view of a
 * share link rides in the same `#view=` fragment; without one, the editor's default scene.
 * `"shadowing": "ndf"` draws the NDF's own masking from the server's G1 table (POST /api/masking),
 * the V-groove G only where that table cannot be had (`data-masking` on <html> says which).
 * Dispatches `ndfshade-embed-ready` (and sets `data-ready` on <html>) once a frame is drawn, and
 * counts frames in `data-frames`, for tests.
 */

import { createContext } from "./gl/context.js";
import { loadChunks } from "./gl/sources.js";
import { Renderer } from "./gl/renderer.js";
import { variantAttributes } from "./gl/variant.js";
import { decodeViewFragment, defaultRender, defaultScene, framingView, viewCamera } from "./app/state.js";
import { selectTerms, stateVariant } from "./app/view-variant.js";
import { fetchBuiltinMesh, fetchMaterial, fetchMesh, maskingTable } from "./api.js";
import { isByAzimuth, maskingTableOf } from "./gl/masking-table.js";
import { decodeDiffuseImage, materialFromJson } from "./material.js";
import { normalizeNdf } from "./ndf/normalize.js";
import { rawTexels } from "./ndf/paint.js";
import { isIsotropic } from "./ndf/symmetry.js";
import { bindOrbit } from "./ui/orbit.js";
import { byId } from "./ui/dom.js";

/** The material id the server put in the page, else the path's. */
function materialId() {
  try {
    return JSON.parse(byId("ndfshade-boot").textContent).material_id;
  } catch {
    return /^\/embed\/([0-9a-f]{32})$/.exec(location.pathname)?.[1] ?? null;
  }
}

/** One material on one mesh, drawn on demand; the view owner `ui/orbit.js` expects. */
class EmbedViewer {
  constructor(gl, canvas, renderer, { params, selection, masking }, { scene, render, view }) {
    this.gl = gl;
    this.canvas = canvas;
    this.renderer = renderer;
    this.params = params;
    this.selection = selection;
    this.masking = masking;
    this.scene = scene;
    this.render = render;
    this.view = view;
    this.pending = false;
  }

  aspect() { return this.canvas.width / Math.max(1, this.canvas.height); }

  setView(view) {
    this.view = view;
    this.invalidate();
  }

  invalidate() {
    if (this.pending) return;
    this.pending = true;
    requestAnimationFrame(() => {
      this.pending = false;
      this.frame();
    });
  }

  frame() {
    const ratio = window.devicePixelRatio || 1;
    const width = Math.max(1, Math.round(this.canvas.clientWidth * ratio));
    const height = Math.max(1, Math.round(this.canvas.clientHeight * ratio));
    if (this.canvas.width !== width || this.canvas.height !== height) Object.assign(this.canvas, { width, height });
    const { variant, lights } = this.selection;
    this.renderer.drawToScreen(width, height, {
      variant, lights: lights.map((i) => this.scene.lights[i]), camera: viewCamera(this.view), material: this.params,
      background: this.scene.background, toneMap: this.render.toneMap, cullBackFaces: false, masking: this.masking,
    }, this.scene.exposure);
    this.frames = (this.frames ?? 0) + 1;
    document.documentElement.dataset.frames = String(this.frames);
    if (!document.documentElement.dataset.ready) {
      document.documentElement.dataset.ready = "true";
      window.dispatchEvent(new CustomEvent("ndfshade-embed-ready"));
    }
  }
}

/** The G1 table of `"shadowing": "ndf"` from the server, or null (then the V-groove G) where it cannot be had. */
async function ndfMasking(json) {
  try {
    return maskingTableOf(await maskingTable(json));
  } catch (error) {
    console.warn(`NDF masking unavailable, drawing the V-groove G: ${error.message}`);
    return null;
  }
}

async function boot() {
  const id = materialId();
  const canvas = byId("view");
  byId("open").href = `/m/${id}${location.hash}`;
  const { gl } = createContext(canvas);
  const [chunks, json] = await Promise.all([loadChunks("/static/shaders/"), fetchMaterial(id)]);
  const { params, ndf, diffuse } = await materialFromJson(json);
  document.title = `${params.name} · ndfshade`;
  const renderer = new Renderer(gl, chunks);
  const normalized = normalizeNdf(rawTexels(ndf), ndf.width, ndf.height, params.normalize);
  renderer.setNdf(normalized, ndf.width, ndf.height);
  const diffuseImage = diffuse ? await decodeDiffuseImage(diffuse) : null;
  renderer.setDiffuse(diffuseImage);
  const shared = decodeViewFragment(location.hash);
  const scene = shared?.scene ?? defaultScene(null);
  const render = shared?.render ?? defaultRender();
  const isotropic = isIsotropic(normalized.data, ndf.width, ndf.height);
  // The embed asks no server for auto's decision (one render-pool job per view); it draws the most exact GL tier.
  const tier = render.tier === "auto" ? "pixel" : render.tier;
  const masking = params.shadowing === "ndf" ? await ndfMasking(json) : null;
  document.documentElement.dataset.masking = masking ? "ndf" : params.shadowing ? "vgroove" : "none";
  const full = stateVariant({ tier, params, scene, render, isotropic, diffuseTexture: Boolean(diffuseImage),
    ndfMasking: masking !== null, maskingByAzimuth: isByAzimuth(masking) });
  const selection = selectTerms(full, params, scene);
  const wanted = variantAttributes(selection.variant).filter((a) => a !== "position");
  const extra = wanted.includes("tangent") ? { tangent_axis: params.tangentAxis.join(",") } : {};
  const mesh = scene.mesh.id ? await fetchMesh(scene.mesh.id, wanted, extra)
    : await fetchBuiltinMesh(scene.mesh.builtin, wanted, { ...scene.mesh.params, ...extra });
  renderer.setMesh(mesh);
  canvas.width = Math.max(1, canvas.clientWidth);
  canvas.height = Math.max(1, canvas.clientHeight);
  const view = shared?.view ?? framingView(mesh.bounds, 30, canvas.width / canvas.height);
  const viewer = new EmbedViewer(gl, canvas, renderer, { params, selection, masking }, { scene, render, view });
  bindOrbit(viewer, canvas, null);
  new ResizeObserver(() => viewer.invalidate()).observe(canvas);
  viewer.invalidate();
}

boot().catch((error) => {
  const message = byId("message");
  message.textContent = `This material could not be shown: ${error.message}`;
  message.hidden = false;
});
