/**
 * Lobe slices for the analysis panel: f(l,v)(n·l) (Li = 1) for a fixed incoming l at (θi, φi)
 * over outgoing v in two planes through n's hemisphere: the plane of incidence (v at signed
 * angle ψ from n towards l's azimuth, l itself at ψ = θi) and the plane through the mirror
 * direction perpendicular to it (v at ψ from the mirror direction); and the whole lobe over
 * the hemisphere of v for the 3D view.
 */

import { reflected } from "./brdf.js";

const DEG = Math.PI / 180;

/** The unit incoming direction (θi signed: negative puts l on the far side of φi). */
export function incoming(thetaDeg, phiDeg) {
  const t = thetaDeg * DEG, f = phiDeg * DEG;
  return [Math.sin(t) * Math.cos(f), Math.sin(t) * Math.sin(f), Math.cos(t)];
}

/** Outgoing directions of both planes at angles ψ (degrees); { incidence, perpendicular }, each [[x, y, z]...]. */
export function slicePlanes(thetaDeg, phiDeg, anglesDeg) {
  const f = phiDeg * DEG, t = thetaDeg * DEG;
  const a = [Math.cos(f), Math.sin(f), 0];
  const q = [-Math.sin(f), Math.cos(f), 0];                 // n × a
  const r = [-Math.sin(t) * a[0], -Math.sin(t) * a[1], Math.cos(t)];  // mirror of l
  const incidence = anglesDeg.map((psi) => {
    const s = Math.sin(psi * DEG), c = Math.cos(psi * DEG);
    return [s * a[0], s * a[1], c];
  });
  const perpendicular = anglesDeg.map((psi) => {
    const s = Math.sin(psi * DEG), c = Math.cos(psi * DEG);
    return [c * r[0] + s * q[0], c * r[1] + s * q[1], c * r[2]];
  });
  return { incidence, perpendicular };
}

/**
 * f(l,v)(n·l) per channel along both planes: { anglesDeg, incidence: [[3]...], perpendicular }.
 * `ndf` { data, width, height } normalized; `m` the material's terms (brdf.js).
 */
export function lobeSlices(ndf, m, thetaDeg, phiDeg, count = 181) {
  const anglesDeg = Array.from({ length: count }, (_, k) => -90 + 180 * k / (count - 1));
  const l = incoming(thetaDeg, phiDeg);
  const planes = slicePlanes(thetaDeg, phiDeg, anglesDeg);
  const evaluate = (v) => reflected(l, v, ndf, m, [0, 0, 0]);
  return { anglesDeg, incidence: planes.incidence.map(evaluate), perpendicular: planes.perpendicular.map(evaluate) };
}

/**
 * f(l,v)(n·l) per channel over the hemisphere of v for the 3D lobe: rings θv = 90 i / rings
 * (i = 0…rings), segments φv = 360 j / segments measured from φi (j = 0 is l's azimuth, so
 * j = 0 and j = segments/2 lie in the plane of incidence). { rings, segments, directions, values }.
 */
export function lobeSurface(ndf, m, thetaDeg, phiDeg, rings = 15, segments = 32) {
  const l = incoming(thetaDeg, phiDeg);
  const directions = [], values = [];
  for (let i = 0; i <= rings; i++) {
    for (let j = 0; j < segments; j++) {
      const v = incoming(90 * i / rings, phiDeg + 360 * j / segments);
      directions.push(v);
      values.push(reflected(l, v, ndf, m, [0, 0, 0]));
    }
  }
  return { rings, segments, directions, values };
}
