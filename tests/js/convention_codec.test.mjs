// The specular convention in the browser's material codec: left out at its default "seed" (as
// ndfshade_core.material does, so content ids stay), carried when "microfacet", read back.
import { test } from "node:test";
import assert from "node:assert/strict";
import { materialToJson, materialFromJson, DEFAULT_PARAMETERS } from "../../static/js/material.js";
import { blankNdf, Stroke } from "../../static/js/ndf/paint.js";
import { makeVariant, defineBlock } from "../../static/js/gl/variant.js";

test("specular_convention is omitted at its default and round-trips otherwise", async () => {
  const ndf = blankNdf(8);
  new Stroke(ndf, { radius: 0.4, hardness: 0.5, opacity: 1, colour: [1, 1, 1] }).lineTo(0, 0);
  const seed = await materialToJson({ ...DEFAULT_PARAMETERS }, ndf);
  assert.equal("specular_convention" in seed, false);
  assert.equal((await materialFromJson(seed)).params.specularConvention, "seed");
  const microfacet = await materialToJson({ ...DEFAULT_PARAMETERS, specularConvention: "microfacet" }, ndf);
  assert.equal(microfacet.specular_convention, "microfacet");
  assert.equal((await materialFromJson(microfacet)).params.specularConvention, "microfacet");
});

test("the microfacet define appears only where S exists", () => {
  assert.match(defineBlock(makeVariant({ tier: "pixel", specularMicrofacet: true })), /#define SPECULAR_MICROFACET 1\n/);
  assert.doesNotMatch(defineBlock(makeVariant({ tier: "ndf", specularMicrofacet: true })), /SPECULAR_MICROFACET/);
  assert.doesNotMatch(defineBlock(makeVariant({ tier: "pixel" })), /SPECULAR_MICROFACET/);
});
