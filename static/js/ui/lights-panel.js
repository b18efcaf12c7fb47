/**
 * Lights: up to four, directional or point, each with a direction gizmo (a small sphere
 * seen from the camera: drag on it to put the light there; Shift-drag for the far
 * hemisphere; a point light keeps its distance from the view's target), a colour, an
 * intensity and its direction or position as numbers. Invalid numbers are marked and
 * explained beside the field, never applied. Vectors are stored in world space.
 */

import { byId, el, fmt } from "./dom.js";
import { add, cameraBasis, diskToHemisphere, dot, length, normalize, scale, sub } from "../math.js";
import { hexToLinear, linearToHex } from "../colour.js";
import { MAX_LIGHTS } from "../app/state.js";
import { bindChecked, checkNumber, checkVec3 } from "./validation.js";

const GIZMO = 96;
const POINT_DISTANCE = 3;

export class LightsPanel {
  constructor(editor) {
    this.editor = editor;
    this.root = byId("lights");
    const add = (light) => {
      const lights = editor.scene.lights;
      if (lights.length < MAX_LIGHTS) editor.setLights([...lights, light]);
    };
    byId("add-light").addEventListener("click", () => add({ type: "directional", vector: [-1, 0.5, 1], color: [1, 1, 1], intensity: 1 }));
    byId("add-point-light").addEventListener("click", () => add({ type: "point", vector: [-2, 1.5, 2], color: [1, 1, 1], intensity: 1 }));
  }

  /** Rebuild the list (after a light is added/removed or the state is replaced). */
  render() {
    const lights = this.editor.scene.lights;
    this.root.replaceChildren(...lights.map((light, index) => this.lightRow(light, index)));
    byId("add-light").disabled = lights.length >= MAX_LIGHTS;
    byId("add-point-light").disabled = lights.length >= MAX_LIGHTS;
    this.drawGizmos();
  }

  /** A point light's position for a direction from the target (keeping its distance). */
  pointPosition(light, direction) {
    const target = this.editor.camera().target;
    const distance = length(sub(light.vector, target)) || POINT_DISTANCE;
    return add(target, scale(direction, distance));
  }

  lightRow(light, index) {
    const editor = this.editor;
    const update = (patch, key) => editor.setLights(editor.scene.lights.map((l, i) => (i === index ? { ...l, ...patch } : l)), false, key && `light${index}.${key}`);
    const gizmo = el("canvas", { width: GIZMO, height: GIZMO, title: "Drag to aim the light: where the dot is, the light comes from (seen from your view). Shift-drag puts it behind the mesh, for rim light.", className: "gizmo" });
    gizmo.dataset.index = String(index);
    const drag = (event) => {
      const rect = gizmo.getBoundingClientRect();
      const x = ((event.clientX - rect.left) / rect.width) * 2 - 1;
      const y = 1 - ((event.clientY - rect.top) / rect.height) * 2;
      const local = diskToHemisphere(x * 1.1, y * 1.1);
      if (event.shiftKey) local[2] = -local[2];
      const [right, up, backward] = this.basis();
      const direction = normalize(add(add(scale(right, local[0]), scale(up, local[1])), scale(backward, local[2])));
      const current = editor.scene.lights[index];
      update({ vector: current.type === "point" ? this.pointPosition(current, direction) : direction }, "vector");
      this.drawGizmos();
    };
    gizmo.addEventListener("pointerdown", (event) => {
      gizmo.setPointerCapture(event.pointerId);
      drag(event);
    });
    gizmo.addEventListener("pointermove", (event) => gizmo.hasPointerCapture(event.pointerId) && drag(event));
    const type = el("select", { title: "Directional: a distant light, same direction everywhere (sun). Point: a light at a position, so the direction changes across the mesh (a lamp; no distance falloff)." });
    type.append(new Option("directional", "directional"), new Option("point", "point"));
    type.value = light.type;
    type.addEventListener("change", () => {
      const current = editor.scene.lights[index];
      const target = editor.camera().target;
      const vector = type.value === "point"
        ? add(target, scale(normalize(current.vector), POINT_DISTANCE))
        : normalize(sub(current.vector, target));
      editor.setLights(editor.scene.lights.map((l, i) => (i === index ? { ...l, type: type.value, vector } : l)));
    });
    const colour = el("input", { type: "color", value: linearToHex(light.color), title: "Light colour: tints its highlight and the diffuse light it gives" });
    colour.addEventListener("input", () => update({ color: hexToLinear(colour.value) }, "color"));
    const intensity = el("input", { type: "number", min: "0", max: "1000000", step: "0.1", value: String(light.intensity), title: "Light intensity (0 to 1e6): scales everything this light adds; Li = colour × intensity" });
    intensity.id = `light-${index}-intensity`;
    const vectorText = el("input", { type: "text", value: light.vector.map((c) => fmt(c, 4)).join(", "), spellcheck: false,
      title: light.type === "point" ? "Position of the point light in world space (x, y, z)" : "Direction towards the light in world space (x, y, z; any length, not 0, 0, 0)" });
    vectorText.id = `light-${index}-vector`;
    vectorText.className = "light-vector";
    const remove = el("button", { type: "button", disabled: this.editor.scene.lights.length <= 1, title: "Remove this light (at least one stays)" }, "remove");
    remove.addEventListener("click", () => editor.setLights(editor.scene.lights.filter((_, i) => i !== index)));
    const header = el("div", { className: "light-head" });
    header.append(el("strong", {}, `light ${index + 1}`), type, remove);
    const colourLabel = el("label", {}, "colour ");
    colourLabel.append(colour);
    const intensityLabel = el("label", {}, "intensity ");
    intensityLabel.append(intensity);
    const vectorLabel = el("label", {}, light.type === "point" ? "at " : "towards ");
    vectorLabel.append(vectorText);
    const controls = el("div");
    controls.append(header, colourLabel, intensityLabel, vectorLabel);
    bindChecked(intensity, (text) => checkNumber(text, { min: 0, max: 1e6 }), (v) => update({ intensity: v }, "intensity"));
    bindChecked(vectorText, (text) => checkVec3(text, { nonZero: light.type === "directional" }), (v) => update({ vector: v }, null));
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
    this.root.querySelectorAll("input.light-vector").forEach((input, index) => {
      const light = this.editor.scene.lights[index];
      if (light && document.activeElement !== input && input.getAttribute("aria-invalid") !== "true") input.value = light.vector.map((c) => fmt(c, 4)).join(", ");
    });
    this.root.querySelectorAll("canvas.gizmo").forEach((canvas) => {
      const light = this.editor.scene.lights[Number(canvas.dataset.index)];
      if (!light) return;
      const d = normalize(light.type === "point" ? sub(light.vector, this.editor.camera().target) : light.vector);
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
