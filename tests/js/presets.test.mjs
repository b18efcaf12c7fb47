// Preset and isotropy ports checked against the Python core's values in the vector file.
import { test } from "node:test";
import assert from "node:assert/strict";
import { readFileSync } from "node:fs";
import * as presets from "../../static/js/ndf/presets.js";
import { isotropyError, isIsotropic } from "../../static/js/ndf/symmetry.js";

const vectors = JSON.parse(readFileSync(new URL("../vectors/ndf_normalization.json", import.meta.url)));
const PYTHON_DEFAULTS = {
  beckmann: presets.beckmann, ggx: presets.ggx, cosine_power: presets.cosinePower, velvet: presets.velvet,
  star: presets.star, silk: presets.silk, brushed_metal: presets.brushedMetal,
};
const close = (a, b) => Math.abs(a - b) <= 1e-12 * Math.max(Math.abs(a), Math.abs(b), 1e-300);

test("every Python preset has a port and a UI entry", () => {
  assert.deepEqual(Object.keys(vectors.presets).sort(), Object.keys(PYTHON_DEFAULTS).sort());
  assert.deepEqual(Object.keys(presets.PRESETS).sort(), Object.keys(PYTHON_DEFAULTS).sort());
});

for (const [name, expected] of Object.entries(vectors.presets)) {
  test(`preset ${name} matches the Python texels and isotropy error`, () => {
    const size = vectors.preset_size;
    const data = PYTHON_DEFAULTS[name](size);
    for (const t of expected.texels) {
      for (let c = 0; c < 3; c++) {
        const got = data[(t.row * size + t.col) * 3 + c];
        assert.ok(close(got, t.rgb[c]) || Math.abs(got - t.rgb[c]) < 1e-300, `${name} ${t.row},${t.col}[${c}]: ${got} vs ${t.rgb[c]}`);
      }
    }
    const err = isotropyError(data, size, size);
    assert.ok(Math.abs(err - expected.isotropy_error) <= 1e-9 * Math.max(1, expected.isotropy_error), `${err} vs ${expected.isotropy_error}`);
  });
}

test("a radial lobe at 256² is isotropic, silk is not", () => {
  assert.equal(isIsotropic(presets.beckmann(256, 0.3), 256, 256), true);
  assert.equal(isIsotropic(presets.silk(64), 64, 64), false);
});
