// Camera matrices (the Python Camera's, hand-checked values) and orbit helpers.
import { test } from "node:test";
import assert from "node:assert/strict";
import * as m from "../../static/js/math.js";

const near = (a, b, eps = 1e-6) => assert.ok(Math.abs(a - b) < eps, `${a} vs ${b}`);

test("view matrix maps the eye to the origin and the target onto −z", () => {
  const eye = [1, 2, 4];
  const target = [0, 0.5, 0];
  const v = m.viewMatrix(eye, target, [0, 1, 0]);
  const apply = (p) => [0, 1, 2].map((r) => v[r] * p[0] + v[4 + r] * p[1] + v[8 + r] * p[2] + v[12 + r]);
  apply(eye).forEach((c) => near(c, 0));
  const t = apply(target);
  near(t[0], 0);
  near(t[1], 0);
  near(t[2], -m.length(m.sub(eye, target)), 1e-5);
});

test("projection matrix matches the OpenGL perspective of Camera.projection_matrix", () => {
  const p = m.projectionMatrix(30, 2, 1, 10);
  const f = 1 / Math.tan(Math.PI / 12);
  near(p[0], f / 2);
  near(p[5], f);
  near(p[10], 11 / -9);
  near(p[11], -1);
  near(p[14], 20 / -9);
});

test("clip planes enclose the bounding sphere", () => {
  const [n, f] = m.clipPlanes([0, 0, 4], [0, 0, 0], 1);
  near(n, 4 - 1.01);
  near(f, 4 + 1.01 + 1e-3);
  const [n2] = m.clipPlanes([0, 0, 0.5], [0, 0, 0], 1);
  assert.ok(n2 > 0);
});

test("orbitEye puts the eye at distance from the target, yaw and pitch as documented", () => {
  const o = { target: [0.1, -0.2, 0.3], distance: 3.5, yaw: 0.7, pitch: -0.4 };
  const eye = m.orbitEye(o);
  near(m.length(m.sub(eye, o.target)), 3.5);
  near(Math.asin((eye[1] - o.target[1]) / 3.5), -0.4);
  near(Math.atan2(eye[0] - o.target[0], eye[2] - o.target[2]), 0.7);
  assert.deepEqual(m.orbitEye({ target: [0, 0, 0], distance: 4, yaw: 0, pitch: 0 }).map((c) => Math.round(c * 1e9) / 1e9), [0, 0, 4]);
});

test("disk to hemisphere stays on the unit sphere, rim outside the disk", () => {
  near(m.length(m.diskToHemisphere(0.3, -0.5)), 1);
  const rim = m.diskToHemisphere(2, 0);
  assert.deepEqual(rim, [1, 0, 0]);
  assert.deepEqual(m.normalize([0, 0, 0]), [0, 0, 0]);
});

test("axisTangent projects the axis and falls back where it is parallel to n", () => {
  const t = m.axisTangent([0, 0, 1], [0, 2, 0.5]);
  assert.deepEqual(t.map((c) => Math.round(c * 1e12) / 1e12), [0, 1, 0]);
  const fallback = m.axisTangent([0, 1, 0], [0, 3, 0]); // a ∥ n: x is least aligned with n (first on ties)
  assert.deepEqual(fallback.map((c) => Math.round(c * 1e12) / 1e12), [1, 0, 0]);
  const n = m.normalize([1, 2, 3]);
  near(m.dot(m.axisTangent(n, [0, 1, 0]), n), 0);
});
