// Interactive level of detail: the drag scale that holds the frame budget, and the budget setting's checks.
import { test } from "node:test";
import assert from "node:assert/strict";
import { MIN_SCALE, ResolutionScale } from "../../static/js/app/resolution-scale.js";
import { checkViewState, decodeViewFragment, defaultRender, defaultScene, encodeViewFragment, framingView } from "../../static/js/app/state.js";

const PIXELS = 1000 * 800;

test("no frame measured yet: full resolution", () => {
  assert.equal(new ResolutionScale().scale(PIXELS, 50), 1);
});

test("frames that cost pixels alone settle where they meet the budget, and full resolution when they already do", () => {
  const lod = new ResolutionScale();
  const msAt = (scale) => 800 * scale * scale;  // 800 ms at full resolution, nothing fixed
  let scale = 1;
  for (let k = 0; k < 12; k++) {
    lod.note(msAt(scale), PIXELS * scale * scale);
    scale = lod.scale(PIXELS, 50);
  }
  assert.ok(msAt(scale) <= 50 && msAt(scale) > 40, `${scale} gives ${msAt(scale)} ms`);
  assert.equal(lod.scale(PIXELS, 2000), 1);
});

test("a fixed cost over the budget drives the scale to its floor, never below", () => {
  const lod = new ResolutionScale();
  let scale = 1;
  for (let k = 0; k < 12; k++) {
    lod.note(120 + 800 * scale * scale, PIXELS * scale * scale);
    scale = lod.scale(PIXELS, 50);
  }
  assert.equal(scale, MIN_SCALE);
});

test("the frame budget is kept in share links and drafts, defaults to 50 ms and is range-checked", () => {
  const view = framingView({ centre: [0, 0, 0], radius: 1 });
  const state = { scene: defaultScene(), view, render: { ...defaultRender(), frameBudgetMs: 120 } };
  assert.equal(defaultRender().frameBudgetMs, 50);
  assert.equal(decodeViewFragment(encodeViewFragment(state)).render.frameBudgetMs, 120);
  const { frameBudgetMs, ...older } = state.render;
  assert.equal(checkViewState({ ...state, render: older }).render.frameBudgetMs, 50);
  assert.throws(() => checkViewState({ ...state, render: { ...state.render, frameBudgetMs: 0 } }), /frameBudgetMs/);
});
