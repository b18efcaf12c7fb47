/**
 * The editor's keys: Ctrl+Z / Ctrl+Shift+Z / Ctrl+Y undo and redo, [ and ] the brush size,
 * E the eraser, X the last brush colour, F frames the mesh, ? or H the help. None fires while
 * the artist types in a field (text, number, select), so a name or a value can hold "e" or "[".
 */

import { byId } from "./dom.js";

export const SIZE_STEP = 1.25;  // [ and ] divide or multiply the brush radius by this

/** True when `target` takes typed text, where a key belongs to the field. */
export function isTypingTarget(target) {
  if (!(target instanceof HTMLElement)) return false;
  if (target.isContentEditable || target.matches("textarea, select")) return true;
  return target.matches("input") && !target.matches("[type=range], [type=checkbox], [type=radio], [type=button], [type=color]");
}

/** Scale the brush radius by `factor`, kept to the slider's range and step. */
function scaleBrush(factor) {
  const range = byId("brush-size");
  const step = Number(range.step), min = Number(range.min), max = Number(range.max);
  const value = Math.min(max, Math.max(min, Math.round((Number(range.value) * factor) / step) * step));
  const moved = value !== Number(range.value) ? value : Math.min(max, Math.max(min, Number(range.value) + Math.sign(factor - 1) * step));
  range.value = String(moved);
  range.dispatchEvent(new Event("input", { bubbles: true }));
}

/** Bind the keys to the page; `brush` is the BrushMemory (for X). */
export function bindShortcuts(editor, brush) {
  document.addEventListener("keydown", (e) => {
    if (isTypingTarget(e.target) || e.altKey) return;
    const key = e.key.toLowerCase();
    if (e.ctrlKey || e.metaKey) {
      if (key === "z" && !e.shiftKey) editor.undo();
      else if ((key === "z" && e.shiftKey) || key === "y") editor.redo();
      else return;
      e.preventDefault();
      return;
    }
    if (byId("help-dialog").open && key !== "?" && key !== "h") return;
    if (e.key === "[") scaleBrush(1 / SIZE_STEP);
    else if (e.key === "]") scaleBrush(SIZE_STEP);
    else if (key === "e") {
      const eraser = byId("brush-erase");
      eraser.checked = !eraser.checked;
      eraser.dispatchEvent(new Event("change", { bubbles: true }));
      editor.status(eraser.checked ? "eraser on (E)" : "eraser off (E)", "shortcut");
    } else if (key === "x") {
      brush.swapColour();
      editor.status(`brush colour ${byId("brush-colour").value} (X swaps back)`, "shortcut");
    } else if (key === "f") byId("reset-view").click();
    else if (e.key === "?" || key === "h") {
      const help = byId("help-dialog");
      if (help.open) help.close();
      else help.showModal();
    } else return;
    e.preventDefault();
  });
}
