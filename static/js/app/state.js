/**
 * The editor's state outside the NDF bitmap: scene (mesh, lights, background, exposure),
 * view (orbit camera) and render options, with their JSON forms — the server's scene JSON,
 * the `#view=` fragment of share links, and the autosaved session. Pure functions.
 */

import { clamp, orbitEye } from "../math.js";
import { TONE_MAPS } from "../gl/sources.js";
import { DEFAULT_FRAME_BUDGET_MS } from "./resolution-scale.js";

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

/**
 * The default light rig (ndfshade_core.render.thumbnails.THUMBNAIL_LIGHTS): a key up-right-front, a
 * cool fill from the left and a rim from behind, so no side of the mesh goes black.
 */
export const DEFAULT_LIGHTS = [
  { type: "directional", vector: [1, 1.2, 1.4], color: [1, 1, 1], intensity: 2.5 },
  { type: "directional", vector: [-1.2, 0.2, 0.6], color: [0.85, 0.9, 1], intensity: 0.6 },
  { type: "directional", vector: [-0.6, 0.7, -1.2], color: [1, 1, 1], intensity: 1.5 },
];

/** Builtin environments (ndfshade_core/environment/spec.py BUILTIN_NAMES) and the background modes. */
export const BUILTIN_ENVIRONMENTS = ["studio", "overcast", "sunset"];
export const ENVIRONMENT_BACKGROUNDS = ["environment", "blurred", "colour"];
export const DEFAULT_ENV_SAMPLES = 64;  // ndfshade_core/options.py DEFAULT_ENV_SAMPLES
/** How the view lights the environment's specular term (docs/environment.md): a split sum of the painted lobe, or N samples. */
export const ENV_METHODS = ["prefiltered", "sampled"];

/** An environment of the scene: a builtin or an uploaded one ("env:<id>"), placed and shown. */
export const makeEnvironment = ({ builtin = null, image = null, intensity = 1, rotationDeg = 0, background = "environment" } = {}) =>
  ({ builtin, image, intensity, rotationDeg, background });

/**
 * The environment a new draft opens under (ndfshade_core.render.thumbnails.THUMBNAIL_ENVIRONMENT):
 * the studio at 0.35 beside the rig, the backdrop the scene's colour, so the editor shows what the
 * material's thumbnail and link previews show.
 */
export const DEFAULT_ENVIRONMENT = Object.freeze(makeEnvironment({ builtin: "studio", intensity: 0.35, background: "colour" }));

/**
 * @typedef {{ builtin?: string, params?: object, id?: string, name?: string }} SceneMesh
 *   a builtin mesh and its parameters, or an uploaded mesh by content id (and its file's name)
 */

/**
 * A fresh scene: the 40k-vertex sphere under the default rig and `environment` (null: lights only).
 * @returns {{ mesh: SceneMesh, lights: object[], background: number[], exposure: number, environment: object | null }}
 */
export function defaultScene(environment = DEFAULT_ENVIRONMENT) {
  return {
    mesh: { builtin: "sphere", params: { ...BUILTIN_MESHES.sphere } },
    lights: structuredClone(DEFAULT_LIGHTS),
    background: [0, 0, 0],
    exposure: 0,
    environment: environment && { ...environment },
  };
}

/**
 * The orbit view that frames a bounding sphere like the server's default camera (distance
 * 4 r at 30°); in a view taller than wide (aspect < 1) the camera backs off so that the
 * narrower horizontal field of view still holds the whole sphere.
 */
export function framingView(bounds, yfovDeg = 30, aspect = 1) {
  const half = (yfovDeg * Math.PI) / 360;
  const narrowest = Math.min(half, Math.atan(Math.tan(half) * aspect));
  return { target: [...bounds.centre], distance: (4 * bounds.radius * Math.sin(half)) / Math.sin(narrowest), yaw: 0, pitch: 0, yfovDeg };
}

/** The frame budget while dragging (ms): the editor lowers the resolution during a drag to hold it. */
export const FRAME_BUDGET_RANGE_MS = { min: 5, max: 2000 };

/**
 * @type {() => { tier: string, clampS: boolean, vertexNdfCoords: boolean, toneMap: string,
 *   envSamples: number | "auto", envMethod: string, progressive: boolean, frameBudgetMs: number }}
 */
export const defaultRender = () => ({ tier: "auto", clampS: false, vertexNdfCoords: false, toneMap: TONE_MAPS[0], envSamples: DEFAULT_ENV_SAMPLES,
  envMethod: ENV_METHODS[0], progressive: false, frameBudgetMs: DEFAULT_FRAME_BUDGET_MS });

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

/** The server's scene JSON (docs/formats.md, "Formats") for this state at a given image size. */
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
    ...(scene.environment ? { environment: environmentJson(scene.environment) } : {}),
  };
}

/** The scene JSON's `environment` field (docs/environment.md, "Environment lighting"). */
export function environmentJson(environment) {
  const { builtin, image, intensity, rotationDeg, background } = environment;
  return { builtin: builtin ?? null, image: image ?? null, intensity, rotation_deg: rotationDeg, background };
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
  if (!render || !["auto", "ndf", "vertex", "pixel"].includes(render.tier)) throw new Error("render.tier is unknown");
  const toneMap = TONE_MAPS.includes(render.toneMap) ? render.toneMap : TONE_MAPS[0];  // older links have none
  const environment = scene.environment ? checkEnvironment(scene.environment) : null;  // older links have none
  const envSamples = render.envSamples ?? DEFAULT_ENV_SAMPLES;
  if (envSamples !== "auto" && !(Number.isInteger(envSamples) && envSamples >= 1 && envSamples <= 1024)) throw new Error("render.envSamples: auto or 1 to 1024");
  const envMethod = render.envMethod ?? ENV_METHODS[0];  // older links and drafts have none
  if (!ENV_METHODS.includes(envMethod)) throw new Error(`render.envMethod: one of ${ENV_METHODS.join(", ")}`);
  const frameBudgetMs = render.frameBudgetMs ?? DEFAULT_FRAME_BUDGET_MS;  // older links and drafts have none
  const { min, max } = FRAME_BUDGET_RANGE_MS;
  if (!(Number.isFinite(frameBudgetMs) && frameBudgetMs >= min && frameBudgetMs <= max)) throw new Error(`render.frameBudgetMs: ${min} to ${max}`);
  return { scene: { ...scene, environment }, view,
    render: { clampS: Boolean(render.clampS), vertexNdfCoords: Boolean(render.vertexNdfCoords), tier: render.tier, toneMap, envSamples, envMethod,
      progressive: Boolean(render.progressive), frameBudgetMs } };
}

/** Validate an environment of a link or storage; throws naming the field. */
function checkEnvironment(environment) {
  const { builtin, image, intensity, rotationDeg, background } = environment;
  const uploaded = typeof image === "string" && /^env:[0-9a-f]{32}$/.test(image);
  if (BUILTIN_ENVIRONMENTS.includes(builtin) === uploaded) throw new Error("scene.environment: one builtin or one uploaded image");
  if (!(Number.isFinite(intensity) && intensity >= 0 && intensity <= 1e6)) throw new Error("scene.environment.intensity is malformed");
  if (!(Number.isFinite(rotationDeg) && Math.abs(rotationDeg) <= 360)) throw new Error("scene.environment.rotationDeg is malformed");
  if (!ENVIRONMENT_BACKGROUNDS.includes(background)) throw new Error("scene.environment.background is unknown");
  return makeEnvironment(environment);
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
