// The view's prefiltered builds (static/js/app/prefiltered-view.js): one build in the worker at a
// time, however many strokes arrive; the result drawn at once, then the newest lobe built; none asked
// for while a drag goes on and a build is held.
import test from "node:test";
import assert from "node:assert/strict";
import { PrefilteredView } from "../../static/js/app/prefiltered-view.js";

/** A builder whose builds resolve when the test says; the scheduling under test never sees a worker. */
function heldBuilder() {
  const requests = [];
  return { requests, build: (request) => new Promise((resolve) => requests.push({ request, resolve })) };
}

function scene() {
  const environment = { width: 1, height: 1 };
  const renderer = { environment, prefiltered: null, ndfState: { normalized: { data: new Float64Array(3) }, width: 1, height: 1 },
    setPrefiltered(built) { this.prefiltered = built; } };
  const editor = { renderer, render: { envMethod: "prefiltered" }, environmentShown: () => true, invalidations: 0, drag: { active: false },
    invalidate() { this.invalidations += 1; }, showError(message) { throw new Error(message); } };
  return { editor, renderer };
}

const spec = (envPrefiltered = false) => ({
  environment: { rotationDeg: 0 }, material: { tangentAxis: [1, 0, 0] }, masking: null,
  variant: { environment: true, envSamples: envPrefiltered ? 0 : 16, envPrefiltered, anisotropic: false, shadowing: true,
    specularMicrofacet: false, tier: "pixel" },
});
const settle = () => new Promise((resolve) => setTimeout(resolve, 0));

test("a burst of strokes makes one build at a time, each drawn when it lands", async () => {
  const { editor, renderer } = scene();
  const builder = heldBuilder();
  const view = new PrefilteredView(editor, () => builder);
  view.ensure(spec());
  for (let k = 0; k < 5; k++) {  // five strokes while the first build runs
    renderer.ndfState = { ...renderer.ndfState, normalized: { data: new Float64Array(3).fill(k) } };
    view.ensure(spec());
  }
  assert.equal(builder.requests.length, 1);
  assert.equal(view.drawable(), false);
  builder.requests[0].resolve({ map: "M0", ms: 5 });
  await settle();
  assert.equal(renderer.prefiltered.map, "M0");
  assert.equal(view.drawable(), true);
  assert.equal(view.isCurrent(spec(true)), false, "the held build is of the first lobe, not the last stroke's");
  assert.equal(editor.invalidations, 1);
  view.ensure(spec(true));  // the next frame asks for the newest lobe
  assert.equal(builder.requests.length, 2);
  assert.equal(builder.requests[1].request.ndf.data, renderer.ndfState.normalized.data);
  builder.requests[1].resolve({ map: "M1", ms: 5 });
  await settle();
  assert.equal(view.isCurrent(spec(true)), true);
  view.ensure(spec(true));
  assert.equal(builder.requests.length, 2, "nothing is built twice");
});

test("a build for an environment that was replaced meanwhile is not drawn", async () => {
  const { editor, renderer } = scene();
  const builder = heldBuilder();
  const view = new PrefilteredView(editor, () => builder);
  view.ensure(spec());
  renderer.environment = { smooth: renderer.environment.smooth };
  builder.requests[0].resolve({ map: "old", ms: 5 });
  await settle();
  assert.equal(renderer.prefiltered, null);
  assert.equal(view.drawable(), false);
  view.ensure(spec());
  assert.equal(builder.requests.length, 2);
});

test("the sampled method asks for no build", () => {
  const { editor } = scene();
  const builder = heldBuilder();
  editor.render.envMethod = "sampled";
  new PrefilteredView(editor, () => builder).ensure(spec());
  assert.equal(builder.requests.length, 0);
});

test("a drag keeps the held build and the next is asked for when it ends", async () => {
  const { editor, renderer } = scene();
  const builder = heldBuilder();
  const view = new PrefilteredView(editor, () => builder);
  editor.drag.active = true;
  view.ensure(spec());  // nothing held yet: the first build is asked for even during a drag
  assert.equal(builder.requests.length, 1);
  builder.requests[0].resolve({ map: "M0", ms: 5 });
  await settle();
  renderer.ndfState = { ...renderer.ndfState, normalized: { data: new Float64Array(3).fill(1) } };
  view.ensure(spec(true));
  assert.equal(builder.requests.length, 1, "a stroke's moves build nothing while it goes on");
  assert.equal(view.deferred, true);
  assert.match(view.describe(spec(true).variant, spec(true)), /when the drag ends/);
  editor.drag.active = false;  // the drag's end draws a frame (app/editor.js), which asks again
  view.ensure(spec(true));
  assert.equal(builder.requests.length, 2);
  assert.equal(view.deferred, false);
});
