/** Orbit (drag), zoom (wheel) and reset (double-click or button) of the lit view. */

import { orbit, zoom, framingView } from "../app/state.js";
import { byId } from "./dom.js";

export function bindOrbit(editor, canvas) {
  let last = null;
  canvas.addEventListener("pointerdown", (event) => {
    if (event.button !== 0 || !editor.view) return;
    canvas.setPointerCapture(event.pointerId);
    last = [event.clientX, event.clientY];
    canvas.style.cursor = "grabbing";
  });
  canvas.addEventListener("pointermove", (event) => {
    if (!last) return;
    editor.setView(orbit(editor.view, event.clientX - last[0], event.clientY - last[1]));
    last = [event.clientX, event.clientY];
  });
  const end = () => {
    last = null;
    canvas.style.cursor = "";
  };
  canvas.addEventListener("pointerup", end);
  canvas.addEventListener("pointercancel", end);
  canvas.addEventListener("wheel", (event) => {
    event.preventDefault();
    if (editor.view) editor.setView(zoom(editor.view, event.deltaY, editor.renderer.mesh?.bounds.radius ?? 1));
  }, { passive: false });
  const reset = () => {
    const bounds = editor.renderer.mesh?.bounds;
    if (bounds) editor.setView(framingView(bounds, editor.view?.yfovDeg ?? 30));
  };
  canvas.addEventListener("dblclick", reset);
  byId("reset-view").addEventListener("click", reset);
}
