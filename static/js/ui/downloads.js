/**
 * Downloads: the material as JSON (with its analytic fits under the output-only `derived`), the lit view as a PNG at a chosen width (drawn by the
 * editor's own frame at that size, so the file shows exactly what the view shows), and the
 * material on the current mesh as glTF 2.0 (.glb), which the server writes from the stored material.
 */

import { exportGlb, fitMaterial, saveMaterial } from "../api.js";
import { byId } from "./dom.js";

/** Save `blob` under `name` through a temporary link. */
export function saveBlob(blob, name) {
  const link = document.createElement("a");
  link.href = URL.createObjectURL(blob);
  link.download = name;
  link.click();
  setTimeout(() => URL.revokeObjectURL(link.href), 10000);
}

/** A file-name-safe form of the material's name. */
export const fileStem = (name) => name.replace(/[^\w.-]+/g, "_").replace(/^_+|_+$/g, "") || "material";

/**
 * PNG of the view `width` pixels wide (null: the canvas's own size), the height following
 * the view's shape. The canvas is drawn at that size and read in the same task.
 */
export async function viewPng(editor, width = null) {
  const [viewWidth, viewHeight] = editor.canvasSize();
  const w = width ?? viewWidth;
  const h = Math.max(1, Math.round((w * viewHeight) / viewWidth));
  const saved = editor.fixedSize;
  editor.fixedSize = [w, h];
  try {
    editor.frame();
    const pending = new Promise((resolve, reject) => editor.canvas.toBlob((blob) => (blob ? resolve(blob) : reject(new Error("the view could not be encoded"))), "image/png"));
    return { blob: await pending, width: w, height: h };
  } finally {
    editor.fixedSize = saved;
    editor.invalidate();
  }
}

/** The material on the view's mesh as a .glb Blob: stored first (as Share does), then exported by the server. */
export async function materialGlb(editor) {
  editor.updateNdf();
  if (editor.advice.shareBlock) throw new Error(editor.advice.shareBlock);
  const { id } = await saveMaterial(await editor.materialJson());
  return exportGlb(id, editor.scene.mesh);
}

export function bindDownloads(editor) {
  byId("download-json").addEventListener("click", async () => {
    const json = await editor.materialJson();
    try {
      json.derived = { fit: (await fitMaterial(json)).fits };
    } catch (error) {
      editor.status(`material JSON saved without its analytic fit: ${error.message}`);
    }
    saveBlob(new Blob([JSON.stringify(json, null, 1)], { type: "application/json" }), `${fileStem(editor.params.name)}.material.json`);
  });
  byId("download-png").addEventListener("click", async () => {
    const choice = byId("png-size").value;
    try {
      const { blob, width, height } = await viewPng(editor, choice === "view" ? null : Number(choice));
      saveBlob(blob, `${fileStem(editor.params.name)}-${width}x${height}.png`);
    } catch (error) {
      editor.showError(`The view could not be saved as PNG: ${error.message}`);
    }
  });
  byId("download-glb").addEventListener("click", async () => {
    editor.status("exporting glTF…");
    try {
      saveBlob(await materialGlb(editor), `${fileStem(editor.params.name)}.glb`);
      editor.clearError();
      editor.status("glTF exported");
    } catch (error) {
      editor.showError(`The glTF export failed: ${error.message}`);
    }
  });
}
