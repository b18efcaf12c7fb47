/**
 * NdfMaterial: an ndfshade material (a painted NDF, docs/model.md "The model") as a three.js
 * material. It runs the shared GLSL of static/shaders (model.glsl and the tier stages, the
 * same sources the editor and the server compile, assembled by ../gl/sources.js) as a
 * RawShaderMaterial, lit by the scene's DirectionalLights and PointLights (at most four, in
 * scene order; Li = colour × intensity, point lights without falloff as in ndfshade's model;
 * other light kinds are not seen) and shown through the renderer's tone mapping and output
 * colour space when it draws to the screen (linear radiance into render targets, as three's
 * own materials do). The tier ("ndf", "vertex": S per vertex, "pixel") and the term switches
 * (shadowing, fresnel, clampS, vertexNdfCoords) are properties, read at every draw.
 * `"shadowing": "ndf"` (masking derived from the NDF) reads the NDF's G1 table: `options.masking` (an
 * /api/masking answer), else POST /api/masking at `options.server` (default: the material URL's
 * origin, or this page's for JSON); `load` rejects when neither gives one, rather than draw the V-groove.
 * A loaded material switches to it with `await material.useNdfMasking(options)`; setting the
 * `shadowing` property to "ndf" without a table throws, for the same reason.
 *
 * three.js is a peer import ("three", resolved by the page's import map); no build step.
 *
 *     const material = await NdfMaterial.load("https://host/m/<id>");   // or material JSON
 *     scene.add(new THREE.Mesh(geometry, material));
 */

import * as THREE from "three";
import { VERSION_LINE, assembleProgramSources, loadChunks } from "../gl/sources.js";
import { eliminate, makeVariant, variantKey } from "../gl/variant.js";
import { normalize } from "../math.js";
import { decodeDiffuseImage, materialFromJson } from "../material.js";
import { normalizeNdf } from "../ndf/normalize.js";
import { rawTexels } from "../ndf/paint.js";
import { isIsotropic, needsTangentFrame } from "../ndf/symmetry.js";
import { isByAzimuth, maskingByTheta, maskingTableOf, maskingTexels } from "../gl/masking-table.js";

const MAX_LIGHTS = 4;
const SHADERS_URL = new URL("../../shaders/", import.meta.url).href;
const TONE_MAP_FUNCTIONS = {
  [THREE.LinearToneMapping]: "LinearToneMapping", [THREE.ReinhardToneMapping]: "ReinhardToneMapping",
  [THREE.CineonToneMapping]: "CineonToneMapping", [THREE.ACESFilmicToneMapping]: "ACESFilmicToneMapping",
  [THREE.AgXToneMapping]: "AgXToneMapping", [THREE.NeutralToneMapping]: "NeutralToneMapping",
  [THREE.CustomToneMapping]: "CustomToneMapping",
};
let chunks = null;

/**
 * The display transform for drawing to three's screen: its tone map (with its exposure uniform)
 * and its output transfer function, as the displayEncode that ndf.frag calls with DISPLAY_OUTPUT.
 */
function threeDisplayTransform(toneMapping, srgbOutput) {
  const toneMap = TONE_MAP_FUNCTIONS[toneMapping];
  return [THREE.ShaderChunk.tonemapping_pars_fragment, THREE.ShaderChunk.colorspace_pars_fragment,
    "vec3 displayEncode(vec3 linear, float gain) {",
    `    vec3 mapped = ${toneMap ? `${toneMap}(linear * gain)` : "linear * gain"};`,
    `    return ${srgbOutput ? "sRGBTransferOETF(vec4(mapped, 1.0)).rgb" : "mapped"};`,
    "}", ""].join("\n");
}

/** Material JSON from an object, a share link (…/m/<id>), an API URL or any URL of a material file. */
async function materialJsonFrom(source) {
  if (typeof source !== "string") return source;
  const url = new URL(source, location.href);
  const shared = /\/m\/([0-9a-f]{32})\/?$/.exec(url.pathname);
  const target = shared ? new URL(`/api/materials/${shared[1]}`, url) : url;
  const response = await fetch(target);
  if (!response.ok) throw new Error(`the material at ${target} could not be loaded (${response.status})`);
  return response.json();
}

/** The G1 table of `"shadowing": "ndf"` (gl/masking-table.js): from `given` (an /api/masking answer) or the server. */
/**
 * @param {object | null} json
 * @param {unknown} source
 * @param {{ masking?: object, server?: string }} [options]
 */
async function maskingFor(json, source, { masking: given, server } = {}) {
  if (given) return maskingTableOf(given);
  const origin = server ?? (typeof source === "string" ? new URL(source, location.href).origin : location.origin);
  const target = new URL("/api/masking", origin);
  /** @type {Response | { ok: false, status: string }} */
  let response;
  try {
    response = await fetch(target, { method: "POST", headers: { "Content-Type": "application/json" }, body: JSON.stringify({ material: json }) });
  } catch (error) {
    response = { ok: false, status: error.message };
  }
  if (!response.ok) {
    throw new Error(`"shadowing": "ndf" needs the NDF's G1 table: ${target} answered ${response.status}; pass options.masking (an /api/masking answer) or options.server`);
  }
  return maskingTableOf(await response.json());
}

/** A table by azimuth as an R32F DataTexture (row i θ = i°), NEAREST: the shader interpolates from texelFetch. */
function maskingTexture(rows) {
  const { width, height, data } = maskingTexels(rows);
  const texture = new THREE.DataTexture(data, width, height, THREE.RedFormat, THREE.FloatType, THREE.UVMapping,
    THREE.ClampToEdgeWrapping, THREE.ClampToEdgeWrapping, THREE.NearestFilter, THREE.NearestFilter);
  texture.internalFormat = "R32F";
  texture.generateMipmaps = false;
  texture.flipY = false;
  texture.needsUpdate = true;
  return texture;
}

/** A float RGBA DataTexture of H×W×3 texels (row 0 first, no flip), bilinear, no mipmaps. */
function floatTexture(width, height, rgb, scale, wrap) {
  const data = new Float32Array(width * height * 4);
  for (let k = 0, n = width * height; k < n; k++) {
    data[4 * k] = rgb[3 * k] * scale;
    data[4 * k + 1] = rgb[3 * k + 1] * scale;
    data[4 * k + 2] = rgb[3 * k + 2] * scale;
    data[4 * k + 3] = 1;
  }
  const texture = new THREE.DataTexture(data, width, height, THREE.RGBAFormat, THREE.FloatType, THREE.UVMapping,
    wrap, wrap, THREE.LinearFilter, THREE.LinearFilter);
  texture.generateMipmaps = false;
  texture.flipY = false;
  texture.needsUpdate = true;
  return texture;
}

/** The scene's first four visible directional and point lights as ndfshade lights ({vector, radiance}). */
function sceneLights(scene) {
  const found = [];
  const position = new THREE.Vector3();
  const target = new THREE.Vector3();
  scene.traverseVisible((object) => {
    if (found.length >= MAX_LIGHTS || !(object.isDirectionalLight || object.isPointLight)) return;
    object.getWorldPosition(position);
    const vector = object.isDirectionalLight
      ? [...normalize(position.clone().sub(object.target.getWorldPosition(target)).toArray()), 0]
      : [...position.toArray(), 1];
    found.push({ vector, radiance: [object.color.r, object.color.g, object.color.b].map((c) => c * object.intensity) });
  });
  return found.length ? found : [{ vector: [0, 0, 1, 0], radiance: [0, 0, 0] }];  // no light: the dark variant
}

export class NdfMaterial extends THREE.RawShaderMaterial {
  /**
   * A material from ndfshade material JSON or a URL of one (a share link works); `options`
   * sets the tier and the switches (defaults: the material's own terms, pixel tier), and for
   * `"shadowing": "ndf"` where its G1 table comes from (`masking`, `server`; see above).
   */
  static async load(source, options = {}) {
    chunks ??= loadChunks(SHADERS_URL);
    const json = await materialJsonFrom(source);
    const { params, ndf, diffuse } = await materialFromJson(json);
    const image = diffuse ? await decodeDiffuseImage(diffuse) : null;
    const masking = params.shadowing === "ndf" ? await maskingFor(json, source, options) : null;
    const material = new NdfMaterial(await chunks, params, ndf, image, { ...options, masking });
    material.loadedFrom = { json, source };
    return material;
  }

  /** Draw `"shadowing": "ndf"` from now on: the G1 table as `load` gets it (`options.masking`, `options.server`). */
  async useNdfMasking(options = {}) {
    const { json = null, source = null } = this.loadedFrom ?? {};
    this.masking = await maskingFor(json, source, options);
    this.shadowing = "ndf";
  }

  /** true (V-groove), "ndf" (needs `masking`: see `useNdfMasking`) or false; read at every draw. */
  get shadowing() { return this.shadowingTerm; }

  set shadowing(value) {
    if (value === "ndf" && !this.masking) {
      throw new Error('"shadowing": "ndf" needs the NDF\'s G1 table: use await material.useNdfMasking(), or load the material with it');
    }
    this.shadowingTerm = value;
  }

  /** The G1 table of `"shadowing": "ndf"` (by θ, or rows by azimuth), or null; sets the shader's uniforms. */
  get masking() { return this.maskingTable; }

  set masking(table) {
    if (!table && this.shadowingTerm === "ndf") throw new Error('"shadowing": "ndf" is drawn from this table: set shadowing first');
    this.uniforms.u_g1_table.value?.dispose();
    this.maskingTable = table;
    this.uniforms.u_g1.value = table ? maskingByTheta(table) : [];
    this.uniforms.u_g1_table.value = isByAzimuth(table) ? maskingTexture(table) : null;
  }

  /**
   * Use `NdfMaterial.load`; this takes the decoded parts (material.js `materialFromJson`) and, for
   * `shadowing` "ndf", the G1 table (`masking`: by θ, or rows by azimuth).
   */
  constructor(shaderChunks, params, ndf, diffuseImage, { tier = "pixel", clampS = false, vertexNdfCoords = false, masking = null } = {}) {
    // three writes the version line itself (before its SHADER_TYPE/SHADER_NAME defines); ndfshade
    // culls no face that could change the image
    super({ side: THREE.DoubleSide, glslVersion: THREE.GLSL3 });
    this.type = "NdfMaterial";
    this.chunks = shaderChunks;
    this.params = params;
    this.tier = tier;
    this.clampS = clampS;
    this.vertexNdfCoords = vertexNdfCoords;
    this.fresnel = params.fresnel;
    const normalized = normalizeNdf(rawTexels(ndf), ndf.width, ndf.height, params.normalize);
    this.isotropic = isIsotropic(normalized.data, ndf.width, ndf.height);
    this.diffuseImage = diffuseImage;
    const vec3 = (v) => new THREE.Vector3(...v);
    this.uniforms = {
      u_view_projection: { value: new THREE.Matrix4() }, u_eye: { value: new THREE.Vector3() },
      u_model: { value: new THREE.Matrix4() }, u_model_normal: { value: new THREE.Matrix3() },
      u_light_vector: { value: [] }, u_light_radiance: { value: [] },
      u_ka: { value: vec3(params.ka) }, u_kd: { value: vec3(params.kd) }, u_ks: { value: vec3(params.ks) },
      u_f0: { value: vec3(params.f0) }, u_tangent_axis: { value: vec3(normalize(params.tangentAxis)) },
      u_ndf: { value: floatTexture(ndf.width, ndf.height, normalized.data, normalized.peak > 0 ? 1 / normalized.peak : 0,
        THREE.ClampToEdgeWrapping) },
      u_ndf_peak: { value: normalized.peak },
      u_diffuse_texture: { value: diffuseImage && floatTexture(diffuseImage.width, diffuseImage.height, diffuseImage.texels, 1,
        THREE.RepeatWrapping) },
      u_display_gain: { value: 1 },
      u_g1: { value: [] },
      u_g1_table: { value: null },
    };
    this.masking = masking;
    this.shadowing = params.shadowing;
    this.programKey = null;
    this.lastVariant = null;
  }

  /**
   * The variant this draw needs (gl/variant.js, exact eliminations included) for the scene's
   * lights and this geometry: UV tangents need its `tangent` attribute, the diffuse texture its `uv`.
   */
  selection(lights, geometry) {
    const p = this.params;
    const full = makeVariant({
      tier: this.tier, lights: lights.length, anisotropic: needsTangentFrame(p.isotropy, this.isotropic),
      tangentFromUv: p.tangentSource === "uv" && geometry.hasAttribute("tangent"),
      diffuseTexture: Boolean(this.diffuseImage) && geometry.hasAttribute("uv"),
      shadowing: Boolean(this.shadowing), fresnel: this.fresnel, clampS: this.clampS, vertexNdfCoords: this.vertexNdfCoords,
      specularMicrofacet: p.specularConvention === "microfacet",
      ndfMasking: this.shadowing === "ndf", maskingByAzimuth: isByAzimuth(this.masking),
    });
    return eliminate(full, { ka: p.ka, kd: p.kd, ks: p.ks, f0: p.f0, radiances: lights.map((l) => l.radiance) });
  }

  onBeforeRender(renderer, scene, camera, geometry, object) {
    const lights = sceneLights(scene);
    const { variant, lights: kept } = this.selection(lights, geometry);
    const toScreen = renderer.getRenderTarget() === null;
    const toneMapping = this.toneMapped ? renderer.toneMapping : THREE.NoToneMapping;
    const srgb = renderer.outputColorSpace === THREE.SRGBColorSpace;
    const key = `${variantKey(variant)}|${toScreen ? `${toneMapping}|${srgb}` : "linear"}`;
    if (key !== this.programKey) {
      const { vertex, fragment } = assembleProgramSources(this.chunks, variant, {
        modelMatrix: true, displayTransform: toScreen ? threeDisplayTransform(toneMapping, srgb) : null });
      this.vertexShader = vertex.slice(VERSION_LINE.length);
      this.fragmentShader = fragment.slice(VERSION_LINE.length);
      this.programKey = key;
      this.needsUpdate = true;
    }
    this.lastVariant = variant;
    const u = this.uniforms;
    u.u_view_projection.value.multiplyMatrices(camera.projectionMatrix, camera.matrixWorldInverse);
    camera.getWorldPosition(u.u_eye.value);
    u.u_model.value.copy(object.matrixWorld);
    u.u_model_normal.value.getNormalMatrix(object.matrixWorld);
    const used = kept.map((i) => lights[i]);
    u.u_light_vector.value = used.map((l) => new THREE.Vector4(...l.vector));
    u.u_light_radiance.value = used.map((l) => new THREE.Vector3(...l.radiance));
    this.uniformsNeedUpdate = true;
  }

  dispose() {
    this.uniforms.u_ndf.value.dispose();
    this.uniforms.u_diffuse_texture.value?.dispose();
    this.uniforms.u_g1_table.value?.dispose();
    super.dispose();
  }
}

/** A BufferGeometry from the server's packed mesh (wire.js `parseMesh`): its normals, UVs and tangents as sent. */
export function geometryFromPackedMesh(mesh) {
  const geometry = new THREE.BufferGeometry();
  for (const [name, data] of Object.entries(mesh.attributes)) {
    geometry.setAttribute(name, new THREE.BufferAttribute(data, data.length / mesh.vertexCount));
  }
  geometry.setIndex(new THREE.BufferAttribute(mesh.indices, 1));
  return geometry;
}
