/**
 * Orbit (one-pointer drag: mouse, pen or finger), zoom (wheel, or two-finger pinch: the camera
 * distance follows the fingers' distance ratio, at most PINCH_MAX_FACTOR× per gesture), turning the
 * environment (Shift + drag sideways, as in Substance) and reset (double-click or button) of the
 * lit view, all through pointer events.
 */

import { orbit, zoom, framingView } from "../app/state.js";
import { byId } from "./dom.js";
import { clamp } from "../math.js";

export const ENV_TURN_DEG_PER_PX = 0.5;  // Shift + drag: the environment turns this much per pixel sideways
export const PINCH_MAX_FACTOR = 4;  // one pinch moves the camera at most this many times closer or further

/**
 * Camera distance ratio (new / at the gesture's start) of a pinch whose fingers went from
 * `startSpread` to `spread` apart: fingers f times further apart bring the camera f times closer,
 * within PINCH_MAX_FACTOR either way, so one gesture moves the camera at most that much.
 */
export function pinchRatio(startSpread, spread) {
  return clamp(startSpread / spread, 1 / PINCH_MAX_FACTOR, PINCH_MAX_FACTOR);
}

/** `degrees` wrapped into the rotation field's range, −180 … 180, whole degrees. */
export const wrapDegrees = (degrees) => Math.round(((((degrees + 180) % 360) + 360) % 360) - 180);

/**
 * Bind the gestures of `canvas` to a view owner (the editor, or the embed viewer): it has
 * `view`, `setView(view)`, `aspect()` and `renderer.mesh.bounds`. `resetButton` (default the
 * editor's *reset view*; null for none) frames the mesh again.
 */
export function bindOrbit(editor, canvas, resetButton = byId("reset-view")) {
  const pointers = new Map();
  let pinch = null;  // { spread, distance }: the fingers' and the camera's distance when the second finger came down
  let turning = false;  // this Shift + drag has turned the environment (one undo step per gesture)
  const radius = () => editor.renderer.mesh?.bounds.radius ?? 1;
  const pinchSpread = () => {
    const [a, b] = [...pointers.values()];
    return Math.hypot(a[0] - b[0], a[1] - b[1]);
  };
  canvas.addEventListener("pointerdown", (event) => {
    if ((event.pointerType === "mouse" && event.button !== 0) || !editor.view) return;
    canvas.setPointerCapture(event.pointerId);
    pointers.set(event.pointerId, [event.clientX, event.clientY]);
    pinch = pointers.size === 2 ? { spread: pinchSpread(), distance: editor.view.distance } : null;
    canvas.style.cursor = event.shiftKey && editor.scene?.environment ? "ew-resize" : "grabbing";
  });
  canvas.addEventListener("pointermove", (event) => {
    const last = pointers.get(event.pointerId);
    if (!last) return;
    pointers.set(event.pointerId, [event.clientX, event.clientY]);
    if (pointers.size === 2 && pinch?.spread > 0) {
      const now = pinchSpread();
      // from the gesture's start, so the ratio is exact whatever the steps; zoom keeps the near and far limits
      const start = { ...editor.view, distance: pinch.distance };
      if (now > 0) editor.setView(zoom(start, Math.log(pinchRatio(pinch.spread, now)) * 1000, radius()));
    } else if (pointers.size === 1 && event.shiftKey && editor.scene?.environment && editor.setEnvironment) {
      const environment = editor.scene.environment;
      const rotationDeg = wrapDegrees(environment.rotationDeg + (event.clientX - last[0]) * ENV_TURN_DEG_PER_PX);
      if (rotationDeg !== environment.rotationDeg) {
        editor.setEnvironment({ ...environment, rotationDeg }, "environment:rotation", { record: !turning });
        turning = true;
      } else pointers.set(event.pointerId, last);  // under a whole degree: the motion adds up until it is one
    } else if (pointers.size === 1) {
      editor.setView(orbit(editor.view, event.clientX - last[0], event.clientY - last[1]));
    }
  });
  const end = (event) => {
    pointers.delete(event.pointerId);
    pinch = null;
    turning = false;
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
