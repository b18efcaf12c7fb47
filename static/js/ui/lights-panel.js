/**
 * Lights: up to four, each with a direction gizmo (a small sphere seen from the camera:
 * drag on it to put the light there; Shift-drag for the far hemisphere), a colour and an
 * intensity. Directions are stored in world space.
 */

import { byId, el, fmt } from "./dom.js";
import { add, cameraBasis, diskToHemisphere, dot, normalize, scale } from "../math.js";
import { hexToLinear, linearToHex } from "../colour.js";
import { MAX_LIGHTS } from "../app/state.js";

const GIZMO = 96;

export class LightsPanel {
  constructor(editor) {
    this.editor = editor;
    this.root = byId("lights");
    byId("add-light").addEventListener("click", () => {
      const lights = editor.scene.lights;
      if (lights.length >= MAX_LIGHTS) return;
      editor.setLights([...lights, { type: "directional", vector: [-1, 0.5, 1], color: [1, 1, 1], intensity: 1 }]);
    });
  }

  /** Rebuild the list (after a light is added/removed or the state is replaced). */
  render() {
    const lights = this.editor.scene.lights;
    this.root.replaceChildren(...lights.map((light, index) => this.lightRow(light, index)));
    byId("add-light").disabled = lights.length >= MAX_LIGHTS;
    this.drawGizmos();
  }

  lightRow(light, index) {
    const editor = this.editor;
    const update = (patch) => editor.setLights(editor.scene.lights.map((l, i) => (i === index ? { ...l, ...patch } : l)), false);
    const gizmo = el("canvas", { width: GIZMO, height: GIZMO, title: "drag to aim the light (Shift: behind)", className: "gizmo" });
    gizmo.dataset.index = String(index);
    const drag = (event) => {
      const rect = gizmo.getBoundingClientRect();
      const x = ((event.clientX - rect.left) / rect.width) * 2 - 1;
      const y = 1 - ((event.clientY - rect.top) / rect.height) * 2;
      const local = diskToHemisphere(x * 1.1, y * 1.1);
      if (event.shiftKey) local[2] = -local[2];
      const [right, up, backward] = this.basis();
      update({ vector: normalize(add(add(scale(right, local[0]), scale(up, local[1])), scale(backward, local[2]))) });
      this.drawGizmos();
    };
    gizmo.addEventListener("pointerdown", (event) => {
      gizmo.setPointerCapture(event.pointerId);
      drag(event);
    });
    gizmo.addEventListener("pointermove", (event) => event.buttons & 1 && drag(event));
    const colour = el("input", { type: "color", value: linearToHex(light.color), title: "light colour" });
    colour.addEventListener("input", () => update({ color: hexToLinear(colour.value) }));
    const intensity = el("input", { type: "number", min: "0", max: "1000000", step: "0.1", value: String(light.intensity), title: "intensity" });
    intensity.addEventListener("change", () => {
      const v = Number(intensity.value);
      if (Number.isFinite(v) && v >= 0) update({ intensity: v });
    });
    const remove = el("button", { type: "button", disabled: this.editor.scene.lights.length <= 1 }, "remove");
    remove.addEventListener("click", () => editor.setLights(editor.scene.lights.filter((_, i) => i !== index)));
    const header = el("div", { className: "light-head" });
    header.append(el("strong", {}, `light ${index + 1}`), remove);
    const colourLabel = el("label", {}, "colour ");
    colourLabel.append(colour);
    const intensityLabel = el("label", {}, "intensity ");
    intensityLabel.append(intensity);
    const direction = el("span", { className: "readout light-direction" });
    direction.dataset.index = String(index);
    const controls = el("div");
    controls.append(header, colourLabel, intensityLabel, direction);
    const row = el("div", { className: "light" });
    row.append(gizmo, controls);
    return row;
  }

  basis() {
    const camera = this.editor.camera();
    return cameraBasis(camera.eye, camera.target, camera.up);
  }

  /** Draw each gizmo: a shaded sphere with the light's direction as a dot (hollow when behind). */
  drawGizmos() {
    const [right, up, backward] = this.basis();
    this.root.querySelectorAll(".light-direction").forEach((label) => {
      const light = this.editor.scene.lights[Number(label.dataset.index)];
      if (light) label.textContent = `${light.type === "point" ? "at" : "towards"} ${light.vector.map((c) => fmt(c, 3)).join(", ")}`;
    });
    this.root.querySelectorAll("canvas.gizmo").forEach((canvas) => {
      const light = this.editor.scene.lights[Number(canvas.dataset.index)];
      if (!light) return;
      const d = normalize(light.vector);
      const local = [dot(d, right), dot(d, up), dot(d, backward)];
      const g = canvas.getContext("2d");
      const c = GIZMO / 2;
      const r = c / 1.1;
      g.clearRect(0, 0, GIZMO, GIZMO);
      const shade = g.createRadialGradient(c + local[0] * r * 0.6, c - local[1] * r * 0.6, r * 0.05, c, c, r);
      shade.addColorStop(0, local[2] >= 0 ? "#d8d8d8" : "#555");
      shade.addColorStop(1, "#222");
      g.fillStyle = shade;
      g.beginPath();
      g.arc(c, c, r, 0, 2 * Math.PI);
      g.fill();
      g.strokeStyle = "#ffcc55";
      g.fillStyle = linearToHex(light.color);
      g.lineWidth = 2;
      g.beginPath();
      g.arc(c + local[0] * r, c - local[1] * r, 5, 0, 2 * Math.PI);
      if (local[2] >= 0) g.fill();
      g.stroke();
    });
  }
}
