// The lit view's pinch (static/js/ui/orbit.js): the camera follows the fingers' distance ratio, clamped per gesture.
import { test } from "node:test";
import assert from "node:assert/strict";
import { PINCH_MAX_FACTOR, pinchRatio } from "../../static/js/ui/orbit.js";

test("fingers f times further apart bring the camera f times closer", () => {
  assert.equal(pinchRatio(40, 160), 1 / 4);
  assert.equal(pinchRatio(90, 60), 1.5);
  assert.equal(pinchRatio(50, 50), 1);
});

test("one gesture moves the camera at most PINCH_MAX_FACTOR times either way", () => {
  assert.equal(pinchRatio(20, 200), 1 / PINCH_MAX_FACTOR);
  assert.equal(pinchRatio(200, 10), PINCH_MAX_FACTOR);
});
