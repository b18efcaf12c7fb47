// Display and painting programs: tone-map defines and chunk order (static/shaders/README.md).
import { test } from "node:test";
import assert from "node:assert/strict";
import { readFileSync } from "node:fs";
import { assembleProgramSources, displayPassSources, DISPLAY_OUTPUT_LINE, HOST_DISPLAY_CHUNK, MODEL_MATRIX_LINE, PRECISION_BLOCK, TONE_MAPS, VERSION_LINE } from "../../static/js/gl/sources.js";
import { defineBlock, locationBlock, makeVariant } from "../../static/js/gl/variant.js";

const names = ["variant.glsl", "interface.glsl", "model.glsl", "ndf.vert", "ndf.frag", "display.glsl", "view_coords.frag", "display_pass.vert", "display_pass.frag"];
const chunks = Object.fromEntries(names.map((n) => [n, `/* ${n} */\n`]));
const order = (source) => names.filter((n) => source.includes(`/* ${n} */`)).sort((a, b) => source.indexOf(`/* ${a} */`) - source.indexOf(`/* ${b} */`));

test("the tone maps are the ones display.glsl defines, default first", () => {
  const glsl = readFileSync(new URL("../../static/shaders/display.glsl", import.meta.url), "utf8");
  const defined = [...glsl.matchAll(/#(?:el)?if defined\(TONE_MAP_(\w+)\)/g)].map((m) => m[1].toLowerCase());
  assert.deepEqual(TONE_MAPS, [...new Set(defined)]);
  assert.equal(TONE_MAPS[0], "neutral");
});

test("the view's program puts the tone-map define after DISPLAY_OUTPUT and display.glsl before ndf.frag", () => {
  const variant = makeVariant({ lights: 3 });
  const { fragment } = assembleProgramSources(chunks, variant, { toneMap: "agx" });
  assert.ok(fragment.startsWith(VERSION_LINE + defineBlock(variant) + DISPLAY_OUTPUT_LINE + "#define TONE_MAP_AGX 1\n" + PRECISION_BLOCK));
  assert.deepEqual(order(fragment), ["variant.glsl", "interface.glsl", "model.glsl", "display.glsl", "ndf.frag"]);
  assert.deepEqual(order(assembleProgramSources(chunks, variant).fragment), ["variant.glsl", "interface.glsl", "model.glsl", "ndf.frag"]);
  assert.throws(() => assembleProgramSources(chunks, variant, { toneMap: "filmic" }), /unknown tone map/);
});

test("the painting program swaps ndf.frag for view_coords.frag; the display pass is display.glsl alone", () => {
  const { vertex, fragment } = assembleProgramSources(chunks, makeVariant({}), { coords: true });
  assert.deepEqual(order(fragment), ["variant.glsl", "interface.glsl", "model.glsl", "view_coords.frag"]);
  assert.deepEqual(order(vertex), ["variant.glsl", "interface.glsl", "model.glsl", "ndf.vert"]);
  const pass = displayPassSources(chunks, "neutral");
  assert.deepEqual(order(pass.vertex), ["display_pass.vert"]);
  assert.deepEqual(order(pass.fragment), ["display.glsl", "display_pass.frag"]);
  assert.ok(pass.fragment.startsWith(VERSION_LINE + "#define TONE_MAP_NEUTRAL 1\n" + PRECISION_BLOCK));
});

test("a host program (three.js) gets MODEL_MATRIX in the vertex stage and its own display transform for display.glsl", () => {
  const variant = makeVariant({ lights: 2 });
  const { vertex, fragment } = assembleProgramSources(chunks, variant, { modelMatrix: true, displayTransform: "/* host */\n" });
  assert.ok(vertex.includes(locationBlock(variant) + MODEL_MATRIX_LINE + PRECISION_BLOCK));
  assert.ok(!fragment.includes(MODEL_MATRIX_LINE));
  assert.ok(fragment.startsWith(VERSION_LINE + defineBlock(variant) + DISPLAY_OUTPUT_LINE + PRECISION_BLOCK));
  assert.ok(fragment.indexOf(`// ---- ${HOST_DISPLAY_CHUNK}\n/* host */`) < fragment.indexOf("/* ndf.frag */"));
  assert.ok(!fragment.includes("/* display.glsl */") && !fragment.includes("TONE_MAP_"));
  const linear = assembleProgramSources(chunks, variant, { modelMatrix: true });
  assert.deepEqual(order(linear.fragment), ["variant.glsl", "interface.glsl", "model.glsl", "ndf.frag"]);
  assert.ok(!linear.fragment.includes(DISPLAY_OUTPUT_LINE));
});
