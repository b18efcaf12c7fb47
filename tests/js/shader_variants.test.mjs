// The browser's define-block assembler against tests/vectors/shader_variants.json (written
// from the GL side): same defines, same attributes, same chunk order and prelude.
import { test } from "node:test";
import assert from "node:assert/strict";
import { readFileSync } from "node:fs";
import { makeVariant, eliminate, defineBlock, variantAttributes, LOCATION_DEFINES } from "../../static/js/gl/variant.js";
import { assembleProgramSources, VERSION_LINE, PRECISION_BLOCK, COMMON_CHUNKS, STAGE_CHUNKS, ENVIRONMENT_CHUNKS } from "../../static/js/gl/sources.js";

const vectors = JSON.parse(readFileSync(new URL("../vectors/shader_variants.json", import.meta.url)));
const fromVectorInput = (input) => makeVariant({
  tier: input.tier, lights: input.num_lights, anisotropic: input.anisotropic, tangentFromUv: input.tangent_from_uv,
  diffuseTexture: input.diffuse_texture, shadowing: input.shadowing, fresnel: input.fresnel, clampS: input.clamp_s,
  vertexNdfCoords: input.vertex_ndf_coords, ambient: input.ambient, diffuse: input.diffuse, specular: input.specular,
  specularMicrofacet: input.specular_microfacet, ndfMasking: input.ndf_masking,
  maskingByAzimuth: input.masking_by_azimuth, environment: input.environment, envSamples: input.env_samples,
  envPrefiltered: input.env_prefiltered,
});
const fields = (variant) => [variant.tier, variant.lights, variant.shadowing, variant.fresnel, variant.clampS, variant.vertexNdfCoords,
  variant.anisotropic, variant.tangentFromUv, variant.diffuseTexture, variant.ambient, variant.diffuse, variant.specular,
  variant.specularMicrofacet, variant.ndfMasking, variant.maskingByAzimuth, variant.environment, variant.envSamples, variant.envPrefiltered];
const vectorFields = (v) => [v.tier, v.num_lights, v.shadowing, v.fresnel, v.clamp_s, v.vertex_ndf_coords, v.anisotropic,
  v.tangent_from_uv, v.diffuse_texture, v.ambient, v.diffuse, v.specular, v.specular_microfacet, v.ndf_masking, v.masking_by_azimuth,
  v.environment, v.env_samples, v.env_prefiltered];

test("the vector file has cases covering every tier", () => {
  assert.ok(vectors.cases.length >= 10);
  assert.deepEqual(new Set(vectors.cases.map((c) => c.variant.tier)), new Set(["ndf", "vertex", "pixel"]));
});

for (const c of vectors.cases) {
  test(`variant ${JSON.stringify(c.input)}`, () => {
    const variant = fromVectorInput(c.input);
    assert.equal(defineBlock(variant), c.defines);
    assert.deepEqual(variantAttributes(variant), c.attributes);
    assert.deepEqual(fields(variant), vectorFields(c.variant));
  });
}

test("the vector file has selections", () => assert.ok(vectors.selections.length >= 8));

for (const c of vectors.selections) {
  test(`elimination ${JSON.stringify(c.input)}`, () => {
    const { full, environment_intensity: environmentIntensity = 0, ...numbers } = c.input;
    const selection = eliminate(fromVectorInput({ ...full, num_lights: numbers.radiances.length }), { ...numbers, environmentIntensity });
    assert.equal(defineBlock(selection.variant), c.defines);
    assert.deepEqual(fields(selection.variant), vectorFields(c.variant));
    assert.deepEqual(selection.lights, c.lights);
    assert.deepEqual(selection.reasons, c.reasons);
  });
}

test("program assembly follows the documented prelude, chunk order and separators", () => {
  const a = vectors.assembly;
  assert.equal(VERSION_LINE, a.version_line);
  assert.equal(PRECISION_BLOCK, a.precision_block);
  assert.deepEqual([...COMMON_CHUNKS, STAGE_CHUNKS.vertex], a.chunks.vertex);
  assert.deepEqual([...COMMON_CHUNKS, STAGE_CHUNKS.fragment], a.chunks.fragment);
  assert.deepEqual(LOCATION_DEFINES, a.attribute_location_defines);
  const chunks = Object.fromEntries(a.chunks.vertex.concat(a.chunks.fragment).map((n) => [n, `/* ${n} */\n`]));
  const variant = makeVariant({ tier: "vertex", lights: 2, tangentFromUv: true });
  const { vertex, fragment } = assembleProgramSources(chunks, variant);
  assert.ok(vertex.startsWith(a.version_line + defineBlock(variant) + "#define POSITION_LOC 0\n#define NORMAL_LOC 1\n#define TANGENT_LOC 2\n" + a.precision_block));
  assert.ok(fragment.startsWith(a.version_line + defineBlock(variant) + a.precision_block));
  for (const [source, order] of [[vertex, a.chunks.vertex], [fragment, a.chunks.fragment]]) {
    let at = 0;
    for (const name of order) {
      const block = a.chunk_separator.replace("{name}", name) + chunks[name];
      const found = source.indexOf(block, at);
      assert.ok(found >= at, `${name} in order`);
      at = found + block.length;
    }
    assert.equal(at, source.length);
  }
});

test("an environment variant's fragment stage reads the environment chunks before ndf.frag", () => {
  const a = vectors.assembly;
  assert.deepEqual(ENVIRONMENT_CHUNKS, a.environment_chunks);
  const names = [...a.chunks.fragment, ...a.environment_chunks];
  const chunks = Object.fromEntries(names.map((n) => [n, `/* ${n} */\n`]));
  const { fragment } = assembleProgramSources(chunks, makeVariant({ environment: true, envSamples: 8 }));
  const order = [...a.chunks.fragment.slice(0, -1), ...a.environment_chunks, a.chunks.fragment.at(-1)];
  assert.ok(fragment.endsWith(order.map((n) => a.chunk_separator.replace("{name}", n) + chunks[n]).join("")));
});
