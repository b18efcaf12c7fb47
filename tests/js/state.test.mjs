// Editor state: scene JSON for the server, view fragments of share links, orbit limits.
import { test } from "node:test";
import assert from "node:assert/strict";
import { checkViewState, defaultScene, defaultRender, framingView, sceneJson, encodeViewFragment, decodeViewFragment, orbit, zoom, PITCH_LIMIT } from "../../static/js/app/state.js";

test("scene JSON has the server's fields and the framing camera of the default scene", () => {
  const view = framingView({ centre: [0, 0, 0], radius: 1 });
  const json = sceneJson(defaultScene(), view, 64, 48);
  assert.deepEqual(json.mesh, { builtin: "sphere", subdivisions: 6 });
  assert.deepEqual(json.camera.target, [0, 0, 0]);
  assert.ok(json.camera.eye.every((c, i) => Math.abs(c - [0, 0, 4][i]) < 1e-12));
  assert.equal(json.camera.yfov_deg, 30);
  // key, fill and rim: the rig of the server's thumbnails (ndfshade_core/render/thumbnails.py)
  assert.deepEqual(json.lights, [
    { type: "directional", direction: [1, 1.2, 1.4], color: [1, 1, 1], intensity: 2.5 },
    { type: "directional", direction: [-1.2, 0.2, 0.6], color: [0.85, 0.9, 1], intensity: 0.6 },
    { type: "directional", direction: [-0.6, 0.7, -1.2], color: [1, 1, 1], intensity: 1.5 }]);
  assert.deepEqual([json.width, json.height, json.exposure], [64, 48, 0]);
  const uploaded = sceneJson({ ...defaultScene(), mesh: { id: "abc", name: "bunny.ply" } }, view, 8, 8);
  assert.deepEqual(uploaded.mesh, { id: "abc" });
});

test("view fragments round-trip and malformed ones are ignored", () => {
  const state = { scene: defaultScene(), view: { ...framingView({ centre: [0, 1, 0], radius: 2 }), yaw: 0.5 }, render: { ...defaultRender(), tier: "vertex" } };
  assert.deepEqual(decodeViewFragment(encodeViewFragment(state)), state);
  assert.equal(decodeViewFragment("#view=%7Bbad"), null);
  assert.equal(decodeViewFragment(""), null);
  const bad = structuredClone(state);
  bad.scene.lights = [];
  assert.equal(decodeViewFragment(encodeViewFragment(bad)), null);
});

test("orbit clamps pitch and zoom clamps distance", () => {
  const view = framingView({ centre: [0, 0, 0], radius: 1 });
  assert.equal(orbit(view, 0, 1e6).pitch, PITCH_LIMIT);
  assert.ok(Math.abs(orbit(view, 100, 0).yaw + 1) < 1e-12);
  assert.equal(zoom(view, -1e6, 1).distance, 1.05);
  assert.ok(zoom(view, 100, 1).distance > view.distance);
});

test("a new scene opens under the thumbnails' studio, and the render's method defaults to prefiltered", () => {
  assert.deepEqual(defaultScene().environment, { builtin: "studio", image: null, intensity: 0.35, rotationDeg: 0, background: "colour" });
  assert.equal(defaultScene(null).environment, null);
  assert.equal(defaultRender().envMethod, "prefiltered");
  const view = framingView({ centre: [0, 0, 0], radius: 1 });
  const { envMethod, ...older } = defaultRender();  // links and drafts from before the method
  assert.equal(envMethod, "prefiltered");
  const opened = checkViewState({ scene: defaultScene(), view, render: older });
  assert.equal(opened.render.envMethod, "prefiltered");
  assert.equal(checkViewState({ scene: defaultScene(), view, render: { ...older, envMethod: "sampled" } }).render.envMethod, "sampled");
  assert.throws(() => checkViewState({ scene: defaultScene(), view, render: { ...older, envMethod: "pmrem" } }), /render.envMethod/);
});
