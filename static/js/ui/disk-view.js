/**
 * Zoom and pan of the paint disk: which part of the NDF's [-1, 1]² square the paint canvas
 * shows. Pure functions, so pointer mapping and zooming are testable without a page.
 */

import { clamp } from "../math.js";

export const MAX_ZOOM = 8;

/** The whole disk, unzoomed. */
export const fitView = () => ({ zoom: 1, cx: 0, cy: 0 });

/** Keep the centre where the shown square stays inside [-1, 1]². */
function clampCentre(view) {
  const room = 1 - 1 / view.zoom;
  return { zoom: view.zoom, cx: clamp(view.cx, -room, room), cy: clamp(view.cy, -room, room) };
}

/** Disk point (x, y) under canvas fractions (fx, fy) ∈ [0, 1]² (fy down). */
export function diskFromCanvas(view, fx, fy) {
  return [view.cx + (fx * 2 - 1) / view.zoom, view.cy + (1 - fy * 2) / view.zoom];
}

/** Canvas fractions (fx, fy) of disk point (x, y). */
export function canvasFromDisk(view, x, y) {
  return [((x - view.cx) * view.zoom + 1) / 2, (1 - (y - view.cy) * view.zoom) / 2];
}

/** Zoom by `factor` keeping the disk point under canvas fractions (fx, fy) fixed. */
export function zoomAt(view, factor, fx, fy) {
  const zoom = clamp(view.zoom * factor, 1, MAX_ZOOM);
  const [x, y] = diskFromCanvas(view, fx, fy);
  return clampCentre({ zoom, cx: x - (fx * 2 - 1) / zoom, cy: y - (1 - fy * 2) / zoom });
}

/** Pan by a drag of (dfx, dfy) canvas fractions: the disk moves with the pointer. */
export function panBy(view, dfx, dfy) {
  return clampCentre({ zoom: view.zoom, cx: view.cx - (dfx * 2) / view.zoom, cy: view.cy + (dfy * 2) / view.zoom });
}
