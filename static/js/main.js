/**
 * Boot: WebGL2 context (or a message saying why not), shader chunks, the editor and its
 * panels, the initial draft (a share link opens as its own draft; else this tab's draft,
 * else the newest draft, else a preset), page-level controls, keyboard shortcuts, and the
 * `window.ndfshade` test hook.
 */

import { createContext, GlUnavailable } from "./gl/context.js";
import { loadChunks } from "./gl/sources.js";
import { Renderer } from "./gl/renderer.js";
import { Editor } from "./app/editor.js";
import { FRAME_BUDGET_RANGE_MS, decodeViewFragment, defaultRender, defaultScene, framingView } from "./app/state.js";
import { LEGACY_SESSION_KEY } from "./app/editor.js";
import { isUntouchedLink, listDrafts, pruneUntouchedLinks, tabDraftId } from "./app/drafts.js";
import { History } from "./ndf/history.js";
import { DEFAULT_PARAMETERS } from "./material.js";
import { bindChecked, checkNumber } from "./ui/validation.js";
import { bindDownloads } from "./ui/downloads.js";
import { bindDraftsMenu, refreshDraftsMenu } from "./ui/drafts-menu.js";
import { pairSlider } from "./ui/paint-panel.js";
import { PaintPanel } from "./ui/paint-panel.js";
import { LightsPanel } from "./ui/lights-panel.js";
import { ENVIRONMENT_FILE, EnvironmentPanel } from "./ui/environment-panel.js";
import { MaterialPanel } from "./ui/material-panel.js";
import { TradePanel } from "./ui/trade-panel.js";
import { AnalysisPanel } from "./ui/analysis-panel.js";
import { FinalRender } from "./ui/final-render.js";
import { bindOrbit } from "./ui/orbit.js";
import { BrushMemory } from "./ui/brush-memory.js";
import { bindShortcuts } from "./ui/shortcuts.js";
import { byId } from "./ui/dom.js";
import { droppedParts, pickedParts } from "./ui/mesh-files.js";
import { ndfFromRaw } from "./ndf/paint.js";
import { PRESETS } from "./ndf/presets.js";
import { fetchMaterial, trackRequests } from "./api.js";
import { applyPresetCanvasSize, installTestHook } from "./testhook.js";
import { ViewPaint } from "./app/view-paint.js";
import { needsTangentFrame } from "./ndf/symmetry.js";
import { showLineage } from "./ui/lineage.js";

const SHADER_BASE = "/static/shaders/";

function showFatal(message) {
  byId("error-text").textContent = message;
  byId("error").hidden = false;
}

/** The material id the server put in the page for /m/{id}, if any. */
function bootMaterialId() {
  const element = document.getElementById("ndfshade-boot");
  if (element) {
    try {
      const id = JSON.parse(element.textContent).material_id;
      if (typeof id === "string") return id;
    } catch {
      // fall through to the path
    }
  }
  const match = /^\/m\/([0-9a-f]{32})$/.exec(location.pathname);
  return match ? match[1] : null;
}

/**
 * The material a new draft starts with: a brushed-silver anisotropic GGX lobe on the sphere, under
 * the studio (`window.ndfshadeLightsOnly`, set by a test's init script: lights only).
 */
async function freshDocument(editor) {
  await editor.applySnapshot({
    params: { ...structuredClone(DEFAULT_PARAMETERS), name: "brushed silver", kd: [0.08, 0.08, 0.09], ks: [0.35, 0.35, 0.35], f0: [0.95, 0.93, 0.88] },
    scene: defaultScene(window.ndfshadeLightsOnly ? null : undefined), render: defaultRender(),
    ndf: ndfFromRaw(PRESETS.ggx.make(256, { ax: 0.45, ay: 0.15 }), 256, 256), diffuse: null,
  });
  editor.history = new History();
  editor.openedFrom = null;
  editor.view = framingView(editor.renderer.mesh?.bounds ?? { centre: [0, 0, 0], radius: 1 }, 30, editor.aspect());
  editor.changed();
}

/** The upload options as form fields (an invalid smoothing angle is marked and stops the upload). */
const smoothAngle = () => checkNumber(byId("upload-smooth").value, { min: 0, max: 180, optional: true });
function uploadOptions() {
  const smooth = smoothAngle();
  if (smooth.error) return null;
  return {
    up_axis: byId("upload-up").value,
    recenter: byId("upload-recenter").checked,
    smooth_angle_deg: smooth.value,
    flip_normals: byId("upload-flip").checked,
  };
}

async function uploadWithOptions(editor, parts) {
  const options = uploadOptions();
  if (!options) {
    editor.showError("Mesh not uploaded: the smoothing angle is invalid (see the upload options).");
    return;
  }
  await editor.uploadMeshFiles(parts, options);
}

function bindPageControls(editor) {
  byId("error-close").addEventListener("click", () => editor.clearError());
  /** @type {NodeListOf<HTMLInputElement>} */ (document.querySelectorAll('input[name="tier"]')).forEach((radio) => radio.addEventListener("change", () => radio.checked && editor.setRender({ tier: radio.value })));
  byId("clamp-s").addEventListener("change", (e) => editor.setRender({ clampS: e.target.checked }));
  byId("vertex-ndf-coords").addEventListener("change", (e) => editor.setRender({ vertexNdfCoords: e.target.checked }));
  byId("exposure").addEventListener("input", (e) => editor.setExposure(Number(e.target.value)));
  pairSlider(byId("exposure"), byId("exposure-value"));
  byId("tone-map").addEventListener("change", (e) => editor.setRender({ toneMap: e.target.value }));
  bindChecked(byId("frame-budget"), (text) => checkNumber(text, FRAME_BUDGET_RANGE_MS), (ms) => editor.setRender({ frameBudgetMs: ms }));
  byId("mesh").addEventListener("change", (e) => {
    const value = e.target.value;
    if (value.startsWith("id:")) editor.selectUploadedMesh(value.slice(3));
    else editor.setBuiltinMesh(value);
  });
  bindChecked(byId("upload-smooth"), (text) => checkNumber(text, { min: 0, max: 180, optional: true }), () => {});
  byId("upload-mesh").addEventListener("change", async (e) => {
    const parts = pickedParts(e.target.files);
    e.target.value = "";
    if (parts.length) await uploadWithOptions(editor, parts);
  });
  byId("help").addEventListener("click", () => byId("help-dialog").showModal());
  byId("more-toggle").addEventListener("click", (e) => {
    const open = e.currentTarget.closest(".bar").classList.toggle("more-open");
    e.currentTarget.setAttribute("aria-expanded", String(open));
  });
  bindDownloads(editor);
  bindDraftsMenu(editor, freshDocument);
  const zone = byId("drop-zone");
  zone.addEventListener("dragover", (e) => {
    e.preventDefault();
    zone.classList.add("dragover");
    byId("drop-hint").hidden = false;
  });
  zone.addEventListener("dragleave", () => {
    zone.classList.remove("dragover");
    byId("drop-hint").hidden = true;
  });
  zone.addEventListener("drop", async (e) => {
    e.preventDefault();
    zone.classList.remove("dragover");
    byId("drop-hint").hidden = true;
    const parts = await droppedParts(e.dataTransfer);
    if (!parts.length) return;
    const file = parts[0].file;
    if (parts.length > 1 || parts[0].name.includes("/")) await uploadWithOptions(editor, parts); // a glTF with its files, or a folder
    else if (/\.png$/i.test(file.name)) await editor.importNdf(file);
    else if (ENVIRONMENT_FILE.test(file.name)) await editor.environmentPanel.upload(file);
    else await uploadWithOptions(editor, parts);
  });
  byId("share").addEventListener("click", async () => {
    try {
      const link = await editor.share();
      const anchor = byId("share-link");
      anchor.href = link;
      anchor.textContent = link.split("#")[0];
      anchor.hidden = false;
      editor.clearError();
      const note = editor.shareNote ? ` — ${editor.shareNote}` : "";
      try {
        await navigator.clipboard.writeText(link);
        editor.status(`link copied${note}`);
      } catch {
        editor.status(`link ready (copy it from the header)${note}`);
      }
    } catch (error) {
      editor.showError(`Sharing failed: ${error.message}`);
    }
  });
}

/**
 * The tab's address and lineage line follow the draft it shows: `/m/<id>` for a draft opened
 * from the link to <id> (its lineage only where the page was served for it), `/` for one's own,
 * so a reload stays on the draft the tab was on.
 */
function followDraft(bootId) {
  window.addEventListener("ndfshade-draft", (event) => {
    const { detail } = /** @type {CustomEvent} */ (event);
    const path = detail.openedFrom ? `/m/${detail.openedFrom}` : "/";
    if (location.pathname !== path) history.replaceState(history.state, "", path);
    const lineage = byId("lineage");
    lineage.hidden = detail.openedFrom !== bootId || !lineage.childElementCount;
  });
}

/**
 * Which draft this tab shows: a share link opens as a new draft of its own (unless this tab
 * already edits a draft of that link: a reload keeps its edits; or an untouched draft of it from
 * an earlier visit is free: that one again); at `/` this tab's draft
 * (a copy of it when another tab holds it, as after "duplicate tab"), else the newest draft
 * no other tab is editing, else the old single-slot session, else a fresh material.
 */
async function openInitialDraft(editor) {
  const sharedId = bootMaterialId();
  const mine = tabDraftId();
  // without IndexedDB (some private windows) the editor still works, it just keeps nothing
  const drafts = await listDrafts().catch((error) => {
    editor.status(`drafts unavailable in this browser: ${error.message}`);
    return [];
  });
  if (sharedId) {
    const entry = mine && drafts.find((d) => d.id === mine);
    if (entry?.openedFrom === sharedId && (await editor.openDraft(mine, { asCopy: true }))) return;
    // the same link visited before and left as it was: that draft again, not one more copy
    const earlier = drafts.find((d) => d.openedFrom === sharedId && isUntouchedLink(d));
    if (earlier && (await editor.openDraft(earlier.id))) {
      const view = decodeViewFragment(location.hash);
      if (view) editor.applyViewState(view);
      editor.status("opened shared material (as on your last visit)");
      return;
    }
    try {
      await editor.applyMaterial(await fetchMaterial(sharedId));
      const view = decodeViewFragment(location.hash);
      if (view) editor.applyViewState(view);
      await editor.startDraft(sharedId);
      editor.status("opened shared material as a new draft");
      return;
    } catch (error) {
      editor.showError(`The shared material could not be opened: ${error.message}`);
    }
  }
  if (mine && (await editor.openDraft(mine, { asCopy: true }))) return;
  for (const draft of drafts) if (await editor.openDraft(draft.id)) return;
  if (await editor.restoreLegacySession()) {
    await editor.startDraft(editor.openedFrom);
    localStorage.removeItem(LEGACY_SESSION_KEY);
    return;
  }
  await freshDocument(editor);
  await editor.startDraft();
}

async function boot() {
  const canvas = byId("view");
  let context;
  try {
    context = createContext(canvas);
  } catch (error) {
    showFatal(error instanceof GlUnavailable ? error.message : `WebGL2 failed to start: ${error.message}`);
    return;
  }
  let chunks;
  try {
    chunks = await loadChunks(SHADER_BASE);
  } catch (error) {
    showFatal(`The shaders could not be loaded from the server: ${error.message}`);
    return;
  }
  const { gl, timer } = context;
  canvas.addEventListener("webglcontextlost", (event) => {
    event.preventDefault();
    showFatal("The WebGL context was lost (the GPU was reset or is short of memory). Your work is saved locally: reload the page to continue.");
  });
  const editor = new Editor({ gl, timerExt: timer, canvas, renderer: new Renderer(gl, chunks) });
  trackRequests((path) => editor.busy.begin(path));
  editor.paintPanel = new PaintPanel(editor);
  editor.lightsPanel = new LightsPanel(editor);
  editor.environmentPanel = new EnvironmentPanel(editor);
  editor.materialPanel = new MaterialPanel(editor);
  editor.tradePanel = new TradePanel(editor);
  editor.analysisPanel = new AnalysisPanel(editor);
  editor.finalRender = new FinalRender(editor);
  // the readout names the lookup the renderers use: the override keeps the frame for a round NDF
  editor.onFrame(() => editor.paintPanel.showReadout(editor.normalized,
    !needsTangentFrame(editor.params.isotropy, editor.isotropic), editor.ndfError, editor.advice));
  editor.viewPaint = new ViewPaint(editor, canvas);
  bindOrbit(editor, canvas);
  bindPageControls(editor);
  const brush = new BrushMemory();
  brush.bind();
  bindShortcuts(editor, brush);
  showLineage();
  // a view that changes shape keeps the mesh framed (a fixed test/bench canvas size keeps its view)
  const cssAspect = () => canvas.clientWidth / Math.max(1, canvas.clientHeight);
  let aspect = cssAspect();
  new ResizeObserver(() => {
    const before = aspect;
    aspect = cssAspect();
    if (!editor.fixedSize && before > 0 && aspect > 0 && aspect !== before) editor.refitView(before);
    editor.invalidate();
  }).observe(canvas);

  applyPresetCanvasSize(editor);
  followDraft(bootMaterialId());
  await openInitialDraft(editor);
  await pruneUntouchedLinks(editor.draftId).catch(() => 0);  // without IndexedDB nothing was kept
  editor.ndfChanged();
  editor.changed();
  await editor.saveDraft();
  await refreshDraftsMenu(editor).catch(() => {});
  installTestHook(editor);
}

boot().catch((error) => showFatal(`The editor failed to start: ${error.message}`));
