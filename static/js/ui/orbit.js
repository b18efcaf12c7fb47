/**
 * Orbit (one-pointer drag: mouse, pen or finger), zoom (wheel, or two-finger pinch) and
 * reset (double-click or button) of the lit view, all through pointer events.
 */

import { orbit, zoom, framingView } from "../app/state.js";
import { byId } from "./dom.js";

/**
 * Bind the gestures of `canvas` to a view owner (the editor, or the embed viewer): it has
 * `view`, `setView(view)`, `aspect()` and `renderer.mesh.bounds`. `resetButton` (default the
 * editor's *reset view*; null for none) frames the mesh again.
 */
export function bindOrbit(editor, canvas, resetButton = byId("reset-view")) {
  const pointers = new Map();
  let spread = null;
  const radius = () => editor.renderer.mesh?.bounds.radius ?? 1;
  const pinchSpread = () => {
    const [a, b] = [...pointers.values()];
    return Math.hypot(a[0] - b[0], a[1] - b[1]);
  };
  canvas.addEventListener("pointerdown", (event) => {
    if ((event.pointerType === "mouse" && event.button !== 0) || !editor.view) return;
    canvas.setPointerCapture(event.pointerId);
    pointers.set(event.pointerId, [event.clientX, event.clientY]);
    spread = pointers.size === 2 ? pinchSpread() : null;
    canvas.style.cursor = "grabbing";
  });
  canvas.addEventListener("pointermove", (event) => {
    const last = pointers.get(event.pointerId);
    if (!last) return;
    pointers.set(event.pointerId, [event.clientX, event.clientY]);
    if (pointers.size === 2 && spread) {
      const now = pinchSpread();
      // spreading the fingers apart by a factor f brings the camera f times closer
      if (now > 0) editor.setView(zoom(editor.view, -Math.log(now / spread) * 1000, radius()));
      spread = now;
    } else if (pointers.size === 1) {
      editor.setView(orbit(editor.view, event.clientX - last[0], event.clientY - last[1]));
    }
  });
  const end = (event) => {
    pointers.delete(event.pointerId);
    spread = null;
    if (!pointers.size) canvas.style.cursor = "";
  };
  canvas.addEventListener("pointerup", end);
  canvas.addEventListener("pointercancel", end);
  canvas.addEventListener("wheel", (event) => {
    event.preventDefault();
    if (editor.view) editor.setView(zoom(editor.view, event.deltaY, radius()));
  }, { passive: false });
  const reset = () => {
    const bounds = editor.renderer.mesh?.bounds;
    if (bounds) editor.setView(framingView(bounds, editor.view?.yfovDeg ?? 30, editor.aspect()));
  };
  canvas.addEventListener("dblclick", reset);
  resetButton?.addEventListener("click", reset);
}
