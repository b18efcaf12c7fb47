/**
 * Program sources from the shared GLSL chunks (static/shaders, assembled as its README says).
 * Pure string assembly, so node tests check it; `loadChunks` fetches the files.
 */

import { defineBlock, locationBlock } from "./variant.js";

export const VERSION_LINE = "#version 300 es\n";
export const PRECISION_BLOCK = "precision highp float;\nprecision highp int;\nprecision highp sampler2D;\n";
export const COMMON_CHUNKS = ["variant.glsl", "interface.glsl", "model.glsl"];
export const STAGE_CHUNKS = { vertex: "ndf.vert", fragment: "ndf.frag" };
const separator = (name) => `// ---- ${name}\n`;

export const DISPLAY_OUTPUT_LINE = "#define DISPLAY_OUTPUT\n";

/**
 * Vertex and fragment sources of a variant from the chunk texts (by file name), in the
 * README's order: version, define block, (vertex only) attribute locations, (fragment only,
 * `display`) the straight-to-screen output define, precision, chunks.
 */
export function assembleProgramSources(chunks, variant, { display = false } = {}) {
  const stage = (target, last) => VERSION_LINE + defineBlock(variant) + target + PRECISION_BLOCK
    + [...COMMON_CHUNKS, last].map((name) => separator(name) + chunks[name]).join("");
  return {
    vertex: stage(locationBlock(variant), STAGE_CHUNKS.vertex),
    fragment: stage(display ? DISPLAY_OUTPUT_LINE : "", STAGE_CHUNKS.fragment),
  };
}

/** Fetch every chunk under `base` (e.g. "/static/shaders/") into { name: text }. */
export async function loadChunks(base) {
  const names = [...COMMON_CHUNKS, ...Object.values(STAGE_CHUNKS)];
  const texts = await Promise.all(names.map(async (name) => {
    const response = await fetch(base + name);
    if (!response.ok) throw new Error(`shader ${name} could not be loaded (${response.status})`);
    return response.text();
  }));
  return Object.fromEntries(names.map((name, i) => [name, texts[i]]));
}
