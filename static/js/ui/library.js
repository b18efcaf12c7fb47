/**
 * The material library panel: the seed's examples and the analytic lobes as complete materials
 * (GET /api/library), a strip of the server's thumbnails with names. A click starts a new draft from
 * the whole material — NDF, kd, ks, f0, switches, tangents, texture; the scene stays — named after
 * it, one undo step back to what was there. The list (a small JSON) is asked for as the editor
 * boots, without waiting for it, so its tiles take their place before anyone works below them (a grid
 * arriving later pushed the lights panel down mid-drag); the thumbnails, which the server renders,
 * only once the panel first comes into view, each tile a placeholder until its image arrives.
 */

import * as api from "../api.js";
import { byId, el } from "./dom.js";
import { materialFromJson } from "../material.js";
import { whenVisible } from "./visible.js";

const THUMBNAIL_SIZE = 128;  // 64 CSS px tiles, sharp at a device pixel ratio of 2
const KIND_WORDS = { example: "the seed's example", lobe: "an analytic lobe" };

export class LibraryPanel {
  constructor(editor) {
    this.editor = editor;
    this.strip = byId("library-strip");
    this.entries = [];
    this.loading = null;  // the entry id being opened, while it is
    this.visible = false;
    this.load();
    whenVisible(this.strip, () => {
      this.visible = true;
      this.strip.querySelectorAll("img[data-src]").forEach((image) => { image.src = image.dataset.src; });
    });
  }

  /** Fetch the list and lay out its tiles (each thumbnail loads by itself). */
  async load() {
    const note = byId("library-note");
    try {
      this.entries = (await api.listLibrary()).entries;
    } catch (error) {
      note.textContent = `The library could not be loaded: ${error.message}`;
      return;
    }
    this.strip.replaceChildren(...this.entries.map((entry) => this.tile(entry)));
    this.strip.dataset.loaded = String(this.entries.length);
  }

  /** One entry's button: a placeholder, then the thumbnail, and the name under it. */
  tile(entry) {
    const image = el("img", { alt: "", width: 64, height: 64, decoding: "async" });
    const button = el("button", {
      type: "button", className: "library-entry", title: `${entry.name}: ${entry.description} (${KIND_WORDS[entry.kind] ?? entry.kind}). `
        + "Click to start a new draft from this whole material: NDF, kd, ks, f0 and switches (undoable)",
    });
    button.dataset.id = entry.id;
    button.dataset.kind = entry.kind;
    image.addEventListener("load", () => button.classList.add("loaded"));
    image.addEventListener("error", () => button.classList.add("failed"));
    const source = `${entry.thumbnail_url}?size=${THUMBNAIL_SIZE}`;
    if (this.visible) image.src = source;
    else image.dataset.src = source;
    button.append(el("span", { className: "library-thumb" }), image, el("span", { className: "library-name" }, entry.name));
    button.addEventListener("click", () => this.open(entry));
    return button;
  }

  /**
   * Start a new draft from `entry`: the old draft keeps its last save, the new one begins as a copy
   * of it (so undo goes back to the material that was there), then takes the whole library material.
   */
  async open(entry) {
    const editor = this.editor;
    if (this.loading) return;
    this.loading = entry.id;
    editor.status(`opening ${entry.name} from the library…`, "library");
    try {
      const { params, ndf, diffuse } = await materialFromJson(await api.fetchLibraryMaterial(entry.id));
      await editor.saveDraft();
      await editor.startDraft();  // the new id first: autosaves from here on land in the new draft
      const before = editor.snapshot();
      editor.record();
      await editor.applySnapshot({ ...before, params, ndf, diffuse });
      await editor.saveDraft();  // its `ndfshade-saved` refreshes the drafts menu
      editor.status(`new draft “${params.name}” from the library (undo goes back)`, "library");
    } catch (error) {
      editor.endStatus("library");
      editor.showError(`The library material ${entry.name} could not be opened: ${error.message}`);
    } finally {
      this.loading = null;
    }
  }
}
