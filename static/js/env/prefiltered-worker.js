/**
 * The `prefiltered` builds' CPU part off the main thread (a module worker): M's lobe table and texel
 * frames (the GPU draws M from them) and the directional table of env/prefiltered.js for one NDF,
 * tangent axis and set of terms.
 * Request: { id, ndf { data, width, height }, tangentAxis (environment frame, or null for an
 * isotropic NDF), terms { shadowing, specularConvention, masking, dropS } }.
 * Reply: { id, built: { width, lobes, tangents, table, azimuths }, ms } (the `Renderer.setPrefiltered`
 * argument), or { id, error }.
 */

import { directionalTable, mapLobes, TABLE_AZIMUTHS, texelTangents } from "./prefiltered.js";

self.onmessage = ({ data: request }) => {
  const began = performance.now();
  try {
    const anisotropic = Boolean(request.tangentAxis);
    const { width, lobes } = mapLobes(request.ndf);
    const tangents = texelTangents(width, request.tangentAxis);
    const table = directionalTable(request.ndf, request.terms, anisotropic);
    const built = { width, lobes, tangents, table, azimuths: anisotropic ? TABLE_AZIMUTHS : 1 };
    const worker = /** @type {Worker} */ (/** @type {unknown} */ (self)); // a worker's scope posts as a Worker does
    worker.postMessage({ id: request.id, built, ms: performance.now() - began }, [lobes.buffer, tangents.buffer, table.buffer]);
  } catch (error) {
    self.postMessage({ id: request.id, error: String(error?.message ?? error) });
  }
};
