/**
 * The shader variant of a view's state — material parameters, scene, render options — and the
 * exact eliminations on it (gl/variant.js). Shared by the editor and the embed viewer, so both
 * draw a material with the same program.
 */

import { eliminate, makeVariant } from "../gl/variant.js";
import { needsTangentFrame } from "../ndf/symmetry.js";

/**
 * The variant of the material's switches and the scene's lights at `tier`, every term and light kept;
 * `ndfMasking` when the view holds the NDF's G1 table (shadowing "ndf", app/masking.js), `maskingByAzimuth`
 * when that table is by azimuth (an anisotropic NDF); `environment`
 * when it holds the scene environment's radiance, sampled `envSamples` times per pixel, or read from its
 * prefiltered build (`envPrefiltered`, app/prefiltered-view.js).
 */
export function stateVariant({ tier, params, scene, render, isotropic, diffuseTexture, ndfMasking = false,
  maskingByAzimuth = false, environment = false,
  envSamples = 0, envPrefiltered = false }) {
  return makeVariant({
    tier,
    lights: scene.lights.length,
    anisotropic: needsTangentFrame(params.isotropy, isotropic),
    tangentFromUv: params.tangentSource === "uv",
    diffuseTexture,
    shadowing: params.shadowing,
    fresnel: params.fresnel,
    clampS: render.clampS,
    vertexNdfCoords: render.vertexNdfCoords,
    specularMicrofacet: params.specularConvention === "microfacet",
    ndfMasking,
    maskingByAzimuth,
    environment,
    envSamples,
    envPrefiltered,
  });
}

/** `variant` less the terms that are exact no-ops for these parameters, lights and environment: { variant, lights, reasons }. */
export function selectTerms(variant, params, scene, environmentIntensity = 0) {
  const { ka, kd, ks, f0 } = params;
  const radiances = scene.lights.map((l) => l.color.map((c) => c * l.intensity));
  return eliminate(variant, { ka, kd, ks, f0, radiances, environmentIntensity });
}
