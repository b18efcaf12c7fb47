/**
 * Material coefficients: ka, kd, ks, f0 as a colour picker (sRGB display of the linear
 * value) beside three linear numbers, plus the term switches, tangent source and axis and
 * the optional diffuse texture. Invalid numbers are marked and explained beside the field.
 * The material library (`library.js`), whole materials to start from, comes with it.
 */

import { byId, el } from "./dom.js";
import { hexToLinear, linearToHex } from "../colour.js";
import { bindChecked, checkNumber, checkVec3, markField } from "./validation.js";
import { LibraryPanel } from "./library.js";

/** @type {[string, number, number][]} */
const COEFFICIENTS = [["ka", 0, 1e6], ["kd", 0, 1e6], ["ks", 0, 1e6], ["f0", 0, 1]];
const MEANING = {
  ka: "ambient: light added everywhere, even in shadow",
  kd: "diffuse colour: the matte base under the highlight",
  ks: "specular colour: scales the highlight painted in the NDF",
  f0: "reflectance facing you (Schlick Fresnel): grazing highlights tend to white from it",
};

export class MaterialPanel {
  constructor(editor) {
    this.editor = editor;
    this.inputs = {};
    const grid = byId("material-controls");
    for (const [name, low, high] of COEFFICIENTS) {
      const picker = el("input", { type: "color", title: `${name}, ${MEANING[name]} (picked in sRGB, stored linear)` });
      const numbers = [0, 1, 2].map((c) => el("input", { type: "number", step: "0.01", min: String(low), max: String(high), id: `${name}-${c}`, title: `${name} ${"RGB"[c]} (linear, ${low} to ${high}): ${MEANING[name]}` }));
      picker.addEventListener("input", () => editor.setParam(name, hexToLinear(picker.value)));
      const checks = numbers.map((input) => bindChecked(input, (text) => checkNumber(text, { min: low, max: high }), () => {
        if (checks.every((check) => check())) editor.setParam(name, numbers.map((n) => Number(n.value)));
      }, { anchor: numbers[2] }));
      grid.append(el("span", { title: MEANING[name] }, name), picker, ...numbers);
      this.inputs[name] = { picker, numbers };
    }
    byId("fresnel").addEventListener("change", (e) => editor.setParam("fresnel", e.target.checked));
    // shadowing: off, or on with the V-groove G (true) or the NDF's own masking ("ndf")
    const shadowingValue = () => (!byId("shadowing").checked ? false : byId("masking").value === "ndf" ? "ndf" : true);
    byId("shadowing").addEventListener("change", () => editor.setParam("shadowing", shadowingValue()));
    byId("masking").addEventListener("change", () => editor.setParam("shadowing", shadowingValue()));
    byId("masking-ab").addEventListener("click", () => {
      editor.masking.flipped = !editor.masking.flipped;
      byId("masking-ab").setAttribute("aria-pressed", String(editor.masking.flipped));
      editor.invalidate();
    });
    byId("specular-convention").addEventListener("change", (e) => editor.setParam("specularConvention", e.target.value));
    // ndf.isotropy: keep the full tangent frame even where the NDF passes the isotropy rule
    const treatTitle = "Always light the NDF through the full tangent frame, even where it looks round: keeps faint "
      + "directional detail the isotropic shortcut would smooth away (stored as ndf.isotropy)";
    this.anisotropic = el("input", { type: "checkbox", id: "treat-anisotropic", title: treatTitle });
    this.anisotropic.addEventListener("change", (e) => editor.setParam("isotropy", e.target.checked ? "anisotropic" : "auto"));
    byId("masking-shown").after(el("label", { title: treatTitle }, " treat as anisotropic"));
    byId("masking-shown").nextElementSibling.prepend(this.anisotropic);
    byId("tangent-source").addEventListener("change", (e) => editor.setParam("tangentSource", e.target.value));
    bindChecked(byId("tangent-axis"), (text) => checkVec3(text, { nonZero: true }), (axis) => editor.setParam("tangentAxis", axis));
    byId("material-name").addEventListener("input", (e) => editor.setParam("name", e.target.value || "untitled"));
    byId("diffuse-texture").addEventListener("change", async (e) => {
      const file = e.target.files[0];
      e.target.value = "";
      if (file) await editor.setDiffuseFile(file);
    });
    byId("clear-texture").addEventListener("click", () => editor.setDiffuse(null));
    this.library = new LibraryPanel(editor);
  }

  /** Show the editor's parameters in the controls. */
  render(params) {
    for (const [name] of COEFFICIENTS) {
      const { picker, numbers } = this.inputs[name];
      picker.value = linearToHex(params[name]);
      numbers.forEach((input, c) => {
        input.value = String(params[name][c]);
        markField(input, null);
      });
    }
    byId("fresnel").checked = params.fresnel;
    byId("shadowing").checked = params.shadowing !== false;
    if (params.shadowing !== false) byId("masking").value = params.shadowing === "ndf" ? "ndf" : "vgroove";  // off keeps the choice
    byId("specular-convention").value = params.specularConvention ?? "seed";
    this.anisotropic.checked = params.isotropy === "anisotropic";
    byId("tangent-source").value = params.tangentSource;
    const axis = byId("tangent-axis");
    if (document.activeElement !== axis) {
      axis.value = params.tangentAxis.join(", ");
      markField(axis, null);
    }
    byId("normalize").value = params.normalize;
    const name = byId("material-name");
    if (name.value !== params.name) name.value = params.name;
  }
}
