// Editor checks without a page: field validation messages, NDF warnings, disk zoom/pan, framing.
import { test } from "node:test";
import assert from "node:assert/strict";
import { checkNumber, checkVec3 } from "../../static/js/ui/validation.js";
import { ndfWarnings, residueShare, EXTREME_SCALE } from "../../static/js/app/ndf-warnings.js";
import { blankNdf, Stroke } from "../../static/js/ndf/paint.js";
import { normalizeNdf } from "../../static/js/ndf/normalize.js";
import { rawTexels } from "../../static/js/ndf/paint.js";
import { canvasFromDisk, diskFromCanvas, fitView, panBy, zoomAt, MAX_ZOOM } from "../../static/js/ui/disk-view.js";
import { framingView } from "../../static/js/app/state.js";

test("number checks explain what is wrong", () => {
  assert.deepEqual(checkNumber("2.5", { min: 0, max: 1e6 }), { value: 2.5 });
  assert.match(checkNumber("-5", { min: 0, max: 1e6 }).error, /from 0 to 1000000 \(it is -5\)/);
  assert.match(checkNumber("", { min: 0, max: 1 }).error, /enter a number/);
  assert.deepEqual(checkNumber("", { min: 0, max: 1, optional: true }), { value: null });
  assert.match(checkNumber("abc", { min: 0, max: 1 }).error, /not a number/);
  assert.match(checkNumber("2.5", { min: 2, max: 32, integer: true }).error, /whole number/);
  assert.deepEqual(checkVec3("-1, 0, 0", { nonZero: true }), { value: [-1, 0, 0] });
  assert.match(checkVec3("0 0 0", { nonZero: true }).error, /must not be 0, 0, 0/);
  assert.match(checkVec3("1, 2").error, /three numbers/);
});

const normalized = (ndf) => normalizeNdf(rawTexels(ndf), ndf.width, ndf.height, "luminance");

test("a near-empty NDF of invisible residue is warned about and not shared; a real lobe is not", () => {
  const residue = blankNdf(64);
  for (let k = 0; k < residue.texels.length; k++) residue.texels[k] = 1; // what black paint leaves
  const n = normalized(residue);
  assert.ok(residueShare(residue) > 0.99);
  const advice = ndfWarnings(residue, n, null, "luminance");
  assert.equal(advice.warnings.length, 1);
  assert.match(advice.warnings[0], /too faint to see/);
  assert.match(advice.shareBlock, /practically empty/);
  assert.equal(ndfWarnings(residue, n, null, "none").shareBlock, null, "mode none uses the raw values: no scale");

  const lobe = blankNdf(64);
  new Stroke(lobe, { radius: 0.3, hardness: 0.5, opacity: 1, colour: [1, 1, 1] }).lineTo(0, 0);
  assert.deepEqual(ndfWarnings(lobe, normalized(lobe), null, "luminance"), { warnings: [], shareBlock: null });

  const speck = blankNdf(256);
  speck.texels.set([65535, 65535, 65535], (128 * 256 + 128) * 3);
  const speckNorm = normalized(speck);
  assert.ok(speckNorm.scale[0] > EXTREME_SCALE);
  const speckAdvice = ndfWarnings(speck, speckNorm, null, "luminance");
  assert.match(speckAdvice.warnings[0], /multiplies this NDF ×16384/);
  assert.equal(speckAdvice.shareBlock, null);

  assert.match(ndfWarnings(blankNdf(8), null, "NDF is empty", "luminance").shareBlock, /Nothing to share: NDF is empty/);
});

test("disk zoom keeps the point under the pointer and pan stays inside the disk square", () => {
  const view = zoomAt(fitView(), 4, 0.75, 0.25);
  const [x, y] = diskFromCanvas(view, 0.75, 0.25);
  assert.deepEqual([x, y].map((v) => Math.round(v * 1e9) / 1e9), [0.5, 0.5]);
  const [fx, fy] = canvasFromDisk(view, x, y);
  assert.ok(Math.abs(fx - 0.75) < 1e-12 && Math.abs(fy - 0.25) < 1e-12);
  assert.equal(zoomAt(view, 100, 0.5, 0.5).zoom, MAX_ZOOM);
  const panned = panBy(view, -10, 10);
  assert.ok(panned.cx <= 1 - 1 / view.zoom + 1e-12 && panned.cy >= -(1 - 1 / view.zoom) - 1e-12);
  assert.deepEqual(zoomAt(view, 0.01, 0.5, 0.5), fitView());
});

test("framing backs off in a portrait view so the sphere fits the narrower width", () => {
  const unit = { centre: [0, 0, 0], radius: 1 };
  assert.equal(framingView(unit, 30, 1.5).distance, framingView(unit, 30, 1).distance);
  assert.ok(Math.abs(framingView(unit, 30, 1).distance - 4) < 1e-12);
  const portrait = framingView(unit, 30, 0.5);
  const halfWidth = Math.atan(Math.tan(Math.PI / 12) * 0.5);
  assert.ok(Math.asin(1 / portrait.distance) < halfWidth, "the sphere's angular radius fits the horizontal half field");
});

test("a mesh upload sends its options as form fields beside the file", async () => {
  const { meshUploadForm } = await import("../../static/js/api.js");
  const file = new File(["v 0 0 0\n"], "part.obj");
  const form = meshUploadForm(file, { up_axis: "z", recenter: false, smooth_angle_deg: 40, flip_normals: true });
  assert.equal(form.get("file").name, "part.obj");
  assert.deepEqual([form.get("up_axis"), form.get("recenter"), form.get("smooth_angle_deg"), form.get("flip_normals")], ["z", "false", "40", "true"]);
  assert.equal(meshUploadForm(file, { up_axis: "y", smooth_angle_deg: null }).has("smooth_angle_deg"), false, "no angle: the file's normals are kept");
});
