/**
 * The environment panel: builtin or uploaded environment (the menu, the strip of previews of
 * `environment-strip.js`, the file input, or a drop of an .hdr/.exr on the view), intensity,
 * rotation, background, the method (prefiltered or sampled), the sampled method's NDF sample
 * count and progressive refinement. The
 * radiance is decoded by the server (POST /api/environments, then fetched back as float32).
 */

import * as api from "../api.js";
import { byId } from "./dom.js";
import { makeEnvironment } from "../app/state.js";
import { EnvironmentStrip } from "./environment-strip.js";

/** File names the panel takes as environments when dropped on the view. */
export const ENVIRONMENT_FILE = /\.(hdr|exr|npy)$/i;

export class EnvironmentPanel {
  constructor(editor) {
    this.editor = editor;
    byId("environment").addEventListener("change", (e) => this.choose(e.target.value));
    this.strip = new EnvironmentStrip(editor, (value) => this.choose(value));
    byId("upload-environment").addEventListener("change", async (e) => {
      const file = e.target.files[0];
      e.target.value = "";
      if (file) await this.upload(file);
    });
    const patch = (control, change) =>
      editor.scene.environment && editor.setEnvironment({ ...editor.scene.environment, ...change }, `environment:${control}`);
    byId("environment-intensity").addEventListener("input", (e) => patch("intensity", { intensity: Number(e.target.value) }));
    byId("environment-rotation").addEventListener("input", (e) => patch("rotation", { rotationDeg: Number(e.target.value) }));
    byId("environment-background").addEventListener("change", (e) => patch("background", { background: e.target.value }));
    byId("env-method").addEventListener("change", (e) => editor.setRender({ envMethod: e.target.value }));
    byId("env-progressive").addEventListener("change", (e) => editor.setRender({ progressive: e.target.checked }));
    byId("env-samples").addEventListener("change", (e) => editor.setRender({ envSamples: e.target.value === "auto" ? "auto" : Number(e.target.value) }));
    editor.onFrame(() => this.render());
  }

  /** Light the scene with `value`: "" none, a builtin's name, or an upload's `env:<id>` (one undo step). */
  choose(value) {
    const editor = this.editor;
    const current = editor.scene.environment ?? makeEnvironment();
    if (!value) editor.setEnvironment(null);
    else if (value.startsWith("env:")) editor.setEnvironment({ ...current, builtin: null, image: value });
    else editor.setEnvironment({ ...current, builtin: value, image: null });
  }

  /** Upload an environment file to the server and light the scene with it (its warnings shown in the message bar). */
  async upload(file) {
    const editor = this.editor;
    editor.status(`uploading ${file.name}…`, "environment-upload");
    try {
      const info = await api.uploadEnvironment(file);
      editor.fileNames.remember(info.image, file.name);
      editor.endStatus("environment-upload");
      editor.clearError();
      editor.setEnvironment({ ...(editor.scene.environment ?? makeEnvironment()), builtin: null, image: info.image });
      if (info.warnings?.length) editor.showError(`Environment ${file.name} loaded, but ${info.warnings.join(" ")}`);
    } catch (error) {
      editor.endStatus("environment-upload");
      editor.showError(`Environment could not be uploaded (${file.name}): ${error.message}`);
    }
  }

  /** Show the state in the controls (after undo, a draft, a link). */
  render() {
    const e = this.editor.scene.environment;
    const menu = byId("environment");
    const value = e ? e.builtin ?? e.image : "";
    if (value && ![...menu.options].some((o) => o.value === value)) {
      menu.add(new Option(this.editor.environmentName(e), value));
    }
    menu.value = value;
    this.strip.render();
    for (const id of ["environment-intensity", "environment-rotation", "environment-background", "env-method"]) byId(id).disabled = !e;
    if (e) {
      byId("environment-intensity").value = String(e.intensity);
      byId("environment-intensity-value").textContent = String(e.intensity);
      byId("environment-rotation").value = String(e.rotationDeg);
      byId("environment-rotation-value").textContent = `${e.rotationDeg}°`;
      byId("environment-background").value = e.background;
    }
    byId("env-method").value = this.editor.render.envMethod;
    byId("env-progressive").checked = this.editor.render.progressive;
    byId("env-progressive").disabled = !e || !this.editor.progressive.available;
    byId("env-samples").value = String(this.editor.render.envSamples);
    byId("env-samples").disabled = !e || this.editor.render.envMethod !== "sampled";
  }
}
