/**
 * The environment browser: "none", the builtins and the environments uploaded in this browser as a
 * strip of small previews (the server's tone-mapped panoramas, GET …/preview.png), the current one
 * highlighted; a click selects it exactly as the environment menu does. The previews are fetched
 * once the strip first comes into view.
 */

import { environmentPreviewUrl } from "../api.js";
import { byId, el } from "./dom.js";
import { whenVisible } from "./visible.js";

const UPLOADS_SHOWN = 12;  // the most recent uploads the strip offers

export class EnvironmentStrip {
  /** `select(value)` chooses an environment: "" none, a builtin's name, or an upload's `env:<id>`. */
  constructor(editor, select) {
    this.editor = editor;
    this.select = select;
    this.strip = byId("environment-strip");
    this.visible = false;
    this.shownKey = null;
    whenVisible(this.strip, () => {
      this.visible = true;
      this.strip.querySelectorAll("img[data-src]").forEach((image) => { image.src = image.dataset.src; });
    });
  }

  /** What the strip offers: none, the builtins (the menu's), then uploads newest first, the current one always. */
  choices() {
    const builtins = [...byId("environment").options].map((o) => o.value).filter((v) => v && !v.startsWith("env:"));
    const uploads = this.editor.fileNames.entries().map(([id]) => id).filter((id) => id.startsWith("env:")).reverse();
    const current = this.currentValue();
    const shown = uploads.slice(0, UPLOADS_SHOWN);
    if (current.startsWith("env:") && !shown.includes(current)) shown.unshift(current);
    return ["", ...builtins, ...shown];
  }

  currentValue() {
    const e = this.editor.scene.environment;
    return e ? e.builtin ?? e.image : "";
  }

  /** Rebuild the tiles when the choices changed; mark the current one. */
  render() {
    const choices = this.choices();
    const key = choices.join("|");
    if (key !== this.shownKey) {
      this.shownKey = key;
      this.strip.replaceChildren(...choices.map((value) => this.tile(value)));
    }
    const current = this.currentValue();
    for (const button of this.strip.children) {
      const on = /** @type {HTMLElement} */ (button).dataset.value === current;
      button.classList.toggle("current", on);
      button.setAttribute("aria-pressed", String(on));
    }
  }

  tile(value) {
    const name = value ? (value.startsWith("env:") ? this.editor.fileNames.name(value, "uploaded environment") : value) : "none";
    const button = el("button", {
      type: "button", className: "environment-choice",
      title: value ? `Light the mesh with ${name}${value.startsWith("env:") ? " (uploaded in this browser)" : ""}` : "No environment: the lights alone",
    });
    button.dataset.value = value;
    if (value) {
      const image = el("img", { alt: "", width: 64, height: 32, decoding: "async" });
      image.dataset.src = environmentPreviewUrl(value);
      if (this.visible) image.src = image.dataset.src;
      image.addEventListener("load", () => button.classList.add("loaded"));
      image.addEventListener("error", () => {
        button.classList.add("failed");
        button.title += " — its preview is not on this server";
      });
      button.append(image);
    } else {
      button.append(el("span", { className: "environment-none" }, "∅"));
    }
    button.append(el("span", { className: "environment-name" }, name));
    button.addEventListener("click", () => this.select(value));
    return button;
  }
}
