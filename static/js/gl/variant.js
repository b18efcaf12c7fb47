/**
 * Shader variants: which `#define`s a scene needs (static/shaders/README.md, "The define
 * block") and the vertex attributes that variant reads. Pure: no GL here, so node
 * tests check it against `tests/vectors/shader_variants.json` from the GL side.
 */

export const TIERS = ["ndf", "vertex", "pixel"];

/** Attribute locations the browser binds (the *_LOC defines). */
export const ATTRIBUTE_LOCATIONS = { position: 0, normal: 1, tangent: 2, uv: 3 };

/**
 * The variant for a render: { tier, lights (1..4), anisotropic, tangentFromUv,
 * diffuseTexture, shadowing, fresnel, clampS, vertexNdfCoords, specularMicrofacet }, with the switches that
 * cannot apply dropped (the ndf tier has no S, so no G, F or clamp; per-vertex NDF
 * coordinates exist only in the vertex tier and imply the tangent frame, being the seed's
 * projected (h·t, h·b); UV tangents only with the tangent frame).
 */
export function makeVariant({ tier = "pixel", lights = 1, anisotropic = true, tangentFromUv = false, diffuseTexture = false,
  shadowing = true, fresnel = true, clampS = false, vertexNdfCoords = false,
  specularMicrofacet = false }) {
  if (!TIERS.includes(tier)) throw new Error(`unknown tier '${tier}'`);
  if (!(lights >= 1 && lights <= 4)) throw new Error(`1 to 4 lights, got ${lights}`);
  const dropS = tier === "ndf";
  const perVertexCoords = tier === "vertex" && Boolean(vertexNdfCoords);
  const frame = Boolean(anisotropic) || perVertexCoords;
  return {
    tier,
    lights,
    anisotropic: frame,
    tangentFromUv: frame && Boolean(tangentFromUv),
    diffuseTexture: Boolean(diffuseTexture),
    shadowing: !dropS && Boolean(shadowing),
    fresnel: !dropS && Boolean(fresnel),
    clampS: !dropS && Boolean(clampS),
    vertexNdfCoords: perVertexCoords,
    specularMicrofacet: !dropS && Boolean(specularMicrofacet),
  };
}

/** The vertex attributes a variant reads, in a fixed order (what to ask the server for). */
export function variantAttributes(variant) {
  const names = ["position", "normal"];
  if (variant.tangentFromUv) names.push("tangent");
  if (variant.diffuseTexture) names.push("uv");
  return names;
}

/** The model's `#define` names of a variant, in the order static/shaders/README.md gives. */
export function variantDefines(variant) {
  const defines = [`TIER_${variant.tier.toUpperCase()}`];
  const lights = `NUM_LIGHTS ${variant.lights}`;
  if (variant.shadowing) defines.push("SHADOWING");
  if (variant.fresnel) defines.push("FRESNEL");
  if (variant.clampS) defines.push("CLAMP_S");
  if (variant.vertexNdfCoords) defines.push("VERTEX_NDF_COORDS");
  defines.push(variant.anisotropic ? "ANISOTROPIC" : "ISOTROPIC");
  if (variant.tangentFromUv) defines.push("TANGENT_FROM_UV");
  if (variant.diffuseTexture) defines.push("DIFFUSE_TEXTURE");
  if (variant.specularMicrofacet) defines.push("SPECULAR_MICROFACET");
  return [defines[0], lights, ...defines.slice(1)];
}

/** Location define of each vertex attribute. */
export const LOCATION_DEFINES = { position: "POSITION_LOC", normal: "NORMAL_LOC", tangent: "TANGENT_LOC", uv: "TEXCOORD_0_LOC" };

/** The model's define block: `#define NAME 1` (or `NUM_LIGHTS n`) per line. */
export const defineBlock = (variant) => variantDefines(variant).map((d) => `#define ${d.includes(" ") ? d : `${d} 1`}\n`).join("");

/** The attribute-location defines of the attributes a variant reads. */
export const locationBlock = (variant) => variantAttributes(variant).map((a) => `#define ${LOCATION_DEFINES[a]} ${ATTRIBUTE_LOCATIONS[a]}\n`).join("");

/** A stable cache key of a variant. */
export const variantKey = (variant) => defineBlock(variant) + locationBlock(variant);
