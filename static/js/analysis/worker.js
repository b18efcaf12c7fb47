/**
 * The analysis panel's worker (a module worker): lobe slices first, then the directional
 * albedo, each posted as soon as it is ready, so painting never waits for either.
 * Request: { id, ndf: { data, width, height }, material, thetaI, phiI, phiH, fit }, `fit` the fitted
 * parameters to draw over the lobe (or null), `phiH` the half azimuth of the θh/θd image.
 * Replies: { id, kind: "lobe" | "halfdiff" | "albedo", result, ms } (a lobe with `fit`'s slices as
 * `result.fit` and the lobe over the hemisphere as `result.surface`; "halfdiff" the θh/θd image at
 * φd = 90°, posted after the lobe so the plots of a stroke never wait for it),
 * or { id, kind: "error", message }.
 */

import { lobeSlices, lobeSurface } from "./lobe.js";
import { fittedNdf } from "./fit-overlay.js";
import { halfDiffImage } from "./halfdiff.js";
import { directionalAlbedo } from "./albedo.js";

let latestAlbedo = 0;

self.onmessage = ({ data: request }) => {
  if (!request.lobeOnly) latestAlbedo = request.id;
  // a newer request for another NDF or material makes this albedo pointless; a lobe-only
  // request (the incoming direction moved) leaves it wanted
  guarded(request.id, () => {
    const start = performance.now();
    const lobe = lobeSlices(request.ndf, request.material, request.thetaI, request.phiI);
    const fitNdf = request.fit ? fittedNdf(request.fit, request.ndf.width, request.ndf.height) : null;
    lobe.fit = fitNdf ? lobeSlices(fitNdf, request.material, request.thetaI, request.phiI) : null;
    lobe.surface = lobeSurface(request.ndf, request.material, request.thetaI, request.phiI);
    self.postMessage({ id: request.id, kind: "lobe", result: lobe, ms: performance.now() - start });
    const began = performance.now();
    const halfDiff = halfDiffImage(request.ndf, request.material, request.phiH, 90);
    self.postMessage({ id: request.id, kind: "halfdiff", result: halfDiff, ms: performance.now() - began });
    if (request.lobeOnly) return;
    setTimeout(() => {
      if (latestAlbedo !== request.id) return;
      guarded(request.id, () => {
        const begin = performance.now();
        const albedo = directionalAlbedo(request.ndf, request.material);
        self.postMessage({ id: request.id, kind: "albedo", result: albedo, ms: performance.now() - begin });
      });
    }, 0);
  });
};

function guarded(id, work) {
  try {
    work();
  } catch (error) {
    self.postMessage({ id, kind: "error", message: error.message });
  }
}
