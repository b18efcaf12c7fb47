// The paint disk's label placement (static/js/ui/disk-labels.js): first free candidate, never an overlap.
import { test } from "node:test";
import assert from "node:assert/strict";
import { LabelLayout, intersects } from "../../static/js/ui/disk-labels.js";

// every character 10 px wide, 8 above the baseline and 2 below
const measure = (text) => ({ width: 10 * text.length, ascent: 8, descent: 2 });
const layout = () => new LabelLayout(measure, { left: 0, top: 0, right: 200, bottom: 200 }, 1);

test("a label's box follows its corner, side and the halo", () => {
  const { box, y } = layout().fit("ab", 12, { x: 100, y: 50, h: "right", v: "above" });
  assert.deepEqual(box, { left: 79, right: 101, top: 38, bottom: 50 });
  assert.equal(y, 47);  // baseline: the box's foot less the descent and the halo
  assert.deepEqual(layout().fit("ab", 12, { x: 100, y: 50, h: "left", v: "below" }).box, { left: 99, right: 121, top: 50, bottom: 62 });
});

test("a label taken place moves the next to its next candidate", () => {
  const labels = layout();
  const spot = { x: 50, y: 50, h: "left", v: "above" };
  labels.place("first", 12, [spot]);
  const second = labels.place("second", 12, [spot, { x: 50, y: 50, h: "left", v: "below" }]);
  assert.equal(second.box.top, 50);
  assert.ok(!intersects(labels.labels[0].box, labels.labels[1].box));
});

test("a blocked marker, the canvas edge and a full neighbourhood", () => {
  const labels = layout();
  labels.block({ left: 40, right: 60, top: 40, bottom: 60 });
  assert.equal(labels.place("x", 12, [{ x: 45, y: 55, h: "left", v: "above" }]), null, "optional and blocked: left out");
  assert.equal(labels.place("x", 12, [{ x: 195, y: 20, h: "left", v: "above" }]), null, "past the canvas edge: left out");
  const forced = labels.place("x", 12, [{ x: 45, y: 55, h: "left", v: "above" }], { required: true, colour: "red" });
  assert.ok(forced, "a required label shows even with no free place");
  assert.equal(labels.labels.at(-1).colour, "red");
});
