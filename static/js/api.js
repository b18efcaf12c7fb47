/**
 * The server's HTTP API as small async functions. Every failure becomes an ApiError whose
 * message is fit to show the user: the server's `{"error", "field"}` text, or a sentence
 * saying the server cannot be reached.
 */

import { parseImage, parseMesh, splitWire } from "./wire.js";

/** A failed request, with the message to show and the field it concerns (if any). */
export class ApiError extends Error {
  constructor(message, field = null, status = 0) {
    super(message);
    this.field = field;
    this.status = status;
  }
}

/** @type {(path: string) => () => void} */
let requestTracker = () => () => {};

/**
 * Have `track(path)` called as each request starts; it returns the function called when the
 * request has ended, body read (the editor's busy indicator).
 */
export function trackRequests(track) { requestTracker = track; }

/** Fetch `path` and return `read(response)` (the body), tracked from the start to the body's end. */
async function request(path, init = {}, read = (response) => response) {
  const done = requestTracker(path);
  try {
    return await read(await respond(path, init));
  } finally {
    done();
  }
}

async function respond(path, init) {
  let response;
  try {
    response = await fetch(path, init);
  } catch {
    throw new ApiError("The ndfshade server cannot be reached; check that `ndfshade serve` is running.");
  }
  if (!response.ok) {
    let message = `${response.status} ${response.statusText}`;
    let field = null;
    try {
      const body = await response.json();
      if (body && typeof body.error === "string") {
        message = body.error;
        field = body.field ?? null;
      }
    } catch {
      // not JSON: keep the status line
    }
    throw new ApiError(field ? `${field}: ${message}` : message, field, response.status);
  }
  return response;
}

const jsonInit = (body) => ({ method: "POST", headers: { "content-type": "application/json" }, body: JSON.stringify(body) });

/** A builtin mesh with the vertex attributes asked for (comma list of normal, uv, tangent). */
export async function fetchBuiltinMesh(name, attributes, params = {}) {
  const query = new URLSearchParams({ attributes: attributes.join(","), ...params });
  return parseMesh(await request(`/api/builtin-meshes/${encodeURIComponent(name)}?${query}`, {}, (r) => r.arrayBuffer()));
}

/** An uploaded mesh by id (`params` may carry tangent_axis). */
export async function fetchMesh(id, attributes, params = {}) {
  const query = new URLSearchParams({ attributes: attributes.join(","), ...params });
  return parseMesh(await request(`/api/meshes/${encodeURIComponent(id)}?${query}`, {}, (r) => r.arrayBuffer()));
}

/**
 * Upload a mesh file (or `{ name, file }` parts: the mesh and the files its glTF names) with
 * ingest options sent as form fields beside `file` (`up_axis`, `recenter`, `smooth_angle_deg`,
 * `flip_normals`; absent ones are left to the server); resolves to the server's JSON answer (with its `id`).
 */
export async function uploadMesh(files, options = {}) {
  return request("/api/meshes", { method: "POST", body: meshUploadForm(files, options) }, (r) => r.json());
}

/** The multipart form of a mesh upload: a `file` part per file (named with its folder path), then each option that is set, as text. */
export function meshUploadForm(files, options = {}) {
  const form = new FormData();
  const parts = files instanceof Blob ? [{ name: /** @type {File} */ (files).name, file: files }] : files;
  for (const { name, file } of parts) form.append("file", file, name);
  for (const [key, value] of Object.entries(options)) if (value !== null && value !== undefined) form.append(key, String(value));
  return form;
}

/** Store a material, remixed from the stored material `parent` if given; resolves to the server's JSON answer (with its `id`). */
export async function saveMaterial(materialJson, parent = null) {
  const query = parent ? `?${new URLSearchParams({ parent })}` : "";
  return request(`/api/materials${query}`, jsonInit(materialJson), (r) => r.json());
}

/** A page of shared materials, newest first: { materials, next_cursor } (`cursor` from the previous page). */
export async function listMaterials(cursor = null, limit = 24) {
  const query = new URLSearchParams({ limit: String(limit), ...(cursor ? { cursor } : {}) });
  return request(`/api/materials?${query}`, {}, (r) => r.json());
}

/** A stored material's JSON by id. */
export async function fetchMaterial(id) {
  return request(`/api/materials/${encodeURIComponent(id)}`, {}, (r) => r.json());
}

/** The material library: { version, entries: [{ id, name, kind, description, material_url, thumbnail_url }] }. */
export async function listLibrary() {
  return request("/api/library", {}, (r) => r.json());
}

/** A library entry's complete material JSON. */
export async function fetchLibraryMaterial(id) {
  return request(`/api/library/${encodeURIComponent(id)}`, {}, (r) => r.json());
}

/** The URL of an environment's small tone-mapped preview PNG: a builtin's name, or an uploaded one's `env:<id>`. */
export function environmentPreviewUrl(value) {
  return value.startsWith("env:") ? `/api/environments/${encodeURIComponent(value.slice(4))}/preview.png`
    : `/api/builtin-environments/${encodeURIComponent(value)}/preview.png`;
}

/**
 * A stored material on a mesh as glTF 2.0 binary (a Blob): `mesh` is the scene's mesh, an
 * uploaded one (`{id}`) or a builtin with its parameters (`{builtin, params}`).
 */
export async function exportGlb(id, mesh) {
  const query = new URLSearchParams(mesh.id ? { mesh: mesh.id } : { mesh: mesh.builtin, ...mesh.params });
  return request(`/api/materials/${encodeURIComponent(id)}/export.glb?${query}`, {}, (r) => r.blob());
}

/** The server's auto-tier decision for a scene (POST /api/auto): { tier, budget_db, predicted_db, measured_db, reason, decide_ms }. */
export async function decideTier(body) {
  return request("/api/auto", jsonInit(body), (r) => r.json());
}

/** Analytic GGX and Beckmann fits of a material's NDF (POST /api/fit): { fits: [{ model, alpha_x, alpha_y, rotation_deg, relative_l2, render_psnr_db }] }. */
export async function fitMaterial(material) {
  return request("/api/fit", jsonInit({ material }), (r) => r.json());
}

/**
 * Paint by example as a long job (POST /api/jobs/infer, then its status every `pollMs`): POST /api/infer's
 * answer, { material, report: { pixels_used, relative_residual, disk_fraction_constrained, texels_filled,
 * psnr_db, … } }, with `onProgress(status)` called as the solve reports its steps ({ progress, phrase, eta_s }).
 */
export async function inferNdfJob(body, onProgress = (status) => {}, pollMs = 250) {
  let status = await request("/api/jobs/infer", jsonInit(body), (r) => r.json());
  while (status.state === "queued" || status.state === "running") {
    onProgress(status);
    await new Promise((resolve) => setTimeout(resolve, pollMs));
    status = await fetchJob(status.id);
  }
  if (status.state !== "done") {
    const field = status.error?.field ?? null;
    const message = status.state === "cancelled" ? "the solve was cancelled" : status.error?.message ?? "the solve failed";
    throw new ApiError(field ? `${field}: ${message}` : message, field);
  }
  return request(status.result.json, {}, (r) => r.json());
}

/** The G1 table of a material's NDF (POST /api/masking): { angles_deg, g1 } at θ = 0…90°. */
export async function maskingTable(material) {
  return request("/api/masking", jsonInit({ material }), (r) => r.json());
}

/**
 * Start a path-traced final render (POST /api/jobs/pathtraced: { material, scene, size, spp, max_depth, tone_map }):
 * the job's status, { id, state, progress, phrase, eta_s, status_url, result? } (state "done" at once when cached).
 */
export async function startPathtraced(body) {
  return request("/api/jobs/pathtraced", jsonInit(body), (r) => r.json());
}

/** A long job's status by id (GET /api/jobs/{id}); not tracked by the busy indicator (it is polled). */
export async function fetchJob(id) {
  return (await respond(`/api/jobs/${encodeURIComponent(id)}`, {})).json();
}

/** Cancel a long job (DELETE /api/jobs/{id}): its status once it has stopped. */
export async function cancelJob(id) {
  return request(`/api/jobs/${encodeURIComponent(id)}`, { method: "DELETE" }, (r) => r.json());
}

/** A float render by the server: { width, height, tier, renderMs, variant, auto, pixels } (auto: tier "auto"'s choice). */
export async function renderOnServer(body) {
  return parseImage(await request("/api/render", jsonInit(body), (r) => r.arrayBuffer()));
}

/** Environment radiance (ndfshade.image/1, float32 H×W×3, row 0 = +Y): { width, height, radiance }. */
function parseRadiance(buffer) {
  const { header, payload } = splitWire(buffer);
  if (header.format !== "ndfshade.image/1" || header.dtype !== "float32" || header.channels !== 3) {
    throw new Error(`unexpected environment format ${header.format}/${header.dtype}/${header.channels}`);
  }
  const count = header.width * header.height * 3;
  if (payload.byteLength < count * 4) throw new Error("environment payload is truncated");
  return { width: header.width, height: header.height, radiance: new Float32Array(payload.buffer, payload.byteOffset, count) };
}

/** A builtin environment's radiance (studio, overcast, sunset). */
export async function fetchBuiltinEnvironment(name) {
  return parseRadiance(await request(`/api/builtin-environments/${encodeURIComponent(name)}/radiance`, {}, (r) => r.arrayBuffer()));
}

/** An uploaded environment's decoded radiance by id. */
export async function fetchEnvironment(id) {
  return parseRadiance(await request(`/api/environments/${encodeURIComponent(id)}/radiance`, {}, (r) => r.arrayBuffer()));
}

/** Upload an .hdr/.exr/.npy/.png/.jpg environment; resolves to the server's answer ({ id, image: "env:<id>", … }). */
export async function uploadEnvironment(file) {
  const form = new FormData();
  form.append("file", file, file.name);
  return request("/api/environments", { method: "POST", body: form }, (r) => r.json());
}
