// The final render's size (the view's shape at the chosen longest side) and its time-left wording.
import { test } from "node:test";
import assert from "node:assert/strict";
import { etaText, finalSize } from "../../static/js/ui/final-render.js";

test("the final render keeps the view's shape at the chosen longest side", () => {
  assert.deepEqual(finalSize([512, 512], 256), [256, 256]);
  assert.deepEqual(finalSize([1600, 900], 256), [256, 144]);
  assert.deepEqual(finalSize([300, 1200], 128), [32, 128]);
  assert.deepEqual(finalSize([4000, 10], 256), [256, 8]);  // never below the server's 8
});

test("the time left reads in seconds, then minutes, and is empty without an estimate", () => {
  assert.equal(etaText(null), "");
  assert.equal(etaText(0.2), "1 s left");
  assert.equal(etaText(42.4), "42 s left");
  assert.equal(etaText(600), "10 min left");
});
