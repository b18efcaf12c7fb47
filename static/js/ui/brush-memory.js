/**
 * The brush tools remembered per browser (one localStorage slot): size, hardness, opacity,
 * colour and the colour before it (what X swaps back to), restored when the editor opens.
 * The eraser is not kept: a page that opens erasing would lose paint to the first stroke.
 */

import { byId } from "./dom.js";

const STORAGE_KEY = "ndfshade.brush";
const RANGES = ["brush-size", "brush-hardness", "brush-opacity"];
const HEX = /^#[0-9a-f]{6}$/i;

export class BrushMemory {
  constructor(storage = globalThis.localStorage ?? null) {
    this.storage = storage;
    this.lastColour = "#ffffff";
  }

  /** Put the remembered settings into the tools (each through its own input event), then keep them as they change. */
  bind() {
    let kept = {};
    try {
      kept = JSON.parse(this.storage?.getItem(STORAGE_KEY) ?? "{}") ?? {};
    } catch {
      kept = {};  // a damaged slot: the page's defaults
    }
    for (const id of RANGES) {
      const range = byId(id), value = Number(kept[id]);
      if (Number.isFinite(value) && value >= Number(range.min) && value <= Number(range.max)) {
        range.value = String(value);
        range.dispatchEvent(new Event("input", { bubbles: true }));
      }
    }
    const colour = byId("brush-colour");
    if (HEX.test(kept.colour ?? "")) colour.value = kept.colour;
    if (HEX.test(kept.lastColour ?? "")) this.lastColour = kept.lastColour;
    let previous = colour.value;
    colour.addEventListener("change", () => {
      if (colour.value !== previous) this.lastColour = previous;
      previous = colour.value;
      this.save();
    });
    for (const id of RANGES) byId(id).addEventListener("input", () => this.save());
  }

  /** X: the brush takes the colour it had before, and the current one becomes "before". */
  swapColour() {
    const colour = byId("brush-colour");
    const now = colour.value;
    colour.value = this.lastColour;
    this.lastColour = now;
    colour.dispatchEvent(new Event("input", { bubbles: true }));
    this.save();
  }

  save() {
    const kept = { colour: byId("brush-colour").value, lastColour: this.lastColour };
    for (const id of RANGES) kept[id] = Number(byId(id).value);
    try {
      this.storage?.setItem(STORAGE_KEY, JSON.stringify(kept));
    } catch {
      // storage full or unavailable: the settings last this session
    }
  }
}
