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
 * diffuseTexture, shadowing, fresnel, clampS, vertexNdfCoords, ambient, diffuse, specular, specularMicrofacet,
 * ndfMasking (G from the NDF's G1 table instead of the V-groove; with shadowing), maskingByAzimuth (that
 * table by polar angle and azimuth, for an anisotropic NDF; with the tangent frame), environment, envSamples,
 * envPrefiltered },
 * with the switches that cannot apply dropped (the ndf tier has no S, so no G, F or clamp;
 * per-vertex NDF coordinates exist only in the vertex tier and imply the tangent frame, being
 * the seed's projected (h·t, h·b); UV tangents only with the tangent frame; without the
 * specular term none of S or p(h); without the diffuse term no texture; the environment needs
 * a diffuse or specular term, and its NDF samples (envSamples, 1..1024) the specular term, or its
 * split sum (envPrefiltered, ndfshade_core/render/env_prefiltered.py) in their place).
 */
export function makeVariant({ tier = "pixel", lights = 1, anisotropic = true, tangentFromUv = false, diffuseTexture = false,
  shadowing = true, fresnel = true, clampS = false, vertexNdfCoords = false, ambient = true, diffuse = true, specular = true,
  specularMicrofacet = false, ndfMasking = false, maskingByAzimuth = false, environment = false, envSamples = 0,
  envPrefiltered = false }) {
  if (!TIERS.includes(tier)) throw new Error(`unknown tier '${tier}'`);
  if (!(lights >= 1 && lights <= 4)) throw new Error(`1 to 4 lights, got ${lights}`);
  if (!(Number.isInteger(envSamples) && envSamples >= 0 && envSamples <= 1024)) throw new Error(`0 to 1024 environment samples, got ${envSamples}`);
  const lit = Boolean(environment) && (Boolean(diffuse) || Boolean(specular));
  const hasSpecular = Boolean(specular);
  const prefiltered = lit && hasSpecular && Boolean(envPrefiltered);
  const dropS = tier === "ndf" || !hasSpecular;
  const perVertexCoords = tier === "vertex" && Boolean(vertexNdfCoords) && hasSpecular;
  const frame = (Boolean(anisotropic) || perVertexCoords) && hasSpecular;
  return {
    tier,
    lights,
    anisotropic: frame,
    tangentFromUv: frame && Boolean(tangentFromUv),
    diffuseTexture: Boolean(diffuseTexture) && Boolean(diffuse),
    shadowing: !dropS && Boolean(shadowing),
    fresnel: !dropS && Boolean(fresnel),
    clampS: !dropS && Boolean(clampS),
    vertexNdfCoords: perVertexCoords,
    ambient: Boolean(ambient),
    diffuse: Boolean(diffuse),
    specular: hasSpecular,
    specularMicrofacet: !dropS && Boolean(specularMicrofacet),
    ndfMasking: !dropS && Boolean(shadowing) && Boolean(ndfMasking),
    maskingByAzimuth: !dropS && Boolean(shadowing) && Boolean(ndfMasking) && Boolean(maskingByAzimuth) && frame,
    environment: lit,
    envSamples: lit && hasSpecular && !prefiltered ? envSamples : 0,
    envPrefiltered: prefiltered,
  };
}

const nonZero = (values) => values.some((c) => c !== 0);

/**
 * `full` less the terms these material numbers and light radiances (Li = colour × intensity)
 * make exact no-ops, as ndfshade_core/render/shaders.py `eliminate` does (same rules, same reasons;
 * tests/vectors/shader_variants.json "selections"): F = 1 when f0 = (1, 1, 1), kd = 0, ka = 0,
 * ks = 0, dark lights. Returns { variant, lights (indices kept), reasons }.
 */
export function eliminate(full, { ka, kd, ks, f0, radiances, environmentIntensity = 0 }) {
  const reasons = [];
  let lights = radiances.map((li, i) => (nonZero(li) ? i : -1)).filter((i) => i >= 0);
  radiances.forEach((li, i) => { if (!lights.includes(i)) reasons.push(`light ${i + 1} dropped: colour × intensity = 0`); });
  const environment = full.environment && environmentIntensity !== 0;
  if (full.environment && !environment) reasons.push("environment off: intensity = 0");
  const dark = lights.length === 0 && !environment;
  if (lights.length === 0) {
    lights = [0];
    if (environment) reasons.push("every light is 0: the environment alone lights the scene");
  }
  const diffuse = full.diffuse && !dark && nonZero(kd);
  const specular = full.specular && !dark && nonZero(ks);
  if (full.diffuse && !diffuse && !dark) reasons.push(`diffuse off: kd = 0${full.diffuseTexture ? " (texture unused)" : ""}`);
  if (full.specular && !specular && !dark) reasons.push("specular off: ks = 0");
  if (dark) reasons.push("diffuse and specular off: every light is 0");
  const ambient = full.ambient && nonZero(ka);
  if (full.ambient && !ambient) reasons.push("ambient off: ka = 0");
  const fresnel = full.fresnel && f0.some((c) => c !== 1);
  if (specular && full.fresnel && !fresnel) reasons.push("Fresnel off: f0 = 1");
  if (specular && !full.anisotropic) reasons.push("tangent frame off: isotropic NDF");
  const variant = makeVariant({ ...full, lights: lights.length, ambient, diffuse, specular, fresnel, environment });
  return { variant, lights, reasons };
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
  if (variant.shadowing && !variant.ndfMasking) defines.push("SHADOWING");
  if (variant.ndfMasking) defines.push("SHADOWING_NDF");
  if (variant.maskingByAzimuth) defines.push("MASKING_BY_AZIMUTH");
  if (variant.fresnel) defines.push("FRESNEL");
  if (variant.clampS) defines.push("CLAMP_S");
  if (variant.vertexNdfCoords) defines.push("VERTEX_NDF_COORDS");
  defines.push(variant.anisotropic ? "ANISOTROPIC" : "ISOTROPIC");
  if (variant.tangentFromUv) defines.push("TANGENT_FROM_UV");
  if (variant.diffuseTexture) defines.push("DIFFUSE_TEXTURE");
  if (!variant.ambient) defines.push("NO_AMBIENT");
  if (!variant.diffuse) defines.push("NO_DIFFUSE");
  if (!variant.specular) defines.push("NO_SPECULAR");
  if (variant.specularMicrofacet) defines.push("SPECULAR_MICROFACET");
  if (variant.environment) defines.push("ENV");
  if (variant.envSamples > 0) defines.push(`ENV_SAMPLES ${variant.envSamples}`);
  if (variant.envPrefiltered) defines.push("ENV_PREFILTERED");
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
