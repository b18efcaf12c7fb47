/**
 * Paint on the lit view: a stroke on the mesh paints the NDF at the disk point (h·t, h·b)
 * of the chosen light's half vector at each pixel under the brush, in that pixel's tangent
 * frame — so the highlight appears where the brush is. The coordinates come from an
 * auxiliary render of the current variant (view_coords.frag, the model's own functions),
 * drawn once per view/light/frame change and read back, so a stroke costs no extra draws.
 *
 * The brush is the paint panel's (its size is a radius on the disk, as there; symmetry
 * applies to the disk point), and strokes go through the same Stroke and undo history.
 * While the pointer is over the mesh, the paint panel outlines the brush where it will land.
 */

import { byId, coalescedEvents, el } from "../ui/dom.js";
import { Stroke } from "../ndf/paint.js";
import { createFloatTarget, readFloatTarget } from "../gl/context.js";
import { makeVariant, variantAttributes } from "../gl/variant.js";

const STEP_PX = 1.5;  // pointer samples along a move, so the disk path follows the mesh

/**
 * Where a width×height image fills the canvas on the page (its CSS box, letterboxed by
 * object-fit: contain); the editor passes its full-resolution size, which a frame drawn at
 * a lower resolution while dragging covers the same way.
 */
export function contentBox(canvas, width = canvas.width, height = canvas.height) {
  const rect = canvas.getBoundingClientRect();
  const scale = Math.min(rect.width / width, rect.height / height);
  return { left: rect.left + (rect.width - width * scale) / 2, top: rect.top + (rect.height - height * scale) / 2, scale };
}

export class ViewPaint {
  constructor(editor, canvas) {
    this.editor = editor;
    this.canvas = canvas;
    this.toggle = byId("view-paint");
    this.lightMenu = byId("view-paint-light");
    this.coords = null;
    this.stroke = null;
    this.lastPoint = null;
    this.toggle.addEventListener("change", () => {
      canvas.classList.toggle("painting", this.toggle.checked);
      if (!this.toggle.checked) this.hover(null);
    });
    this.lightMenu.addEventListener("change", () => this.hover(null));
    editor.onFrame(() => this.syncLights());
    this.syncLights();
    // Capture phase on the canvas runs before the orbit controls' listeners: while painting,
    // a left drag paints (Alt-drag still orbits).
    canvas.addEventListener("pointerdown", (event) => this.down(event), { capture: true });
    canvas.addEventListener("pointermove", (event) => this.move(event), { capture: true });
    canvas.addEventListener("pointerup", () => this.end(), { capture: true });
    canvas.addEventListener("pointercancel", () => this.end(), { capture: true });
    canvas.addEventListener("pointerleave", () => this.hover(null));
  }

  get active() { return this.toggle.checked; }

  lightIndex() { return Math.min(Number(this.lightMenu.value) || 0, this.editor.scene.lights.length - 1); }

  /** Keep the light menu at one entry per light (L1 … Ln), keeping the choice. */
  syncLights() {
    const count = this.editor.scene.lights.length;
    if (this.lightMenu.options.length === count) return;
    const chosen = Math.min(Number(this.lightMenu.value) || 0, count - 1);
    this.lightMenu.replaceChildren(...this.editor.scene.lights.map((_, i) => el("option", { value: String(i) }, `L${i + 1}`)));
    this.lightMenu.value = String(chosen);
  }

  /** The variant the coordinates are rendered with: the view's, every light kept, always with a tangent frame. */
  coordsVariant() {
    return makeVariant({ ...this.editor.fullVariant(), anisotropic: true, tangentFromUv: this.editor.params.tangentSource === "uv", diffuseTexture: false });
  }

  /**
   * The read-back coordinate image for the current view, light and frame (cached), or null
   * while the mesh still lacks an attribute the frame needs (UV tangents of a mesh loaded for
   * an isotropic NDF): that load is started, and painting waits for it.
   */
  coordinates() {
    const editor = this.editor;
    const variant = this.coordsVariant();
    if (!editor.renderer.meshServes(variant)) {
      editor.ensureMesh(variantAttributes(variant));
      return null;
    }
    const [width, height] = editor.canvasSize();  // full resolution, whatever scale the frames are drawn at during a stroke
    const light = this.lightIndex();
    const key = JSON.stringify([width, height, light, editor.camera(), editor.scene.lights, editor.params.tangentAxis,
      editor.params.tangentSource, editor.tier(), editor.render.vertexNdfCoords]);
    if (this.coords?.key === key && this.coords.mesh === editor.renderer.mesh) return this.coords;
    const target = createFloatTarget(editor.gl, width, height);
    try {
      editor.renderer.drawCoords(target, { ...editor.frameSpec(), variant, lights: editor.scene.lights }, light);
      this.coords = { key, mesh: editor.renderer.mesh, width, height, data: readFloatTarget(editor.gl, target) };
    } finally {
      target.dispose();
    }
    return this.coords;
  }

  /**
   * Canvas pixel coordinates of a client point.
   * @returns {[number, number]}
   */
  pixelOf(clientX, clientY) {
    const { left, top, scale } = contentBox(this.canvas, ...this.editor.canvasSize());
    return [(clientX - left) / scale, (clientY - top) / scale];
  }

  /** Disk point (x, y) under canvas pixel (px, py), or null off the mesh or where the light gives no highlight. */
  diskPointAt(px, py) {
    const coords = this.coordinates();
    if (!coords) return null;
    const { width, height, data } = coords;
    const j = Math.floor(px);
    const i = Math.floor(py);
    if (i < 0 || j < 0 || i >= height || j >= width) return null;
    const k = (i * width + j) * 4;
    return data[k + 3] > 0 && data[k + 2] > 0 ? [data[k], data[k + 1]] : null;
  }

  /** Show where the brush lands on the disk (null: nothing). */
  hover(point) {
    const panel = this.editor.paintPanel;
    if (!panel || (point === null && panel.hover === null)) return;
    panel.hover = point;
    panel.compose();
  }

  down(event) {
    if (!this.active || event.button !== 0 || event.altKey || !this.editor.renderer.mesh) return;
    event.stopImmediatePropagation();
    event.preventDefault();
    this.canvas.setPointerCapture(event.pointerId);
    this.stroke = { brush: this.editor.paintPanel.brush(), painter: null };
    this.lastPoint = null;
    this.paintTo(this.pixelOf(event.clientX, event.clientY));
  }

  move(event) {
    if (!this.active) return;
    if (!this.stroke) {
      if (event.buttons === 0) this.hover(this.diskPointAt(...this.pixelOf(event.clientX, event.clientY)));
      return;
    }
    event.stopImmediatePropagation();
    for (const e of coalescedEvents(event)) this.paintTo(this.pixelOf(e.clientX, e.clientY));
  }

  /** Continue the stroke to a canvas pixel: sample the way there, paint each disk point, lift over gaps. */
  paintTo([px, py]) {
    const [lx, ly] = this.lastPoint ?? [px, py];
    const steps = Math.max(1, Math.ceil(Math.hypot(px - lx, py - ly) / STEP_PX));
    let painted = false;
    for (let s = this.lastPoint ? 1 : steps; s <= steps; s++) {
      const point = this.diskPointAt(lx + ((px - lx) * s) / steps, ly + ((py - ly) * s) / steps);
      if (!point) {
        this.stroke.painter?.lift();
        continue;
      }
      if (!this.stroke.painter) {
        this.editor.beginNdfEdit();  // the first dab on the mesh makes the stroke one undoable edit
        this.stroke.painter = new Stroke(this.editor.ndf, this.stroke.brush);
      }
      this.stroke.painter.lineTo(...point);
      this.editor.paintPanel.hover = point;  // the panel outlines the brush there on its next draw
      painted = true;
    }
    this.lastPoint = [px, py];
    if (painted) this.editor.ndfChanged();
  }

  end() {
    if (!this.stroke) return;
    const painted = Boolean(this.stroke.painter);
    this.stroke = null;
    this.lastPoint = null;
    if (painted) this.editor.ndfChanged({ final: true });
  }
}
