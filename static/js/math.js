/**
 * Small vector and matrix helpers (column-major Float32Array mat4, as WebGL wants).
 * The camera matrices mirror `ndfshade_core.render.camera` exactly, so the browser and
 * the server rasterize the same pixels.
 */

/** @typedef {[number, number, number]} Vec3 */

export const add = (a, b) => [a[0] + b[0], a[1] + b[1], a[2] + b[2]];
export const sub = (a, b) => [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
export const scale = (a, s) => [a[0] * s, a[1] * s, a[2] * s];
export const dot = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
export const cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
export const length = (a) => Math.sqrt(dot(a, a));

/** Unit vector; the zero vector stays zero. */
export function normalize(a) {
  const len = length(a);
  return len > 0 ? scale(a, 1 / len) : [0, 0, 0];
}

/** Camera right, true up and backward axes (render.camera.basis). */
export function cameraBasis(eye, target, up) {
  const backward = normalize(sub(eye, target));
  const right = normalize(cross(up, backward));
  return [right, cross(backward, right), backward];
}

/** World-to-camera matrix, the inverse of render.camera.pose(), column-major. */
export function viewMatrix(eye, target, up) {
  const [r, u, b] = cameraBasis(eye, target, up);
  return new Float32Array([
    r[0], u[0], b[0], 0,
    r[1], u[1], b[1], 0,
    r[2], u[2], b[2], 0,
    -dot(r, eye), -dot(u, eye), -dot(b, eye), 1,
  ]);
}

/** OpenGL perspective projection (Camera.projection_matrix), column-major. */
export function projectionMatrix(yfovDeg, aspect, near, far) {
  const f = 1 / Math.tan((yfovDeg * Math.PI) / 360);
  return new Float32Array([
    f / aspect, 0, 0, 0,
    0, f, 0, 0,
    0, 0, (far + near) / (near - far), -1,
    0, 0, (2 * far * near) / (near - far), 0,
  ]);
}

/** Near/far planes enclosing a bounding sphere (Camera.clip_planes). */
export function clipPlanes(eye, centre, radius) {
  const distance = length(sub(eye, centre));
  const far = distance + radius * 1.01 + 1e-3;
  const near = Math.max(distance - radius * 1.01, far * 1e-4);
  return [near, far];
}

/**
 * Orbit camera state → eye position: `yaw`/`pitch` in radians around `target` at
 * `distance`; pitch 0, yaw 0 looks down −z from +z.
 */
export function orbitEye({ target, distance, yaw, pitch }) {
  const cp = Math.cos(pitch);
  return [
    target[0] + distance * cp * Math.sin(yaw),
    target[1] + distance * Math.sin(pitch),
    target[2] + distance * cp * Math.cos(yaw),
  ];
}

export const clamp = (x, lo, hi) => Math.min(hi, Math.max(lo, x));

/**
 * A point on the unit sphere from a point in the unit disk (the light gizmo): disk
 * (x, y) → (x, y, sqrt(1 − x² − y²)); outside the disk the point is pulled onto the rim.
 */
export function diskToHemisphere(x, y) {
  const r2 = x * x + y * y;
  if (r2 >= 1) {
    const r = Math.sqrt(r2);
    return [x / r, y / r, 0];
  }
  return [x, y, Math.sqrt(1 - r2)];
}

/**
 * Unit tangent from an axis, as `ndfshade_core.frame.axis_tangents`: t = normalize(a − (a·n)n);
 * where a ∥ n (|a − (a·n)n|² < 1e-6 |a|²) the world basis vector least aligned with n
 * (first of x, y, z on ties) stands in for a.
 */
export function axisTangent(n, a) {
  let projected = sub(a, scale(n, dot(a, n)));
  if (dot(projected, projected) < 1e-6 * dot(a, a)) {
    const magnitudes = n.map(Math.abs);
    const k = magnitudes.indexOf(Math.min(...magnitudes));
    const basis = [0, 0, 0];
    basis[k] = 1;
    projected = sub(basis, scale(n, dot(basis, n)));
  }
  return normalize(projected);
}
