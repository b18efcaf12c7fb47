/**
 * Program sources from the shared GLSL chunks (static/shaders, assembled as its README says).
 * Pure string assembly, so node tests check it; `loadChunks` fetches the files.
 */

import { defineBlock, locationBlock } from "./variant.js";

export const VERSION_LINE = "#version 300 es\n";
export const PRECISION_BLOCK = "precision highp float;\nprecision highp int;\nprecision highp sampler2D;\n";
export const COMMON_CHUNKS = ["variant.glsl", "interface.glsl", "model.glsl"];
export const STAGE_CHUNKS = { vertex: "ndf.vert", fragment: "ndf.frag" };
/** With ENV, the fragment stage reads these after the model (ndfshade_core.render.shaders.ENVIRONMENT_CHUNKS). */
export const ENVIRONMENT_CHUNKS = ["env_map.glsl", "env.glsl"];
/** The environment's background pass: display_pass.vert with these (ndfshade_core/render/gl_environment.py). */
export const BACKGROUND_CHUNKS = ["env_map.glsl", "env_background.frag"];
/** The `prefiltered` method's M: display_pass.vert with these (ndfshade_core/render/gl_prefilter.py). */
export const PREFILTER_CHUNKS = ["env_map.glsl", "env_prefilter.frag"];
/** The display transform (tone map + sRGB) and the stages that use it or feed painting. */
export const DISPLAY_CHUNK = "display.glsl";
export const COORDS_STAGE = "view_coords.frag";
export const DISPLAY_PASS_CHUNKS = { vertex: ["display_pass.vert"], fragment: [DISPLAY_CHUNK, "display_pass.frag"] };
/** Tone maps of display.glsl, the first the default (ndfshade_core.render.display.TONE_MAPS). */
export const TONE_MAPS = ["neutral", "linear", "aces", "agx"];
const separator = (name) => `// ---- ${name}\n`;

export const DISPLAY_OUTPUT_LINE = "#define DISPLAY_OUTPUT\n";
/** The display pass shows only covered texels (alpha > 0), over what the canvas holds (progressive refinement). */
const COVERED_ONLY_LINE = "#define COVERED_ONLY\n";
/** Vertex stage of a host whose meshes are in object space (three.js): u_model brings them to world space. */
export const MODEL_MATRIX_LINE = "#define MODEL_MATRIX 1\n";
/** The chunk name of a host's own display transform (three.js: its tone mapping and output colour space). */
export const HOST_DISPLAY_CHUNK = "host-display.glsl";

/** The define line selecting a tone map in display.glsl. */
export function toneMapLine(name) {
  if (!TONE_MAPS.includes(name)) throw new Error(`unknown tone map '${name}' (use one of ${TONE_MAPS.join(", ")})`);
  return `#define TONE_MAP_${name.toUpperCase()} 1\n`;
}

const body = (chunks, names) => names.map((name) => separator(name) + chunks[name]).join("");

/**
 * Vertex and fragment sources of a variant from the chunk texts (by file name), in the
 * README's order: version, define block, (vertex only) attribute locations, (fragment only,
 * with `toneMap`) the straight-to-screen output defines, precision, chunks. `coords` swaps
 * ndf.frag for view_coords.frag (NDF coordinates of a light's h per pixel, for painting).
 * A host renderer (static/js/three/ndf-material.js) may ask for `modelMatrix` and bring its own
 * `displayTransform` (GLSL defining displayEncode) in place of display.glsl's tone maps.
 */
export function assembleProgramSources(chunks, variant, { toneMap = null, coords = false, modelMatrix = false, displayTransform = null } = {}) {
  const all = displayTransform === null ? chunks : { ...chunks, [HOST_DISPLAY_CHUNK]: displayTransform };
  const stage = (target, names) => VERSION_LINE + defineBlock(variant) + target + PRECISION_BLOCK + body(all, [...COMMON_CHUNKS, ...names]);
  const display = displayTransform !== null ? HOST_DISPLAY_CHUNK : toneMap ? DISPLAY_CHUNK : null;
  const model = variant.environment ? ENVIRONMENT_CHUNKS : [];
  const fragment = coords ? [COORDS_STAGE] : display ? [...model, display, STAGE_CHUNKS.fragment] : [...model, STAGE_CHUNKS.fragment];
  const output = coords || !display ? "" : DISPLAY_OUTPUT_LINE + (displayTransform !== null ? "" : toneMapLine(toneMap));
  return {
    vertex: stage(locationBlock(variant) + (modelMatrix ? MODEL_MATRIX_LINE : ""), [STAGE_CHUNKS.vertex]),
    fragment: stage(output, fragment),
  };
}

/** Sources of the full-screen display pass (display.glsl over a float texture) for a tone map. */
export function displayPassSources(chunks, toneMap, { coveredOnly = false } = {}) {
  return {
    vertex: VERSION_LINE + PRECISION_BLOCK + body(chunks, DISPLAY_PASS_CHUNKS.vertex),
    fragment: VERSION_LINE + toneMapLine(toneMap) + (coveredOnly ? COVERED_ONLY_LINE : "") + PRECISION_BLOCK
      + body(chunks, DISPLAY_PASS_CHUNKS.fragment),
  };
}

/**
 * Sources of the environment's background pass (the map along each pixel's view ray): linear
 * radiance, or with `toneMap` display values straight to the screen (display.glsl first).
 */
export function backgroundPassSources(chunks, toneMap = null) {
  const output = toneMap ? DISPLAY_OUTPUT_LINE + toneMapLine(toneMap) : "";
  return {
    vertex: VERSION_LINE + PRECISION_BLOCK + body(chunks, DISPLAY_PASS_CHUNKS.vertex),
    fragment: VERSION_LINE + output + PRECISION_BLOCK + body(chunks, toneMap ? [DISPLAY_CHUNK, ...BACKGROUND_CHUNKS] : BACKGROUND_CHUNKS),
  };
}

/** Sources of the pass that draws one level of M (env_prefilter.frag), as gl_prefilter.py assembles them. */
export function prefilterPassSources(chunks) {
  return {
    vertex: VERSION_LINE + PRECISION_BLOCK + body(chunks, DISPLAY_PASS_CHUNKS.vertex),
    fragment: VERSION_LINE + PRECISION_BLOCK + body(chunks, PREFILTER_CHUNKS),
  };
}

/** Fetch every chunk under `base` (e.g. "/static/shaders/") into { name: text }. */
export async function loadChunks(base) {
  const names = [...new Set([...COMMON_CHUNKS, ...Object.values(STAGE_CHUNKS), COORDS_STAGE, ...DISPLAY_PASS_CHUNKS.vertex,
    ...DISPLAY_PASS_CHUNKS.fragment, ...ENVIRONMENT_CHUNKS, ...BACKGROUND_CHUNKS, ...PREFILTER_CHUNKS])];
  const texts = await Promise.all(names.map(async (name) => {
    const response = await fetch(base + name);
    if (!response.ok) throw new Error(`shader ${name} could not be loaded (${response.status})`);
    return response.text();
  }));
  return Object.fromEntries(names.map((name, i) => [name, texts[i]]));
}
