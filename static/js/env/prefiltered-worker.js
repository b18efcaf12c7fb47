/**
 * The `prefiltered` builds off the main thread (a module worker): M and the directional table of
 * env/prefiltered.js for one NDF, smooth environment, tangent axis and set of terms.
 * Request: { id, smooth { data, width, height }, ndf { data, width, height }, tangentAxis (environment
 * frame, or null for an isotropic NDF), terms { shadowing, specularConvention, masking, dropS } }.
 * Reply: { id, built: { map, table, azimuths }, ms } (the `Renderer.setPrefiltered` argument),
 * or { id, error }.
 */

import { directionalTable, prefilteredMap, TABLE_AZIMUTHS } from "./prefiltered.js";

self.onmessage = ({ data: request }) => {
  const began = performance.now();
  try {
    const anisotropic = Boolean(request.tangentAxis);
    const map = prefilteredMap(request.smooth, request.ndf, request.tangentAxis);
    const table = directionalTable(request.ndf, request.terms, anisotropic);
    const built = { map, table, azimuths: anisotropic ? TABLE_AZIMUTHS : 1 };
    const worker = /** @type {Worker} */ (/** @type {unknown} */ (self)); // a worker's scope posts as a Worker does
    worker.postMessage({ id: request.id, built, ms: performance.now() - began }, [map.data.buffer, table.buffer]);
  } catch (error) {
    self.postMessage({ id: request.id, error: String(error?.message ?? error) });
  }
};
