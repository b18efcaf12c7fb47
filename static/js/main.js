/**
 * Boot: WebGL2 context (or a message saying why not), shader chunks, the editor and its
 * panels, the initial material (a share link's, else the autosaved session, else a
 * preset), page-level controls, keyboard shortcuts, and the `window.ndfshade` test hook.
 */

import { createContext, GlUnavailable } from "./gl/context.js";
import { loadChunks } from "./gl/sources.js";
import { Renderer } from "./gl/renderer.js";
import { Editor } from "./app/editor.js";
import { decodeViewFragment } from "./app/state.js";
import { PaintPanel } from "./ui/paint-panel.js";
import { LightsPanel } from "./ui/lights-panel.js";
import { MaterialPanel } from "./ui/material-panel.js";
import { TradePanel } from "./ui/trade-panel.js";
import { bindOrbit } from "./ui/orbit.js";
import { byId } from "./ui/dom.js";
import { ndfFromRaw } from "./ndf/paint.js";
import { PRESETS } from "./ndf/presets.js";
import { fetchMaterial } from "./api.js";
import { installTestHook } from "./testhook.js";
import { ViewPaint } from "./app/view-paint.js";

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

function bindPageControls(editor) {
  byId("error-close").addEventListener("click", () => editor.clearError());
  document.querySelectorAll('input[name="tier"]').forEach((radio) => radio.addEventListener("change", () => radio.checked && editor.setRender({ tier: radio.value })));
  byId("clamp-s").addEventListener("change", (e) => editor.setRender({ clampS: e.target.checked }));
  byId("vertex-ndf-coords").addEventListener("change", (e) => editor.setRender({ vertexNdfCoords: e.target.checked }));
  byId("exposure").addEventListener("input", (e) => editor.setExposure(Number(e.target.value)));
  byId("tone-map").addEventListener("change", (e) => editor.setRender({ toneMap: e.target.value }));
  byId("mesh").addEventListener("change", (e) => e.target.value !== "uploaded" && editor.setBuiltinMesh(e.target.value));
  byId("upload-mesh").addEventListener("change", async (e) => {
    const file = e.target.files[0];
    e.target.value = "";
    if (file) await editor.uploadMeshFile(file);
  });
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
    const file = e.dataTransfer.files[0];
    if (!file) return;
    if (/\.png$/i.test(file.name)) await editor.importNdf(file);
    else await editor.uploadMeshFile(file);
  });
  byId("share").addEventListener("click", async () => {
    try {
      const link = await editor.share();
      const anchor = byId("share-link");
      anchor.href = link;
      anchor.textContent = link.split("#")[0];
      anchor.hidden = false;
      editor.clearError();
      try {
        await navigator.clipboard.writeText(link);
        editor.status("link copied");
      } catch {
        editor.status("link ready (copy it from the header)");
      }
    } catch (error) {
      editor.showError(`Sharing failed: ${error.message}`);
    }
  });
  document.addEventListener("keydown", (e) => {
    if (!(e.ctrlKey || e.metaKey) || e.target.matches?.("input[type=text], input[type=number], textarea")) return;
    const key = e.key.toLowerCase();
    if (key === "z" && !e.shiftKey) editor.undo();
    else if ((key === "z" && e.shiftKey) || key === "y") editor.redo();
    else return;
    e.preventDefault();
  });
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
  editor.paintPanel = new PaintPanel(editor);
  editor.lightsPanel = new LightsPanel(editor);
  editor.materialPanel = new MaterialPanel(editor);
  editor.tradePanel = new TradePanel(editor);
  editor.onFrame(() => editor.paintPanel.showReadout(editor.normalized, editor.isotropic, editor.ndfError));
  editor.viewPaint = new ViewPaint(editor, canvas);
  bindOrbit(editor, canvas);
  bindPageControls(editor);
  new ResizeObserver(() => editor.invalidate()).observe(canvas);

  const sharedId = bootMaterialId();
  let restored = sharedId ? await editor.restoreSession(sharedId) : false;
  if (sharedId && !restored) {
    try {
      await editor.applyMaterial(await fetchMaterial(sharedId));
      const view = decodeViewFragment(location.hash);
      if (view) editor.applyViewState(view);
      editor.openedFrom = sharedId;
      restored = true;
      editor.status("opened shared material");
    } catch (error) {
      editor.showError(`The shared material could not be opened: ${error.message}`);
    }
  }
  if (!restored) restored = await editor.restoreSession();
  if (!restored) {
    editor.ndf = ndfFromRaw(PRESETS.ggx.make(256, { ax: 0.15, ay: 0.45 }), 256, 256);
    editor.params = { ...editor.params, name: "brushed silver", kd: [0.08, 0.08, 0.09], ks: [0.35, 0.35, 0.35], f0: [0.95, 0.93, 0.88] };
  }
  editor.ndfChanged();
  editor.changed();
  installTestHook(editor);
}

boot().catch((error) => showFatal(`The editor failed to start: ${error.message}`));
