/**
 * The analysis panel: polar lobe plots of f(l,v)(n·l) in the plane of incidence and the
 * perpendicular plane for a draggable incoming direction, and the directional albedo A(θv)
 * per channel with an energy-gain warning. All numbers come from a worker
 * (../analysis/worker.js), so strokes never wait for them; a result for a stale request is
 * dropped. Each drawn result dispatches `ndfshade-analysis` on window ({ kind, latencyMs }).
 * A 3D view of the whole lobe (a wireframe over the hemisphere of v, drag to turn it) and
 * the θh/θd image (Rusinkiewicz's half/difference angles at φd = 90°, a chosen φh).
 * With a fit chosen, the server's analytic GGX or Beckmann fit (POST /api/fit) of the NDF is
 * asked for once painting pauses, its parameters and errors are listed, and its lobe is drawn
 * over the painting's.
 */

import { byId, el, fmt } from "./dom.js";
import { fitMaterial } from "../api.js";

const FIT_DELAY_MS = 600;
const HALF_DIFF_DECADES = 4;   // the θh/θd image shows log f over this many decades below its peak
const FIT_COLOUR = "#b3b";
const MODEL_NAMES = { ggx: "GGX", beckmann: "Beckmann" };

const LUMINANCE = [0.2126, 0.7152, 0.0722];
const CHANNEL_COLOURS = ["#d33", "#2a2", "#36d"];
/** The page's text colour, so axes and labels read on the dark and the light theme. */
const ink = (canvas) => getComputedStyle(canvas).color;
const EMPTY = "empty";  // lastKey while the disk is empty

const luminance = (rgb) => rgb[0] * LUMINANCE[0] + rgb[1] * LUMINANCE[1] + rgb[2] * LUMINANCE[2];

export class AnalysisPanel {
  constructor(editor) {
    this.editor = editor;
    this.thetaI = 30;
    this.phiI = 0;
    this.phiH = 0;
    this.requestId = 0;
    this.sentAt = new Map();
    this.sentVersion = new Map();   // request id → the painting's version (editor.uploadedNdfVersion) it describes
    this.lastKey = null;
    this.staleUpTo = 0;       // answers to requests up to this id describe a painting since cleared
    this.lobe = null;
    this.albedo = null;
    this.latency = { lobe: null, halfdiff: null, albedo: null };
    this.halfDiff = null;
    const root = byId("analysis-panel");
    this.root = root;
    this.lobeCanvas = el("canvas", { id: "lobe-plot", width: 320, height: 180, title: "f(l,v)(n·l) for the incoming direction (arrow): plane of incidence solid, perpendicular plane dashed. Drag to move the light" });
    this.albedoCanvas = el("canvas", { id: "albedo-plot", width: 320, height: 150, title: "Directional albedo A(θv) per channel (solid: total, dotted: diffuse); above the grey line at 1 the material reflects more than it receives" });
    this.theta = el("input", { type: "range", id: "analysis-theta", min: "-89", max: "89", step: "1", value: String(this.thetaI), title: "θi: the incoming direction's angle from the normal" });
    this.phi = el("input", { type: "range", id: "analysis-phi", min: "0", max: "360", step: "1", value: String(this.phiI), title: "φi: the incoming direction's azimuth from the tangent t (the disk's x)" });
    this.readout = el("p", { id: "analysis-readout", className: "hint" });
    this.lobe3dCanvas = el("canvas", { id: "lobe3d-plot", width: 320, height: 170, title: "The whole lobe f(l,v)(n·l) over the hemisphere of v (luminance, radius ∝ value) for the incoming direction (arrow); drag sideways to turn the view" });
    this.turn3d = -60;   // degrees the 3D view is turned about n from l's azimuth
    this.halfDiffCanvas = el("canvas", { id: "halfdiff-plot", width: 320, height: 150, title: "The BRDF f(l,v) over the half angle θh (right) and the difference angle θd (down), Rusinkiewicz's parameterization as BRDF Explorer shows it, at φd = 90° and the chosen φh; brightness log f per channel, from 4 decades below the peak (black) to the peak (white)" });
    this.phiHalf = el("input", { type: "range", id: "analysis-phih", min: "0", max: "180", step: "1", value: "0", title: "φh: the half vector's azimuth from t for the θh/θd image (an isotropic NDF looks the same at every φh)" });
    this.fitModel = el("select", { id: "fit-model", title: "Fit an analytic NDF (anisotropic GGX or Beckmann: αx, αy, rotation) to the painting on the server and draw its lobe over the painting's" });
    [["", "off"], ["ggx", "GGX"], ["beckmann", "Beckmann"]].forEach(([value, label]) => this.fitModel.append(new Option(label, value)));
    this.fitReadout = el("p", { id: "fit-readout", className: "hint" });
    this.fits = null;        // { key, fits } of the last answer, or { key, error }
    this.fitTimer = null;
    this.fitAsked = null;
    this.warning = el("p", { id: "albedo-warning", className: "warning" });
    this.warning.hidden = true;
    root.append(this.lobeCanvas,
      el("label", { className: "slider" }, "θi "), this.theta,
      el("label", { className: "slider" }, "φi "), this.phi, this.lobe3dCanvas,
      el("label", { className: "inline" }, "analytic fit "), this.fitReadout,
      this.halfDiffCanvas, el("label", { className: "slider" }, "φh "), this.phiHalf,
      this.albedoCanvas, this.warning, this.readout);
    this.phiHalf.previousElementSibling.append(this.phiHalf);
    this.phiHalf.addEventListener("input", () => { this.phiH = Number(this.phiHalf.value); this.maybeRequest(); });
    this.fitReadout.previousElementSibling.append(this.fitModel);
    this.fitModel.addEventListener("change", () => { this.showFit(); this.maybeRequest(); });
    this.theta.previousElementSibling.append(this.theta);
    this.phi.previousElementSibling.append(this.phi);
    this.theta.addEventListener("input", () => this.setIncoming(Number(this.theta.value), this.phiI));
    this.phi.addEventListener("input", () => this.setIncoming(this.thetaI, Number(this.phi.value)));
    this.bindDrag();
    this.bind3dDrag();
    this.worker = new Worker(new URL("../analysis/worker.js", import.meta.url), { type: "module" });
    this.worker.onmessage = ({ data }) => this.receive(data);
    editor.onFrame(() => this.maybeRequest());
  }

  setIncoming(thetaI, phiI) {
    this.thetaI = Math.max(-89, Math.min(89, Math.round(thetaI)));
    this.phiI = ((Math.round(phiI) % 360) + 360) % 360;
    this.theta.value = String(this.thetaI);
    this.phi.value = String(this.phiI);
    this.maybeRequest();
  }

  /** Dragging on the lobe plot points the incoming direction at the pointer. */
  bindDrag() {
    const aim = (event) => {
      const box = this.lobeCanvas.getBoundingClientRect();
      const x = event.clientX - (box.left + box.width / 2);
      const y = (box.top + box.height * 0.9) - event.clientY;
      this.setIncoming(Math.atan2(x, Math.max(y, 1e-6)) * 180 / Math.PI, this.phiI);
    };
    this.lobeCanvas.addEventListener("pointerdown", (event) => {
      this.lobeCanvas.setPointerCapture(event.pointerId);
      aim(event);
    });
    this.lobeCanvas.addEventListener("pointermove", (event) => {
      if (this.lobeCanvas.hasPointerCapture(event.pointerId)) aim(event);
    });
  }

  /** Dragging sideways on the 3D view turns it about the normal. */
  bind3dDrag() {
    let last = null;
    this.lobe3dCanvas.addEventListener("pointerdown", (event) => {
      this.lobe3dCanvas.setPointerCapture(event.pointerId);
      last = event.clientX;
    });
    this.lobe3dCanvas.addEventListener("pointermove", (event) => {
      if (!this.lobe3dCanvas.hasPointerCapture(event.pointerId) || last === null) return;
      this.turn3d += event.clientX - last;
      last = event.clientX;
      if (this.lobe) this.drawLobe3d();
    });
  }

  /** The material's terms as the worker reads them. */
  terms() {
    const p = this.editor.params;
    return { kd: p.kd, ks: p.ks, f0: p.f0, shadowing: p.shadowing, fresnel: p.fresnel, specularConvention: p.specularConvention ?? "seed",
      masking: this.editor.masking.materialTable() };   // "shadowing": "ndf": the G1 table once it is here
  }

  /** Post a request when the NDF, the material or the incoming direction changed. */
  maybeRequest() {
    const editor = this.editor;
    if (!editor.normalized) return;
    if (editor.ndfError) {
      this.showEmpty();
      return;
    }
    const material = this.terms();
    const fit = this.currentFit();
    const key = `${editor.uploadedNdfVersion}:${editor.params.normalize}|${JSON.stringify(material)}|${this.thetaI}|${this.phiI}|${this.phiH}|${JSON.stringify(fit)}`;
    this.scheduleFit();
    if (key === this.lastKey) return;
    const lobeOnly = this.lastKey !== null && key.split("|").slice(0, 2).join("|") === this.lastKey.split("|").slice(0, 2).join("|");
    this.lastKey = key;
    const id = ++this.requestId;
    this.root.dataset.requested = String(id);
    if (!lobeOnly) this.root.dataset.albedoRequested = String(id);
    this.sentAt.set(id, performance.now());
    this.sentVersion.set(id, editor.uploadedNdfVersion);
    const { width, height } = editor.ndf;
    this.worker.postMessage({ id, lobeOnly, ndf: { data: editor.normalized.data, width, height }, material, thetaI: this.thetaI, phiI: this.phiI, phiH: this.phiH, fit });
  }

  /**
   * An empty disk: every plot cleared and saying so, the fit and the energy warning withdrawn
   * (they described the painting before), and answers still on their way ignored.
   */
  showEmpty() {
    if (this.lastKey === EMPTY) return;
    this.lastKey = EMPTY;
    this.staleUpTo = this.requestId;
    this.lobe = this.albedo = this.halfDiff = null;
    for (const canvas of [this.lobeCanvas, this.lobe3dCanvas, this.halfDiffCanvas, this.albedoCanvas]) {
      const g = canvas.getContext("2d");
      g.clearRect(0, 0, canvas.width, canvas.height);
      g.fillStyle = ink(canvas);
      g.textAlign = "center";
      g.fillText("empty NDF: paint a lobe on the disk", canvas.width / 2, canvas.height / 2);
      g.textAlign = "start";
    }
    this.warning.hidden = true;
    this.warning.textContent = "";
    clearTimeout(this.fitTimer);
    this.fitAsked = null;
    this.fits = null;
    this.fitReadout.textContent = this.fitModel.value ? "no fit: the NDF is empty" : "";
    this.fitReadout.dataset.state = this.fitModel.value ? "empty" : "off";
    this.readout.textContent = `empty NDF (painting v${this.editor.uploadedNdfVersion}): nothing to analyse`;
    this.root.dataset.state = "empty";
  }

  /** What a fit depends on: the NDF and the material's terms (the render PSNR uses them). */
  fitKey() { return `${this.editor.ndfVersion}|${JSON.stringify(this.editor.params)}`; }

  /** The chosen model's fitted parameters when they are of the current NDF, else null. */
  currentFit() {
    const model = this.fitModel.value;
    if (!model || !this.fits?.fits || this.fits.key !== this.fitKey()) return null;
    return this.fits.fits.find((f) => f.model === model) ?? null;
  }

  /** With a fit chosen, ask the server for one once the NDF or material stop changing. */
  scheduleFit() {
    const key = this.fitKey();
    if (!this.fitModel.value || this.fits?.key === key || this.fitAsked === key) return;
    this.fitAsked = key;
    this.fitReadout.dataset.state = "fitting";
    this.fitReadout.textContent = "fitting…";
    clearTimeout(this.fitTimer);
    this.fitTimer = setTimeout(async () => {
      let answer;
      try {
        answer = { key, fits: (await fitMaterial(await this.editor.materialJson())).fits };
      } catch (error) {
        answer = { key, error: error.message };
      }
      if (this.fitAsked !== key) return;   // the NDF changed meanwhile: a newer fit is on its way
      this.fitAsked = null;
      this.fits = answer;
      this.showFit();
      this.maybeRequest();
    }, FIT_DELAY_MS);
  }

  /** The fitted parameters and errors of both models (the chosen one first), or why there are none. */
  showFit() {
    const model = this.fitModel.value;
    const readout = this.fitReadout;
    if (!model) {
      readout.textContent = "";
      readout.dataset.state = "off";
      return;
    }
    if (!this.fits || this.fits.key !== this.fitKey()) return;
    if (this.fits.error) {
      readout.textContent = `no fit: ${this.fits.error}`;
      readout.dataset.state = "error";
      return;
    }
    const ordered = [...this.fits.fits].sort((a, b) => Number(b.model === model) - Number(a.model === model));
    readout.textContent = ordered.map((f) => `${MODEL_NAMES[f.model]}: αx ${fmt(f.alpha_x, 3)}, αy ${fmt(f.alpha_y, 3)}, ` +
      `rotation ${f.rotation_deg.toFixed(1)}° · misfit ${fmt(f.relative_l2, 2)} (‖D − p‖/‖p‖) · render ` +
      `${f.render_psnr_db === null ? "identical" : `${fmt(f.render_psnr_db, 3)} dB`}`).join("; ");
    readout.dataset.state = "fitted";
  }

  receive({ id, kind, result, message }) {
    if (id <= this.staleUpTo) return;   // asked before the disk was cleared
    if (kind === "error") {
      this.readout.textContent = `analysis failed: ${message}`;
      return;
    }
    const latest = kind === "albedo" ? id : this.requestId;
    if (id !== latest) return;   // a newer lobe request is on its way
    const latencyMs = performance.now() - this.sentAt.get(id);
    this.latency[kind] = latencyMs;
    if (kind === "lobe") {
      this.lobe = result;
      this.drawLobe();
      this.drawLobe3d();
    } else if (kind === "halfdiff") {
      this.halfDiff = result;
      this.drawHalfDiff();
    } else {
      this.albedo = result;
      this.drawAlbedo();
    }
    this.root.dataset[kind] = String(id);
    this.root.dataset.state = "painted";
    const delays = Object.entries(this.latency).filter(([, ms]) => ms !== null).map(([name, ms]) => `${name} ${fmt(ms, 3)} ms`);
    this.readout.textContent = `painting v${this.sentVersion.get(id)}, updated after the change: ${delays.join(", ")}`;
    window.dispatchEvent(new CustomEvent("ndfshade-analysis", { detail: { kind, latencyMs, id } }));
  }

  drawLobe() {
    const c = this.lobeCanvas, g = c.getContext("2d");
    const { anglesDeg, incidence, perpendicular } = this.lobe;
    const cx = c.width / 2, cy = c.height * 0.9, radius = Math.min(c.width / 2, c.height * 0.85) - 4;
    g.clearRect(0, 0, c.width, c.height);
    g.strokeStyle = "#bbb";
    g.setLineDash([]);
    g.beginPath();
    g.arc(cx, cy, radius, Math.PI, 2 * Math.PI);
    g.moveTo(cx - radius, cy); g.lineTo(cx + radius, cy);
    g.stroke();
    const values = [incidence, perpendicular].map((rows) => rows.map(luminance));
    const fitted = this.lobe.fit ? [this.lobe.fit.incidence, this.lobe.fit.perpendicular].map((rows) => rows.map(luminance)) : [];
    const peak = Math.max(1e-300, ...values.flat().filter(Number.isFinite), ...fitted.flat().filter(Number.isFinite));
    [...values, ...fitted].forEach((curve, k) => {
      g.strokeStyle = k >= 2 ? FIT_COLOUR : k === 0 ? "#c60" : "#06c";
      g.lineWidth = k >= 2 ? 1 : this.lobe.fit ? 2.5 : 1;   // the painting stays visible under a fit that matches it
      g.setLineDash(k % 2 === 0 ? [] : [4, 3]);
      g.beginPath();
      curve.forEach((value, i) => {
        const psi = anglesDeg[i] * Math.PI / 180, r = radius * (Number.isFinite(value) ? value : 0) / peak;
        const x = cx + r * Math.sin(psi), y = cy - r * Math.cos(psi);
        if (i === 0) g.moveTo(x, y); else g.lineTo(x, y);
      });
      g.stroke();
    });
    g.lineWidth = 1;
    const t = this.thetaI * Math.PI / 180;
    g.setLineDash([]);
    g.strokeStyle = ink(c);
    g.beginPath();
    g.moveTo(cx + radius * Math.sin(t), cy - radius * Math.cos(t));
    g.lineTo(cx, cy);
    g.stroke();
    g.fillStyle = ink(c);
    g.fillText(`peak ${fmt(peak, 3)} · θi ${this.thetaI}° φi ${this.phiI}°`, 4, 12);
    const fit = this.lobe.fit && this.currentFit();
    if (fit) {
      g.fillStyle = FIT_COLOUR;
      g.fillText(`fit ${MODEL_NAMES[fit.model]} (misfit ${fmt(fit.relative_l2, 2)})`, 4, 26);
    }
  }

  /**
   * The lobe over the hemisphere as a wireframe: each direction v scaled by its value over the
   * peak, seen from 25° above the horizon, turned `turn3d` degrees about n from l's azimuth.
   */
  drawLobe3d() {
    const c = this.lobe3dCanvas, g = c.getContext("2d");
    const { rings, segments, directions, values } = this.lobe.surface;
    const lum = values.map((rgb) => (Number.isFinite(luminance(rgb)) ? luminance(rgb) : 0));
    const peak = Math.max(1e-300, ...lum);
    const a = (this.turn3d - this.phiI) * Math.PI / 180, e = 25 * Math.PI / 180;
    const cx = c.width / 2, cy = c.height * 0.7, scale = Math.min(c.width * 0.45, c.height * 0.6);
    /** @type {(point: number[], r: number) => [number, number]} */
    const project = ([x, y, z], r) => {
      const xr = x * Math.cos(a) - y * Math.sin(a), yr = x * Math.sin(a) + y * Math.cos(a);
      return [cx + scale * r * xr, cy - scale * r * (z * Math.cos(e) + yr * Math.sin(e))];
    };
    g.clearRect(0, 0, c.width, c.height);
    g.strokeStyle = "#999";
    g.setLineDash([2, 2]);
    g.beginPath();
    for (let j = 0; j <= 64; j++) {
      const [x, y] = project([Math.cos(j * Math.PI / 32), Math.sin(j * Math.PI / 32), 0], 1);
      if (j === 0) g.moveTo(x, y); else g.lineTo(x, y);
    }
    g.stroke();
    g.setLineDash([]);
    const point = (i, j) => project(directions[i * segments + (j % segments)], lum[i * segments + (j % segments)] / peak);
    g.strokeStyle = "#c60";
    g.beginPath();
    for (let i = 1; i <= rings; i++) {       // rings of equal θv
      for (let j = 0; j <= segments; j++) (j === 0 ? g.moveTo : g.lineTo).apply(g, point(i, j));
    }
    for (let j = 0; j < segments; j++) {     // meridians of equal φv
      for (let i = 0; i <= rings; i++) (i === 0 ? g.moveTo : g.lineTo).apply(g, point(i, j));
    }
    g.stroke();
    const l = [Math.sin(this.thetaI * Math.PI / 180) * Math.cos(this.phiI * Math.PI / 180),
      Math.sin(this.thetaI * Math.PI / 180) * Math.sin(this.phiI * Math.PI / 180), Math.cos(this.thetaI * Math.PI / 180)];
    g.strokeStyle = ink(c);
    g.beginPath();
    g.moveTo(...project(l, 1));
    g.lineTo(cx, cy);
    g.stroke();
    g.fillStyle = ink(c);
    g.fillText("3D lobe (drag to turn)", 4, 12);
  }

  /** The θh/θd image, 64² texels drawn at 2× with its axes. */
  drawHalfDiff() {
    const c = this.halfDiffCanvas, g = c.getContext("2d");
    const { size, values, peak, phiH, phiD } = this.halfDiff;
    const image = new ImageData(size, size);
    for (let k = 0; k < size * size; k++) {
      for (let ch = 0; ch < 3; ch++) {
        const decades = peak > 0 && values[3 * k + ch] > 0 ? Math.log10(values[3 * k + ch] / peak) : -Infinity;
        image.data[4 * k + ch] = 255 * Math.min(1, Math.max(0, 1 + decades / HALF_DIFF_DECADES));
      }
      image.data[4 * k + 3] = 255;
    }
    const tile = new OffscreenCanvas(size, size);
    tile.getContext("2d").putImageData(image, 0, 0);
    const left = 30, top = 6, side = 2 * size;
    g.clearRect(0, 0, c.width, c.height);
    g.imageSmoothingEnabled = false;
    g.drawImage(tile, left, top, side, side);
    g.fillStyle = ink(c);
    g.fillText("θd", 4, top + 10);
    g.fillText("90°", 4, top + side);
    g.fillText("θh 0…90° →", left, top + side + 12);
    g.fillText(`f(l,v) at φd ${phiD}°, φh ${phiH}°`, left + side + 8, top + 12);
    g.fillText(`log f: peak ${fmt(peak, 3)} white,`, left + side + 8, top + 26);
    g.fillText(`1e-${HALF_DIFF_DECADES} of it black`, left + side + 8, top + 40);
  }

  drawAlbedo() {
    const c = this.albedoCanvas, g = c.getContext("2d");
    const { anglesDeg, diffuse, specular, energyGain } = this.albedo;
    const totals = specular.map((s, k) => s.map((x, ch) => x + diffuse[k][ch]));
    const top = Math.max(1.25, ...totals.flat().filter(Number.isFinite)) * 1.05;
    const left = 28, bottom = c.height - 14, w = c.width - left - 4, h = bottom - 6;
    const px = (deg) => left + w * deg / 90, py = (a) => bottom - h * Math.min(a, top) / top;
    g.clearRect(0, 0, c.width, c.height);
    g.strokeStyle = "#999";
    g.setLineDash([2, 2]);
    g.beginPath(); g.moveTo(left, py(1)); g.lineTo(left + w, py(1)); g.stroke();
    g.setLineDash([]);
    g.strokeStyle = ink(c);
    g.beginPath(); g.moveTo(left, 6); g.lineTo(left, bottom); g.lineTo(left + w, bottom); g.stroke();
    g.fillStyle = ink(c);
    g.fillText("1", 4, py(1) + 3);
    g.fillText("θv 0…90°", left + w - 50, c.height - 2);
    for (let ch = 0; ch < 3; ch++) {
      for (const [rows, dash] of [[totals, []], [diffuse, [1, 3]]]) {
        g.strokeStyle = CHANNEL_COLOURS[ch];
        g.setLineDash(dash);
        g.beginPath();
        rows.forEach((row, k) => (k === 0 ? g.moveTo : g.lineTo).call(g, px(anglesDeg[k]), py(row[ch])));
        g.stroke();
      }
    }
    g.setLineDash([]);
    this.warning.hidden = !energyGain;
    this.warning.textContent = energyGain
      ? `Energy gain: A = ${fmt(energyGain.value, 3)} at θv = ${energyGain.angleDeg}° (more light leaves than arrives)`
      : "";
  }
}
