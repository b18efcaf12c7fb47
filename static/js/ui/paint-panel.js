/**
 * The NDF paint panel: the disk with horizon circle, light-angle grid and labelled axes,
 * zoom/pan (wheel, middle/right drag, pinch) and a big view, pointer painting (mouse, pen,
 * touch) through `ndf/paint.js` with symmetry, the tool buttons, presets, import/export, and
 * the live normalization readout with its warnings. Edits go through `editor.editNdf` so undo and the lit view
 * see every change.
 */

import { byId, coalescedEvents, el, fmt } from "./dom.js";
import { hexToLinear, linearToSrgb } from "../colour.js";
import { MAX_VALUE, Stroke, blurNdf, clearNdf, symmetricPoints } from "../ndf/paint.js";
import { add, axisTangent, cameraBasis, cross, dot, normalize, sub } from "../math.js";
import { PRESETS } from "../ndf/presets.js";
import { bindChecked, checkNumber, markField } from "./validation.js";
import { canvasFromDisk, diskFromCanvas, fitView, panBy, zoomAt } from "./disk-view.js";
import { LabelLayout } from "./disk-labels.js";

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
const RING_LABEL_AZIMUTHS = [45, 30, 60, 135, 315, 225];  // where on its ring an angle's label may go, first choice first
const LABEL_CSS_PX = 12;
const RING_CSS_PX = 11;
const MARKER_CSS_PX = 4;  // radius of a light's marker dot
const LIGHT = "#ffcc55";
const GOLD = "rgb(255, 205, 90)";
const RING = "rgb(150, 200, 255)";

export class PaintPanel {
  constructor(editor) {
    this.editor = editor;
    this.canvas = byId("ndf-canvas");
    this.context = this.canvas.getContext("2d");
    this.image = document.createElement("canvas");
    this.stroke = null;
    this.hover = null;
    this.drawPending = false;
    this.view = fitView();
    this.pointers = new Map();
    /** @type {{ kind: "pinch", mid: number[], spread: number } | { kind: "pan", last: number[] } | null} */
    this.gesture = null;
    this.bindTools();
    this.bindPointer();
    this.bindViewControls();
    new ResizeObserver(() => this.fitBacking()).observe(this.canvas);
    this.fitBacking();
  }

  /** Match the canvas's pixels to its CSS size (sharp grid and labels at any size). */
  fitBacking() {
    const ratio = window.devicePixelRatio || 1;
    const size = Math.max(64, Math.round((this.canvas.clientWidth || 256) * ratio));
    if (this.canvas.width !== size) {
      this.canvas.width = size;
      this.canvas.height = size;
    }
    this.compose();
  }

  /** Backing pixels per CSS pixel (labels are sized in CSS pixels). */
  get pixelRatio() { return this.canvas.width / Math.max(1, this.canvas.clientWidth || this.canvas.width); }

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

  /** Canvas fractions (0..1, y down) of a pointer event. */
  fractions(event) {
    const rect = this.canvas.getBoundingClientRect();
    return [(event.clientX - rect.left) / rect.width, (event.clientY - rect.top) / rect.height];
  }

  /** Disk coordinates of a pointer event over the canvas (through the zoom and pan). */
  diskPoint(event) {
    return diskFromCanvas(this.view, ...this.fractions(event));
  }

  /** Page (client) coordinates of a disk point: what tests move the mouse to. */
  clientPoint(x, y) {
    const rect = this.canvas.getBoundingClientRect();
    const [fx, fy] = canvasFromDisk(this.view, x, y);
    return { x: rect.left + fx * rect.width, y: rect.top + fy * rect.height };
  }

  setView(view) {
    this.view = view;
    byId("disk-zoom").textContent = `${fmt(view.zoom, 2)}×`;
    this.compose();
  }

  bindViewControls() {
    this.canvas.addEventListener("wheel", (event) => {
      event.preventDefault();
      this.setView(zoomAt(this.view, Math.exp(-event.deltaY * 0.002), ...this.fractions(event)));
    }, { passive: false });
    this.canvas.addEventListener("contextmenu", (event) => event.preventDefault());
    byId("disk-zoom-in").addEventListener("click", () => this.setView(zoomAt(this.view, 1.5, 0.5, 0.5)));
    byId("disk-zoom-out").addEventListener("click", () => this.setView(zoomAt(this.view, 1 / 1.5, 0.5, 0.5)));
    byId("disk-fit").addEventListener("click", () => this.setView(fitView()));
    byId("disk-enlarge").addEventListener("click", () => this.toggleBig());
  }

  /** Move the disk between the panel and the big slot beside the lit view. */
  toggleBig() {
    const wrap = byId("disk-wrap");
    const big = !document.body.classList.contains("disk-big");
    document.body.classList.toggle("disk-big", big);
    (big ? byId("big-disk-slot") : byId("disk-home")).append(wrap);
    byId("big-disk-slot").hidden = !big;
    byId("disk-enlarge").textContent = big ? "shrink" : "enlarge";
    byId("disk-enlarge").setAttribute("aria-pressed", String(big));
  }

  /**
   * Pointers on the disk: one paints (left button, pen or finger); middle/right button or
   * Alt-drag pans; two fingers pinch-zoom and pan (a stroke begun by the first finger is
   * taken back, as it was the start of a gesture, not a dab).
   */
  bindPointer() {
    const canvas = this.canvas;
    canvas.addEventListener("pointerdown", (event) => {
      canvas.setPointerCapture(event.pointerId);
      this.pointers.set(event.pointerId, this.fractions(event));
      if (this.pointers.size === 2) {
        if (this.stroke) {
          this.stroke = null;
          this.editor.cancelEdit();
        }
        this.gesture = { kind: "pinch", ...this.pinchState() };
        return;
      }
      if (this.pointers.size > 2) return;
      if (event.button === 1 || event.button === 2 || event.altKey) {
        this.gesture = { kind: "pan", last: this.fractions(event) };
        return;
      }
      if (event.button !== 0) return;
      this.editor.beginNdfEdit();
      this.stroke = new Stroke(this.editor.ndf, this.brush());
      this.stroke.lineTo(...this.diskPoint(event));
      this.editor.ndfChanged();
    });
    canvas.addEventListener("pointermove", (event) => {
      if (this.pointers.has(event.pointerId)) this.pointers.set(event.pointerId, this.fractions(event));
      this.hover = this.diskPoint(event);
      this.showPointer(this.hover);
      if (this.gesture?.kind === "pinch" && this.pointers.size === 2) {
        const now = this.pinchState();
        let view = panBy(this.view, now.mid[0] - this.gesture.mid[0], now.mid[1] - this.gesture.mid[1]);
        if (this.gesture.spread > 0) view = zoomAt(view, now.spread / this.gesture.spread, ...now.mid);
        this.gesture = { kind: "pinch", ...now };
        this.setView(view);
        return;
      }
      if (this.gesture?.kind === "pan") {
        const here = this.fractions(event);
        this.setView(panBy(this.view, here[0] - this.gesture.last[0], here[1] - this.gesture.last[1]));
        this.gesture.last = here;
        return;
      }
      if (!this.stroke) {
        this.compose();
        return;
      }
      for (const e of coalescedEvents(event)) this.stroke.lineTo(...this.diskPoint(e));  // every point, one frame
      this.editor.ndfChanged();
    });
    canvas.addEventListener("pointerleave", () => {
      this.hover = null;
      this.showPointer(null);
      this.compose();
    });
    const end = (event) => {
      this.pointers.delete(event.pointerId);
      if (this.pointers.size === 0) this.gesture = null;
      if (!this.stroke) return;
      this.stroke = null;
      this.editor.ndfChanged({ final: true });
    };
    canvas.addEventListener("pointerup", end);
    canvas.addEventListener("pointercancel", end);
  }

  /** Midpoint and spread of the two pointers of a pinch (canvas fractions). */
  pinchState() {
    const [a, b] = [...this.pointers.values()];
    return { mid: [(a[0] + b[0]) / 2, (a[1] + b[1]) / 2], spread: Math.hypot(a[0] - b[0], a[1] - b[1]) };
  }

  /** What a dab under the pointer means, in words. */
  showPointer(point) {
    const readout = byId("disk-pointer");
    if (!point) {
      readout.textContent = "Point at the disk to see what a dab there does to the highlight.";
      return;
    }
    const [x, y] = point;
    const r = Math.hypot(x, y);
    if (r > 1) {
      readout.textContent = `x ${fmt(x, 2)}, y ${fmt(y, 2)}: outside the disk (no half vector here)`;
      return;
    }
    const tilt = (Math.asin(r) * 180) / Math.PI;
    readout.textContent = `x ${fmt(x, 2)}, y ${fmt(y, 2)}: facets tilted ${fmt(tilt, 3)}° from the normal; lights the point facing you when the light is ${fmt(2 * tilt, 3)}° off your view`;
  }

  bindTools() {
    const editor = this.editor;
    byId("undo").addEventListener("click", () => editor.undo());
    byId("redo").addEventListener("click", () => editor.redo());
    byId("clear").addEventListener("click", () => editor.editNdf((ndf) => clearNdf(ndf)));
    const sigmaOk = bindChecked(byId("blur-sigma"), (text) => checkNumber(text, { min: 0.3, max: 20 }), () => {});
    byId("blur").addEventListener("click", () => {
      if (sigmaOk()) editor.editNdf((ndf) => blurNdf(ndf, Number(byId("blur-sigma").value)));
    });
    bindChecked(byId("folds"), (text) => checkNumber(text, { min: 2, max: 32, integer: true }), () => this.compose());
    for (const [range, number] of [["brush-size", "brush-size-value"], ["brush-hardness", "brush-hardness-value"], ["brush-opacity", "brush-opacity-value"]]) {
      pairSlider(byId(range), byId(number), () => this.compose());
    }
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
    const roughness = (text) => checkNumber(text, { min: 0.01, max: 1 });
    const aOk = bindChecked(byId("preset-a"), roughness, () => {});
    const bOk = bindChecked(byId("preset-b"), roughness, () => {});
    byId("apply-preset").addEventListener("click", () => {
      const lobe = preset.value === "beckmann" || preset.value === "ggx";
      if (lobe && !(Number(aOk()) & Number(bOk()))) return; // & runs both checks: each field shows its state
      const a = Number(byId("preset-a").value);
      const b = Number(byId("preset-b").value);
      editor.loadPreset(preset.value, { mx: a, my: b, ax: a, ay: b });
    });
    byId("import-ndf").addEventListener("change", async (event) => {
      const file = event.target.files[0];
      event.target.value = "";
      if (file) await editor.importNdf(file);
    });
    byId("export-ndf").addEventListener("click", () => editor.exportNdf());
    this.bindInfer(editor);
    byId("ndf-size").addEventListener("change", (event) => {
      const size = Number(event.target.value);
      if (Number.isInteger(size)) editor.resizeNdf(size);
    });
    byId("normalize").addEventListener("change", (event) => editor.setParam("normalize", event.target.value));
  }

  /** The photo row: a chosen PNG/JPEG proposes the circle (its centre, 45% of its shorter side); "infer NDF" sends it. */
  bindInfer(editor) {
    let photo = null;
    const circle = () => ["infer-cx", "infer-cy", "infer-r"].map((id) => Number(byId(id).value));
    byId("infer-photo").addEventListener("change", async (event) => {
      photo = event.target.files[0] ?? null;
      event.target.value = "";
      byId("infer-run").disabled = !photo;
      if (!photo || !/^image\/(png|jpeg)$/.test(photo.type)) return;
      try {
        const { width, height } = await createImageBitmap(photo);
        [width / 2, height / 2, 0.45 * Math.min(width, height)].forEach((v, i) => { byId(["infer-cx", "infer-cy", "infer-r"][i]).value = String(v); });
      } catch { /* the server names what is wrong with it */ }
    });
    byId("infer-run").addEventListener("click", async () => {
      const [cx, cy, r] = circle();
      if (!photo || ![cx, cy, r].every(Number.isFinite) || !(r > 0)) { markField(byId("infer-r"), "centre and radius in pixels"); return; }
      byId("infer-run").disabled = true;
      markField(byId("infer-r"), null);
      try { await editor.inferFromPhoto(photo, [cx, cy, r]); } finally { byId("infer-run").disabled = false; }
    });
  }

  /** Redraw the disk from the editor's bitmap on the next animation frame (a burst of edits costs one redraw). */
  scheduleDraw() {
    if (this.drawPending) return;
    this.drawPending = true;
    requestAnimationFrame(() => {
      this.drawPending = false;
      this.draw(this.editor.ndf);
    });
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

  /** The disk image (through zoom and pan) with the grid, light markers, their labels and the brush outline. */
  compose() {
    const g = this.context;
    const size = this.canvas.width;
    g.fillStyle = "#000";
    g.fillRect(0, 0, size, size);
    if (this.image.width > 0) {
      g.imageSmoothingEnabled = false;
      const [x0, y0] = this.toCanvas(-1, 1);
      const [x1, y1] = this.toCanvas(1, -1);
      g.drawImage(this.image, x0, y0, x1 - x0, y1 - y0);
    }
    this.drawGrid(g);
    const markers = this.lightMarkers();
    this.drawMarkers(g, markers);
    const labels = this.layoutLabels(g, markers);
    for (const label of labels) this.drawLabel(g, label);
    const k = this.pixelRatio;
    /** Where each label lies, in CSS pixels of the canvas (what the tests check for overlaps). */
    this.labelBoxes = labels.map(({ text, box }) => ({ text, left: box.left / k, top: box.top / k, right: box.right / k, bottom: box.bottom / k }));
    if (this.hover) this.drawBrush(g, ...this.hover);
  }

  /** Canvas pixel of a disk point. */
  toCanvas(x, y) {
    const [fx, fy] = canvasFromDisk(this.view, x, y);
    return [fx * this.canvas.width, fy * this.canvas.height];
  }

  /** Canvas pixels per disk unit. */
  get diskScale() { return (this.canvas.width / 2) * this.view.zoom; }

  /** The font of a label `cssPx` CSS pixels high. */
  labelFont(cssPx) {
    return `600 ${cssPx * this.pixelRatio}px system-ui, sans-serif`;
  }

  /** A placed label (disk-labels.js): text with a dark halo. */
  drawLabel(g, { text, px, x, y, align, colour = LIGHT }) {
    g.save();
    g.font = this.labelFont(px);
    g.textAlign = align;
    g.lineJoin = "round";
    g.lineWidth = 3 * this.pixelRatio;
    g.strokeStyle = "rgba(0, 0, 0, 0.85)";
    g.strokeText(text, x, y);
    g.fillStyle = colour;
    g.fillText(text, x, y);
    g.restore();
  }

  /** The brush outline at (x, y) and at every symmetric copy (a ring for rotational). */
  drawBrush(g, x, y) {
    const brush = this.brush();
    const scale = this.diskScale;
    g.save();
    g.lineWidth = Math.max(1, this.pixelRatio);
    g.strokeStyle = brush.erase ? "rgba(255, 90, 90, 0.95)" : "rgba(255, 255, 255, 0.9)";
    g.setLineDash([4 * this.pixelRatio, 3 * this.pixelRatio]);
    if (brush.symmetry === "rotational") {
      const rho = Math.hypot(x, y);
      const [cx, cy] = this.toCanvas(0, 0);
      for (const r of [Math.max(0, rho - brush.radius), rho + brush.radius]) {
        g.beginPath();
        g.arc(cx, cy, r * scale, 0, 2 * Math.PI);
        g.stroke();
      }
    } else {
      for (const [px, py] of symmetricPoints(x, y, brush.symmetry, brush.folds)) {
        const [cx, cy] = this.toCanvas(px, py);
        g.beginPath();
        g.arc(cx, cy, brush.radius * scale, 0, 2 * Math.PI);
        g.stroke();
      }
    }
    g.restore();
  }

  /**
   * Where each light's highlight falls in the NDF for the surface point facing the viewer
   * (n = v): h = normalize(l + v) in that point's tangent frame, as canvas pixels { name, x, y }.
   * Painting there moves the highlight seen at the middle of the mesh. A light behind that point
   * (a rim light) has no marker; `lightsWithoutMarker` names it (a line at the disk's foot says why).
   */
  lightMarkers() {
    const editor = this.editor;
    const camera = editor.camera();
    const n = cameraBasis(camera.eye, camera.target, camera.up)[2];
    const t = axisTangent(n, editor.params.tangentAxis);
    const b = cross(n, t);
    const markers = [];
    this.lightsWithoutMarker = [];
    editor.scene.lights.forEach((light, index) => {
      const name = `L${index + 1}`;
      const l = normalize(light.type === "point" ? sub(light.vector, camera.target) : light.vector);
      const h = normalize(add(l, n));
      if (dot(h, n) <= 0 || dot(l, n) <= 0) {
        this.lightsWithoutMarker.push(name);
        return;
      }
      const [x, y] = this.toCanvas(dot(h, t), dot(h, b));
      markers.push({ name, x, y });
    });
    return markers;
  }

  drawMarkers(g, markers) {
    const k = this.pixelRatio;
    g.save();
    g.strokeStyle = "#000";
    g.fillStyle = "#ffcc55";
    g.lineWidth = 2 * k;
    for (const { x, y } of markers) {
      g.beginPath();
      g.arc(x, y, MARKER_CSS_PX * k, 0, 2 * Math.PI);
      g.stroke();
      g.fill();
    }
    g.restore();
  }

  /**
   * Every label of the disk, placed so none covers another or a marker, most important first: the
   * rim-light line, the axes (at their ends where free), the lights' names (at a free corner of
   * their markers), then the rings' angles (an angle with no free place is left out).
   */
  layoutLabels(g, markers) {
    const k = this.pixelRatio;
    const size = this.canvas.width;
    const measure = (text, px) => {
      g.font = this.labelFont(px);
      const m = g.measureText(text);
      return { width: m.width, ascent: m.fontBoundingBoxAscent, descent: m.fontBoundingBoxDescent };
    };
    const layout = new LabelLayout(measure, { left: 0, top: 0, right: size, bottom: size }, 1.5 * k);
    const behind = this.lightsWithoutMarker;
    if (behind.length) {
      const text = `${behind.join(", ")}: behind the mesh, no marker — ${behind.length > 1 ? "they light" : "it lights"} the rim only`;
      const px = Math.min(RING_CSS_PX, (RING_CSS_PX * (size - 12 * k)) / measure(text, RING_CSS_PX).width);  // smaller on a small disk, never cut
      layout.place(text, px, [{ x: 6 * k, y: size - 4 * k, h: "left", v: "above" }], { required: true, colour: LIGHT });
    }
    const reach = (MARKER_CSS_PX + 1) * k;
    for (const { x, y } of markers) layout.block({ left: x - reach, right: x + reach, top: y - reach, bottom: y + reach });
    const [cx, cy] = this.toCanvas(0, 0);
    const scale = this.diskScale;
    const tangentX = Math.min(this.toCanvas(1, 0)[0], size) - 4 * k;
    const tangentAt = (x) => [{ x, y: cy - 2 * k, h: "right", v: "above" }, { x, y: cy + 2 * k, h: "right", v: "below" }];
    layout.place("along the tangent →", LABEL_CSS_PX, [tangentX, tangentX - 0.25 * scale, tangentX - 0.5 * scale].flatMap(tangentAt), { required: true, colour: GOLD });
    const acrossY = Math.max(this.toCanvas(0, 1)[1], 0) + 4 * k;
    const acrossAt = (y) => [{ x: cx + 6 * k, y, h: "left", v: "below" }, { x: cx - 6 * k, y, h: "right", v: "below" }];
    layout.place("↑ across", LABEL_CSS_PX, [acrossY, acrossY + 0.15 * scale].flatMap(acrossAt), { required: true, colour: GOLD });
    const d = (MARKER_CSS_PX + 2) * k;
    for (const { name, x, y } of markers) {
      const corners = [{ h: "left", v: "above", sx: 1, sy: -1 }, { h: "left", v: "below", sx: 1, sy: 1 },
        { h: "right", v: "above", sx: -1, sy: -1 }, { h: "right", v: "below", sx: -1, sy: 1 }];
      layout.place(name, LABEL_CSS_PX, corners.map(({ h, v, sx, sy }) => ({ x: x + sx * d, y: y + sy * d, h, v })), { required: true, colour: LIGHT });
    }
    for (const angle of GRID_LIGHT_ANGLES) {
      const r = Math.sin((angle * Math.PI) / 360) * scale;
      const places = RING_LABEL_AZIMUTHS.map((deg) => {
        const [c, s] = [Math.cos((deg * Math.PI) / 180), Math.sin((deg * Math.PI) / 180)];
        return { x: cx + r * c + Math.sign(c) * 3 * k, y: cy - r * s - Math.sign(s) * 3 * k, h: c >= 0 ? "left" : "right", v: s >= 0 ? "above" : "below" };
      });
      layout.place(`${angle}°`, RING_CSS_PX, places, { colour: RING });
    }
    return layout.labels;
  }

  /** Horizon circle, circles where a view-facing surface puts the highlight of a light at θ from the viewer (r = sin θ/2), and the axes. */
  drawGrid(g) {
    const size = this.canvas.width;
    const [cx, cy] = this.toCanvas(0, 0);
    const scale = this.diskScale;
    g.save();
    g.lineWidth = this.pixelRatio;
    g.strokeStyle = "rgba(120, 180, 255, 0.45)";
    for (const angle of GRID_LIGHT_ANGLES) {
      g.beginPath();
      g.arc(cx, cy, Math.sin((angle * Math.PI) / 360) * scale, 0, 2 * Math.PI);
      g.stroke();
    }
    g.beginPath();
    g.moveTo(0, cy);
    g.lineTo(size, cy);
    g.moveTo(cx, 0);
    g.lineTo(cx, size);
    g.stroke();
    g.strokeStyle = "rgba(255, 200, 80, 0.9)";
    g.beginPath();
    g.arc(cx, cy, scale - 0.5, 0, 2 * Math.PI);
    g.stroke();
    g.restore();
  }

  /** Show the normalization result (or its error), isotropy, and the warnings about the NDF. */
  showReadout(result, isotropic, error, advice = { warnings: [] }) {
    const readout = byId("ndf-readout");
    const warning = byId("ndf-warning");
    warning.hidden = advice.warnings.length === 0;
    warning.textContent = advice.warnings.join(" ");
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

/**
 * A range slider with a number field beside it showing its value; typing a valid number
 * moves the slider (and fires its `input`), an invalid one is marked and explained.
 */
export function pairSlider(range, number, onChange = () => {}) {
  const show = () => {
    number.value = range.value;
    markField(number, null);
  };
  show();
  range.addEventListener("input", () => {
    show();
    onChange();
  });
  bindChecked(number, (text) => checkNumber(text, { min: Number(range.min), max: Number(range.max) }), (value) => {
    range.value = String(value);
    range.dispatchEvent(new Event("input", { bubbles: true }));
    number.value = String(value);
  }, { live: true });
}
