/**
 * The editor's state outside the NDF bitmap: scene (mesh, lights, background, exposure),
 * view (orbit camera) and render options, with their JSON forms — the server's scene JSON,
 * the `#view=` fragment of share links, and the autosaved session. Pure functions.
 */

import { clamp, orbitEye } from "../math.js";

export const MAX_LIGHTS = 4;
export const BUILTIN_MESHES = {
  sphere: { subdivisions: 6 },
  torus: {},
  cloth: {},
  plane: { segments: 64 },
};
export const PITCH_LIMIT = (89 * Math.PI) / 180;
/** Builtin meshes that are closed with outward, counter-clockwise faces. */
export const CLOSED_BUILTINS = new Set(["sphere", "torus"]);

/** A fresh scene: the 40k-vertex sphere, one white light up-right-front. */
export function defaultScene() {
  return {
    mesh: { builtin: "sphere", params: { ...BUILTIN_MESHES.sphere } },
    lights: [{ type: "directional", vector: [1, 1, 1], color: [1, 1, 1], intensity: 2 }],
    background: [0, 0, 0],
    exposure: 0,
  };
}

/** The orbit view that frames a bounding sphere like the server's default camera. */
export function framingView(bounds, yfovDeg = 30) {
  return { target: [...bounds.centre], distance: 4 * bounds.radius, yaw: 0, pitch: 0, yfovDeg };
}

export const defaultRender = () => ({ tier: "pixel", clampS: false, vertexNdfCoords: false });

/** The camera of a view: { eye, target, up, yfovDeg }. */
export function viewCamera(view) {
  return { eye: orbitEye(view), target: [...view.target], up: [0, 1, 0], yfovDeg: view.yfovDeg };
}

/** Orbit by a drag of (dx, dy) pixels; pitch stays within ±89° so `up` never aligns. */
export function orbit(view, dx, dy, speed = 0.01) {
  return { ...view, yaw: view.yaw - dx * speed, pitch: clamp(view.pitch + dy * speed, -PITCH_LIMIT, PITCH_LIMIT) };
}

/** Zoom by wheel delta (positive = away), keeping the distance in a sane range. */
export function zoom(view, delta, radius = 1) {
  return { ...view, distance: clamp(view.distance * Math.exp(delta * 0.001), radius * 1.05, radius * 100) };
}

/** The server's scene JSON (README.md, "Formats") for this state at a given image size. */
export function sceneJson(scene, view, width, height) {
  const camera = viewCamera(view);
  const mesh = scene.mesh.id ? { id: scene.mesh.id } : { builtin: scene.mesh.builtin, ...scene.mesh.params };
  return {
    mesh,
    camera: { eye: camera.eye, target: camera.target, up: camera.up, yfov_deg: camera.yfovDeg },
    lights: scene.lights.map((l) => ({ type: l.type, [l.type === "point" ? "position" : "direction"]: [...l.vector], color: [...l.color], intensity: l.intensity })),
    width, height,
    background: [...scene.background],
    exposure: scene.exposure,
  };
}

const isVec3 = (v) => Array.isArray(v) && v.length === 3 && v.every((c) => Number.isFinite(c));

/** Validate a scene/view/render triple read from a link or storage; throws naming the field. */
export function checkViewState({ scene, view, render }) {
  if (!scene || !Array.isArray(scene.lights) || scene.lights.length < 1 || scene.lights.length > MAX_LIGHTS) throw new Error("scene.lights: 1 to 4 lights");
  scene.lights.forEach((l, i) => {
    if (!["directional", "point"].includes(l.type) || !isVec3(l.vector) || !isVec3(l.color) || !Number.isFinite(l.intensity)) throw new Error(`scene.lights[${i}] is malformed`);
  });
  const mesh = scene.mesh || {};
  if (!(typeof mesh.id === "string" || mesh.builtin in BUILTIN_MESHES)) throw new Error("scene.mesh: unknown mesh");
  if (!isVec3(scene.background) || !Number.isFinite(scene.exposure)) throw new Error("scene: background/exposure malformed");
  if (!view || !isVec3(view.target) || ![view.distance, view.yaw, view.pitch, view.yfovDeg].every(Number.isFinite)) throw new Error("view is malformed");
  if (!render || !["ndf", "vertex", "pixel"].includes(render.tier)) throw new Error("render.tier is unknown");
  return { scene, view, render: { clampS: Boolean(render.clampS), vertexNdfCoords: Boolean(render.vertexNdfCoords), tier: render.tier } };
}

/** `#view=` fragment of a share link. */
export const encodeViewFragment = (state) => `#view=${encodeURIComponent(JSON.stringify(state))}`;

/** Parse a `#view=` fragment, or null when there is none or it is malformed. */
export function decodeViewFragment(hash) {
  const match = /^#view=(.*)$/.exec(hash || "");
  if (!match) return null;
  try {
    return checkViewState(JSON.parse(decodeURIComponent(match[1])));
  } catch {
    return null;
  }
}
