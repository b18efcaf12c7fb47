/**
 * The NDF paint panel: the disk with horizon circle and light-angle grid, pointer painting
 * through `ndf/paint.js` with symmetry, the tool buttons, presets, import/export, and the
 * live normalization readout. Edits go through `editor.editNdf` so undo and the lit view
 * see every change.
 */

import { byId, el, fmt } from "./dom.js";
import { hexToLinear, linearToSrgb } from "../colour.js";
import { MAX_VALUE, Stroke, blurNdf, clearNdf, symmetricPoints } from "../ndf/paint.js";
import { add, axisTangent, cameraBasis, cross, dot, normalize, sub } from "../math.js";
import { PRESETS } from "../ndf/presets.js";

const VIEW_SIZE = 384;
let displayLut = null;

/** 8-bit sRGB display value of every 16-bit linear texel value (built once). */
function texelDisplayLut() {
  if (!displayLut) {
    displayLut = new Uint8ClampedArray(MAX_VALUE + 1);
    for (let v = 0; v <= MAX_VALUE; v++) displayLut[v] = Math.round(linearToSrgb(v / MAX_VALUE) * 255);
  }
  return displayLut;
}
const GRID_LIGHT_ANGLES = [30, 60, 90, 120, 150];

export class PaintPanel {
  constructor(editor) {
    this.editor = editor;
    this.canvas = byId("ndf-canvas");
    this.canvas.width = VIEW_SIZE;
    this.canvas.height = VIEW_SIZE;
    this.context = this.canvas.getContext("2d");
    this.image = document.createElement("canvas");
    this.stroke = null;
    this.hover = null;
    this.bindTools();
    this.bindPointer();
  }

  /** The brush as the tools say now. */
  brush() {
    return {
      radius: Number(byId("brush-size").value),
      hardness: Number(byId("brush-hardness").value),
      opacity: Number(byId("brush-opacity").value),
      colour: hexToLinear(byId("brush-colour").value),
      erase: byId("brush-erase").checked,
      symmetry: byId("symmetry").value,
      folds: Math.max(2, Math.min(32, Math.round(Number(byId("folds").value) || 6))),
    };
  }

  /** Disk coordinates of a pointer event over the canvas. */
  diskPoint(event) {
    const rect = this.canvas.getBoundingClientRect();
    return [((event.clientX - rect.left) / rect.width) * 2 - 1, 1 - ((event.clientY - rect.top) / rect.height) * 2];
  }

  /** Page (client) coordinates of a disk point: what tests move the mouse to. */
  clientPoint(x, y) {
    const rect = this.canvas.getBoundingClientRect();
    return { x: rect.left + ((x + 1) / 2) * rect.width, y: rect.top + ((1 - y) / 2) * rect.height };
  }

  bindPointer() {
    this.canvas.addEventListener("pointerdown", (event) => {
      if (event.button !== 0) return;
      this.canvas.setPointerCapture(event.pointerId);
      this.editor.beginNdfEdit();
      this.stroke = new Stroke(this.editor.ndf, this.brush());
      this.stroke.lineTo(...this.diskPoint(event));
      this.editor.ndfChanged();
    });
    this.canvas.addEventListener("pointermove", (event) => {
      this.hover = this.diskPoint(event);
      if (!this.stroke) {
        this.compose();
        return;
      }
      for (const e of event.getCoalescedEvents ? event.getCoalescedEvents() : [event]) this.stroke.lineTo(...this.diskPoint(e));
      this.editor.ndfChanged();
    });
    this.canvas.addEventListener("pointerleave", () => {
      this.hover = null;
      this.compose();
    });
    const end = () => {
      if (!this.stroke) return;
      this.stroke = null;
      this.editor.ndfChanged({ final: true });
    };
    this.canvas.addEventListener("pointerup", end);
    this.canvas.addEventListener("pointercancel", end);
  }

  bindTools() {
    const editor = this.editor;
    byId("undo").addEventListener("click", () => editor.undo());
    byId("redo").addEventListener("click", () => editor.redo());
    byId("clear").addEventListener("click", () => editor.editNdf((ndf) => clearNdf(ndf)));
    byId("blur").addEventListener("click", () => {
      const sigma = Math.max(0.3, Math.min(20, Number(byId("blur-sigma").value) || 1.5));
      editor.editNdf((ndf) => blurNdf(ndf, sigma));
    });
    const preset = byId("preset");
    for (const [key, { label }] of Object.entries(PRESETS)) preset.append(el("option", { value: key }, label));
    preset.value = "ggx";
    const paramLabels = () => {
      const lobe = preset.value === "beckmann" || preset.value === "ggx";
      byId("preset-a-label").hidden = !lobe;
      byId("preset-b-label").hidden = !lobe;
    };
    preset.addEventListener("change", paramLabels);
    paramLabels();
    byId("apply-preset").addEventListener("click", () => {
      const a = Number(byId("preset-a").value) || 0.3;
      const b = Number(byId("preset-b").value) || a;
      const params = { mx: a, my: b, ax: a, ay: b };
      editor.loadPreset(preset.value, params);
    });
    byId("import-ndf").addEventListener("change", async (event) => {
      const file = event.target.files[0];
      event.target.value = "";
      if (file) await editor.importNdf(file);
    });
    byId("export-ndf").addEventListener("click", () => editor.exportNdf());
    byId("ndf-size").addEventListener("change", (event) => {
      const size = Number(event.target.value);
      if (Number.isInteger(size)) editor.resizeNdf(size);
    });
    byId("normalize").addEventListener("change", (event) => editor.setParam("normalize", event.target.value));
  }

  /** Rebuild the disk image from the bitmap (sRGB display of the raw texels), then compose. */
  draw(ndf) {
    const { width, height, texels } = ndf;
    if (this.image.width !== width || this.image.height !== height) {
      this.image.width = width;
      this.image.height = height;
    }
    const pixels = new ImageData(width, height);
    const lut = texelDisplayLut();
    for (let p = 0; p < width * height; p++) {
      for (let c = 0; c < 3; c++) pixels.data[p * 4 + c] = lut[texels[p * 3 + c]];
      pixels.data[p * 4 + 3] = 255;
    }
    this.image.getContext("2d").putImageData(pixels, 0, 0);
    this.compose();
  }

  /** The disk image with the grid, symmetry guides, light markers and the brush outline. */
  compose() {
    const g = this.context;
    g.imageSmoothingEnabled = false;
    g.drawImage(this.image, 0, 0, VIEW_SIZE, VIEW_SIZE);
    this.drawGrid(g);
    this.drawLightMarkers(g);
    if (this.hover && !this.stroke) this.drawBrush(g, ...this.hover);
  }

  /** Canvas pixel of a disk point. */
  static toCanvas(x, y) {
    return [((x + 1) / 2) * VIEW_SIZE, ((1 - y) / 2) * VIEW_SIZE];
  }

  /** The brush outline at (x, y) and at every symmetric copy (a ring for rotational). */
  drawBrush(g, x, y) {
    const brush = this.brush();
    const scale = VIEW_SIZE / 2;
    g.save();
    g.strokeStyle = brush.erase ? "rgba(255, 90, 90, 0.9)" : "rgba(255, 255, 255, 0.85)";
    g.setLineDash([3, 3]);
    if (brush.symmetry === "rotational") {
      const rho = Math.hypot(x, y);
      for (const r of [Math.max(0, rho - brush.radius), rho + brush.radius]) {
        g.beginPath();
        g.arc(scale, scale, r * scale, 0, 2 * Math.PI);
        g.stroke();
      }
    } else {
      for (const [px, py] of symmetricPoints(x, y, brush.symmetry, brush.folds)) {
        const [cx, cy] = PaintPanel.toCanvas(px, py);
        g.beginPath();
        g.arc(cx, cy, brush.radius * scale, 0, 2 * Math.PI);
        g.stroke();
      }
    }
    g.restore();
  }

  /**
   * Where each light's highlight falls in the NDF for the surface point facing the viewer
   * (n = v): h = normalize(l + v) in that point's tangent frame. Painting there moves the
   * highlight seen at the middle of the mesh.
   */
  drawLightMarkers(g) {
    const editor = this.editor;
    const camera = editor.camera();
    const n = cameraBasis(camera.eye, camera.target, camera.up)[2];
    const t = axisTangent(n, editor.params.tangentAxis);
    const b = cross(n, t);
    g.save();
    g.font = "bold 11px sans-serif";
    editor.scene.lights.forEach((light, index) => {
      const l = normalize(light.type === "point" ? sub(light.vector, camera.target) : light.vector);
      const h = normalize(add(l, n));
      if (dot(h, n) <= 0 || dot(l, n) <= 0) return;
      const [cx, cy] = PaintPanel.toCanvas(dot(h, t), dot(h, b));
      g.strokeStyle = "#000";
      g.fillStyle = "#ffcc55";
      g.lineWidth = 3;
      g.strokeText(`L${index + 1}`, cx + 6, cy - 6);
      g.fillText(`L${index + 1}`, cx + 6, cy - 6);
      g.beginPath();
      g.arc(cx, cy, 4, 0, 2 * Math.PI);
      g.lineWidth = 2;
      g.stroke();
      g.fill();
    });
    g.restore();
  }

  /** Horizon circle, circles where a view-facing surface puts the highlight of a light at θ from the viewer (r = sin θ/2), axes. */
  drawGrid(g) {
    const c = VIEW_SIZE / 2;
    g.save();
    g.lineWidth = 1;
    g.strokeStyle = "rgba(120, 180, 255, 0.35)";
    g.fillStyle = "rgba(120, 180, 255, 0.7)";
    g.font = "10px sans-serif";
    for (const angle of GRID_LIGHT_ANGLES) {
      const r = Math.sin((angle * Math.PI) / 360) * c;
      g.beginPath();
      g.arc(c, c, r, 0, 2 * Math.PI);
      g.stroke();
      g.fillText(`${angle}°`, c + r * 0.707 + 2, c - r * 0.707 - 2);
    }
    g.beginPath();
    g.moveTo(0, c);
    g.lineTo(VIEW_SIZE, c);
    g.moveTo(c, 0);
    g.lineTo(c, VIEW_SIZE);
    g.stroke();
    g.strokeStyle = "rgba(255, 200, 80, 0.9)";
    g.beginPath();
    g.arc(c, c, c - 0.5, 0, 2 * Math.PI);
    g.stroke();
    g.fillStyle = "rgba(255, 200, 80, 0.9)";
    g.fillText("t →", VIEW_SIZE - 26, c - 4);
    g.fillText("b ↑", c + 4, 12);
    g.restore();
  }

  /** Show the normalization result (or its error) and isotropy. */
  showReadout(result, isotropic, error) {
    const readout = byId("ndf-readout");
    if (error) {
      readout.textContent = error;
      return;
    }
    const same = result.scale[0] === result.scale[1] && result.scale[1] === result.scale[2];
    const scale = same ? fmt(result.scale[0]) : result.scale.map((s) => fmt(s)).join(" / ");
    const integral = same ? fmt(result.integral[0]) : result.integral.map((s) => fmt(s)).join(" / ");
    readout.textContent = `disk integral ${integral} · scale ${scale} · peak ${fmt(result.peak)} · ${isotropic ? "isotropic (no tangents)" : "anisotropic (tangent frame)"}`;
  }
}

