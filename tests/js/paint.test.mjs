// Paint operations: strokes, symmetry, eraser, blur, clear and undo/redo snapshots.
import { test } from "node:test";
import assert from "node:assert/strict";
import { blankNdf, cloneNdf, Stroke, symmetricPoints, brushFalloff, blurNdf, clearNdf, rawTexels, ndfFromRaw, MAX_VALUE } from "../../static/js/ndf/paint.js";
import { History, MERGE_WINDOW_MS } from "../../static/js/ndf/history.js";
import { columnOf, rowOf } from "../../static/js/ndf/projection.js";

const brush = { radius: 0.1, hardness: 0.5, opacity: 1, colour: [1, 1, 1] };
const texel = (ndf, x, y) => {
  const p = Math.round(rowOf(y, ndf.height)) * ndf.width + Math.round(columnOf(x, ndf.width));
  return Array.from(ndf.texels.subarray(p * 3, p * 3 + 3));
};

test("a dab paints its centre at full opacity and nothing beyond its radius", () => {
  const ndf = blankNdf(64);
  new Stroke(ndf, brush).lineTo(0.4, -0.2);
  assert.deepEqual(texel(ndf, 0.4, -0.2), [MAX_VALUE, MAX_VALUE, MAX_VALUE]);
  assert.deepEqual(texel(ndf, 0.4, 0.2), [0, 0, 0]);
  assert.deepEqual(texel(ndf, -0.4, -0.2), [0, 0, 0]);
});

test("opacity does not build up within one stroke", () => {
  const ndf = blankNdf(64);
  const stroke = new Stroke(ndf, { ...brush, opacity: 0.5 });
  stroke.lineTo(0, 0);
  stroke.lineTo(0.01, 0);
  stroke.lineTo(0, 0);
  assert.deepEqual(texel(ndf, 0, 0), [32768, 32768, 32768].map((v) => Math.round(MAX_VALUE * 0.5)));
});

test("mirror and radial symmetry paint the copies", () => {
  assert.deepEqual(symmetricPoints(0.3, 0.2, "both"), [[0.3, 0.2], [-0.3, 0.2], [0.3, -0.2], [-0.3, -0.2]]);
  const radial = symmetricPoints(0.5, 0, "radial", 4);
  assert.equal(radial.length, 4);
  assert.ok(Math.abs(radial[1][1] - 0.5) < 1e-12);
  const ndf = blankNdf(64);
  new Stroke(ndf, { ...brush, symmetry: "mirror-y" }).lineTo(0.3, 0.5);
  assert.deepEqual(texel(ndf, 0.3, -0.5), texel(ndf, 0.3, 0.5));
  assert.ok(texel(ndf, 0.3, -0.5)[0] > 0);
});

test("rotational symmetry paints a ring at the dab's radius", () => {
  const ndf = blankNdf(64);
  new Stroke(ndf, { ...brush, symmetry: "rotational" }).lineTo(0.5, 0);
  for (const a of [0.3, 1.7, 3.0, 4.4]) assert.ok(texel(ndf, 0.5 * Math.cos(a), 0.5 * Math.sin(a))[0] > 40000, `angle ${a}`);
  assert.deepEqual(texel(ndf, 0, 0), [0, 0, 0]);
});

test("the eraser paints towards 0 and colour is per channel", () => {
  const ndf = blankNdf(32);
  new Stroke(ndf, { ...brush, colour: [1, 0.5, 0] }).lineTo(0, 0);
  assert.deepEqual(texel(ndf, 0, 0), [MAX_VALUE, Math.round(MAX_VALUE * 0.5), 0]);
  new Stroke(ndf, { ...brush, erase: true }).lineTo(0, 0);
  assert.deepEqual(texel(ndf, 0, 0), [0, 0, 0]);
});

test("brush falloff is 1 in the hard core and 0 at the rim", () => {
  assert.equal(brushFalloff(0.02, 0.1, 0.5), 1);
  assert.equal(brushFalloff(0.1, 0.1, 0.5), 0);
  const mid = brushFalloff(0.075, 0.1, 0.5);
  assert.ok(mid > 0 && mid < 1);
});

test("blur spreads a point and keeps (almost) all of its mass; clear empties", () => {
  const ndf = blankNdf(32);
  ndf.texels.set([60000, 60000, 60000], (16 * 32 + 16) * 3);
  blurNdf(ndf, 1.5);
  const sum = rawTexels(ndf).reduce((a, b) => a + b, 0) / 3;
  assert.ok(Math.abs(sum - 60000 / MAX_VALUE) < 0.01, `mass ${sum}`);
  assert.ok(ndf.texels[(16 * 32 + 17) * 3] > 0);
  clearNdf(ndf);
  assert.ok(ndf.texels.every((v) => v === 0));
});

test("ndfFromRaw scales the peak to the full 16-bit range", () => {
  const ndf = ndfFromRaw(new Float64Array([0, 2, 4, 1, 1, 1]), 2, 1);
  assert.deepEqual(Array.from(ndf.texels), [0, 32768, 65535, 16384, 16384, 16384]);
});

test("undo restores the exact previous texels and redo the edit", () => {
  const ndf = blankNdf(32);
  const history = new History();
  history.record(cloneNdf(ndf));
  new Stroke(ndf, brush).lineTo(0.2, 0.2);
  const painted = ndf.texels.slice();
  const undone = history.undo(cloneNdf(ndf));
  assert.ok(undone.texels.every((v) => v === 0));
  const redone = history.redo(undone);
  assert.deepEqual(redone.texels, painted);
  assert.equal(history.canRedo, false);
  assert.equal(history.undo(redone).texels.every((v) => v === 0), true);
  assert.equal(history.undo({ ...ndf }), null);
});

test("history merges runs of one keyed edit, drops a cancelled one, and survives storage", () => {
  const history = new History(3);
  history.record({ exposure: 0 }, "exposure");
  history.record({ exposure: 0.5 }, "exposure"); // the same slider drag: one step
  history.record({ exposure: 1 }, "ks");
  assert.deepEqual(history.undo({ exposure: 1, ks: 2 }), { exposure: 1 });
  assert.deepEqual(history.undo({ exposure: 1 }), { exposure: 0 });
  assert.equal(history.canUndo, false);
  history.record({ a: 1 });
  history.record({ a: 2 });
  assert.deepEqual(history.drop(), { a: 2 });
  assert.equal(history.canRedo, false, "a dropped edit leaves nothing to redo");
  for (let k = 0; k < 5; k++) history.record({ k });
  assert.equal(history.undoStack.length, 3, "the limit holds");
  const restored = new History(3, structuredClone(history.stored()));
  assert.deepEqual(restored.undo({ k: 5 }), { k: 4 });
  assert.ok(restored.canRedo);
});

test("history merges one control's edits only while they follow each other closely", () => {
  const history = new History();
  history.record({ step: 0 }, "environment:intensity", 0);
  history.record({ step: 1 }, "environment:intensity", MERGE_WINDOW_MS); // still the same drag
  history.record({ step: 2 }, "environment:intensity", 3 * MERGE_WINDOW_MS); // after a pause: a new step
  history.record({ step: 3 }, "environment:rotation", 3 * MERGE_WINDOW_MS + 10); // another control
  assert.deepEqual(history.undo({ step: 4 }), { step: 3 });
  assert.deepEqual(history.undo({ step: 3 }), { step: 2 });
  assert.deepEqual(history.undo({ step: 2 }), { step: 0 });
  assert.equal(history.canUndo, false);
});

test("the page offers exactly the symmetries the paint code implements", async () => {
  const { readFile } = await import("node:fs/promises");
  const { SYMMETRIES } = await import("../../static/js/ndf/paint.js");
  const html = await readFile(new URL("../../static/index.html", import.meta.url), "utf8");
  const select = html.match(/<select id="symmetry"[^>]*>([\s\S]*?)<\/select>/)[1];
  const offered = [...select.matchAll(/<option value="([^"]+)"/g)].map((m) => m[1]);
  assert.deepEqual(offered, SYMMETRIES);
  for (const mode of SYMMETRIES) assert.ok(symmetricPoints(0.3, 0.2, mode, 6).length >= 1, mode);
});
