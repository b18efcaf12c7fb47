/**
 * Material coefficients: ka, kd, ks, f0 as a colour picker (sRGB display of the linear
 * value) beside three linear numbers, plus the term switches, tangent source and axis and
 * the optional diffuse texture.
 */

import { byId, el, parseVec3 } from "./dom.js";
import { hexToLinear, linearToHex } from "../colour.js";

const COEFFICIENTS = [["ka", 0, 1e6], ["kd", 0, 1e6], ["ks", 0, 1e6], ["f0", 0, 1]];

export class MaterialPanel {
  constructor(editor) {
    this.editor = editor;
    this.inputs = {};
    const grid = byId("material-controls");
    for (const [name, low, high] of COEFFICIENTS) {
      const picker = el("input", { type: "color", title: `${name} colour` });
      const numbers = [0, 1, 2].map((c) => el("input", { type: "number", step: "0.01", min: String(low), max: String(high), title: `${name}[${c}]` }));
      picker.addEventListener("input", () => editor.setParam(name, hexToLinear(picker.value)));
      numbers.forEach((input) => input.addEventListener("change", () => {
        const values = numbers.map((n) => Number(n.value));
        if (values.every((v) => Number.isFinite(v) && v >= low && v <= high)) editor.setParam(name, values);
        else editor.showError(`${name}: each value must be a number in [${low}, ${high}]`);
      }));
      grid.append(el("span", {}, name), picker, ...numbers);
      this.inputs[name] = { picker, numbers };
    }
    byId("fresnel").addEventListener("change", (e) => editor.setParam("fresnel", e.target.checked));
    byId("shadowing").addEventListener("change", (e) => editor.setParam("shadowing", e.target.checked));
    // ndf.isotropy: keep the full tangent frame even where the NDF passes the isotropy rule
    this.anisotropic = el("input", { type: "checkbox", id: "treat-anisotropic" });
    this.anisotropic.addEventListener("change", (e) => editor.setParam("isotropy", e.target.checked ? "anisotropic" : "auto"));
    byId("shadowing").parentElement.after(el("label", { title: "ndf.isotropy" }, " treat as anisotropic"));
    byId("shadowing").parentElement.nextElementSibling.prepend(this.anisotropic);
    byId("tangent-source").addEventListener("change", (e) => editor.setParam("tangentSource", e.target.value));
    byId("tangent-axis").addEventListener("change", (e) => {
      const axis = parseVec3(e.target.value);
      if (axis && axis.some((c) => c !== 0)) editor.setParam("tangentAxis", axis);
      else editor.showError("tangent axis: give three numbers, not all zero, e.g. 0, 1, 0");
    });
    byId("material-name").addEventListener("input", (e) => editor.setParam("name", e.target.value || "untitled"));
    byId("diffuse-texture").addEventListener("change", async (e) => {
      const file = e.target.files[0];
      e.target.value = "";
      if (file) await editor.setDiffuseFile(file);
    });
    byId("clear-texture").addEventListener("click", () => editor.setDiffusePng(null));
  }

  /** Show the editor's parameters in the controls. */
  render(params) {
    for (const [name] of COEFFICIENTS) {
      const { picker, numbers } = this.inputs[name];
      picker.value = linearToHex(params[name]);
      numbers.forEach((input, c) => { input.value = String(params[name][c]); });
    }
    byId("fresnel").checked = params.fresnel;
    byId("shadowing").checked = params.shadowing;
    this.anisotropic.checked = params.isotropy === "anisotropic";
    byId("tangent-source").value = params.tangentSource;
    byId("tangent-axis").value = params.tangentAxis.join(", ");
    byId("normalize").value = params.normalize;
    const name = byId("material-name");
    if (name.value !== params.name) name.value = params.name;
  }
}
