/**
 * The WebGL2 renderer of every tier: programs assembled from the shared GLSL in
 * static/shaders (only the variant's defines, cached per variant and output), mesh buffers in
 * the server's packed layout, the peak-scaled float NDF texture; draws into float targets
 * (linear radiance, for read-back; or a light's NDF coordinates per pixel, for painting on
 * the view) or straight to the canvas (display values through a tone map, one pass, over the
 * look-dev backdrop).
 */

import { linkProgram } from "./context.js";
import { ATTRIBUTE_LOCATIONS, variantAttributes, variantKey } from "./variant.js";
import { assembleProgramSources, backgroundPassSources, displayPassSources, prefilterPassSources } from "./sources.js";
import { clipPlanes, normalize, projectionMatrix, viewMatrix } from "../math.js";
import { clearToBackdrop } from "./display.js";
import { blurredBackgroundLod, irradianceMap, mipChain, splitEnvironment, SPARSE_MAX } from "../env/prefilter.js";
import { buildTables, ndfSamples } from "../env/sampling.js";
import { MAP_SAMPLES, MAP_SCALES, directionalTexels } from "../env/prefiltered.js";
import { maskingByTheta, maskingTexels } from "./masking-table.js";

const NDF_UNIT = 0;
const DIFFUSE_UNIT = 1;
// The environment's textures (static/shaders/docs/environment.md, "Environment"; ndfshade_core/render/gl_environment.py).
const ENV_UNIT = 2;
const ENV_IRRADIANCE_UNIT = 3;
const ENV_SPARSE_UNIT = 4;
const ENV_SAMPLES_UNIT = 5;
const MASKING_UNIT = 6;   // the G1 table by azimuth (ndfshade_core/render/gl_resources.py upload_masking_table)
const ENV_PREFILTERED_UNIT = 5;   // ENV_PREFILTERED's M, in place of ENV_SAMPLES (a variant has one or the other)
const ENV_DIRECTIONAL_UNIT = 7;   // and its directional table

/** A G1 table by azimuth as an R32F texture (gl/masking-table.js `maskingTexels`); NEAREST (the shader interpolates). */
function maskingTexture(gl, rows) {
  const { width, height, data } = maskingTexels(rows);
  const texture = gl.createTexture();
  gl.bindTexture(gl.TEXTURE_2D, texture);
  gl.pixelStorei(gl.UNPACK_ALIGNMENT, 4);
  gl.texImage2D(gl.TEXTURE_2D, 0, gl.R32F, width, height, 0, gl.RED, gl.FLOAT, data);
  for (const [name, value] of [[gl.TEXTURE_MIN_FILTER, gl.NEAREST], [gl.TEXTURE_MAG_FILTER, gl.NEAREST],
    [gl.TEXTURE_WRAP_S, gl.CLAMP_TO_EDGE], [gl.TEXTURE_WRAP_T, gl.CLAMP_TO_EDGE]]) gl.texParameteri(gl.TEXTURE_2D, name, value);
  return texture;
}

/** H·W·3 floats → RGBA Float32Array (alpha 1). */
function rgba(data, count) {
  const out = new Float32Array(count * 4);
  for (let k = 0; k < count; k++) {
    out[4 * k] = data[3 * k];
    out[4 * k + 1] = data[3 * k + 1];
    out[4 * k + 2] = data[3 * k + 2];
    out[4 * k + 3] = 1;
  }
  return out;
}

/** An equirectangular RGBA32F texture (u repeats, v clamps) of the given levels [{width, height, data}]. */
function equirectTexture(gl, levels) {
  const texture = gl.createTexture();
  gl.bindTexture(gl.TEXTURE_2D, texture);
  gl.pixelStorei(gl.UNPACK_ALIGNMENT, 4);
  levels.forEach((level, k) => gl.texImage2D(gl.TEXTURE_2D, k, gl.RGBA32F, level.width, level.height, 0, gl.RGBA, gl.FLOAT,
    rgba(level.data, level.width * level.height)));
  gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MIN_FILTER, levels.length > 1 ? gl.LINEAR_MIPMAP_LINEAR : gl.LINEAR);
  gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MAG_FILTER, gl.LINEAR);
  gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_WRAP_S, gl.REPEAT);
  gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_WRAP_T, gl.CLAMP_TO_EDGE);
  gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_BASE_LEVEL, 0);
  gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MAX_LEVEL, levels.length - 1);
  return texture;
}

/** An empty W × W/2 × layers RGBA32F 3D texture for M, LINEAR (u repeats, v and the level clamp), so one
 * fetch mixes two levels (env.glsl envPrefilteredMean); drawn layer by layer (`drawPrefilteredMap`). */
function prefilteredTexture(gl, width, layers) {
  const texture = gl.createTexture();
  gl.bindTexture(gl.TEXTURE_3D, texture);
  gl.texStorage3D(gl.TEXTURE_3D, 1, gl.RGBA32F, width, width / 2, layers);
  gl.texParameteri(gl.TEXTURE_3D, gl.TEXTURE_MIN_FILTER, gl.LINEAR);
  gl.texParameteri(gl.TEXTURE_3D, gl.TEXTURE_MAG_FILTER, gl.LINEAR);
  gl.texParameteri(gl.TEXTURE_3D, gl.TEXTURE_WRAP_S, gl.REPEAT);
  gl.texParameteri(gl.TEXTURE_3D, gl.TEXTURE_WRAP_T, gl.CLAMP_TO_EDGE);
  gl.texParameteri(gl.TEXTURE_3D, gl.TEXTURE_WRAP_R, gl.CLAMP_TO_EDGE);
  return texture;
}

/** An RGBA32F table of width × height texels, clamped, nearest-filtered unless `filter` (gl.LINEAR). */
function tableTexture(gl, width, height, texels, filter = gl.NEAREST) {
  const texture = gl.createTexture();
  gl.bindTexture(gl.TEXTURE_2D, texture);
  gl.pixelStorei(gl.UNPACK_ALIGNMENT, 4);
  gl.texImage2D(gl.TEXTURE_2D, 0, gl.RGBA32F, width, height, 0, gl.RGBA, gl.FLOAT, texels);
  gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MIN_FILTER, filter);
  gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MAG_FILTER, filter);
  gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_WRAP_S, gl.CLAMP_TO_EDGE);
  gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_WRAP_T, gl.CLAMP_TO_EDGE);
  return texture;
}

function multiply(a, b) {
  const out = new Float32Array(16);
  for (let c = 0; c < 4; c++) {
    for (let r = 0; r < 4; r++) {
      let s = 0;
      for (let k = 0; k < 4; k++) s += a[k * 4 + r] * b[c * 4 + k];
      out[c * 4 + r] = s;
    }
  }
  return out;
}

/** The inverse of a column-major 4×4 matrix (cofactors; the view-projection is never singular). */
function invert(m) {
  const [a00, a01, a02, a03, a10, a11, a12, a13, a20, a21, a22, a23, a30, a31, a32, a33] = m;
  const b00 = a00 * a11 - a01 * a10, b01 = a00 * a12 - a02 * a10, b02 = a00 * a13 - a03 * a10;
  const b03 = a01 * a12 - a02 * a11, b04 = a01 * a13 - a03 * a11, b05 = a02 * a13 - a03 * a12;
  const b06 = a20 * a31 - a21 * a30, b07 = a20 * a32 - a22 * a30, b08 = a20 * a33 - a23 * a30;
  const b09 = a21 * a32 - a22 * a31, b10 = a21 * a33 - a23 * a31, b11 = a22 * a33 - a23 * a32;
  const d = 1 / (b00 * b11 - b01 * b10 + b02 * b09 + b03 * b08 - b04 * b07 + b05 * b06);
  return new Float32Array([
    (a11 * b11 - a12 * b10 + a13 * b09) * d, (a02 * b10 - a01 * b11 - a03 * b09) * d,
    (a31 * b05 - a32 * b04 + a33 * b03) * d, (a22 * b04 - a21 * b05 - a23 * b03) * d,
    (a12 * b08 - a10 * b11 - a13 * b07) * d, (a00 * b11 - a02 * b08 + a03 * b07) * d,
    (a32 * b02 - a30 * b05 - a33 * b01) * d, (a20 * b05 - a22 * b02 + a23 * b01) * d,
    (a10 * b10 - a11 * b08 + a13 * b06) * d, (a01 * b08 - a00 * b10 - a03 * b06) * d,
    (a30 * b04 - a31 * b02 + a33 * b00) * d, (a21 * b02 - a20 * b04 - a23 * b00) * d,
    (a11 * b07 - a10 * b09 - a12 * b06) * d, (a00 * b09 - a01 * b07 + a02 * b06) * d,
    (a31 * b01 - a30 * b03 - a32 * b00) * d, (a20 * b03 - a21 * b01 + a22 * b00) * d,
  ]);
}

function floatTexture(gl, wrap) {
  const texture = gl.createTexture();
  gl.bindTexture(gl.TEXTURE_2D, texture);
  gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MIN_FILTER, gl.LINEAR);
  gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MAG_FILTER, gl.LINEAR);
  gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_WRAP_S, wrap);
  gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_WRAP_T, wrap);
  return texture;
}

/** Upload H×W×3 float texels (row 0 first) into an RGB32F texture, reallocating on resize. */
function uploadRgb(gl, texture, state, width, height, texels) {
  gl.bindTexture(gl.TEXTURE_2D, texture);
  gl.pixelStorei(gl.UNPACK_ALIGNMENT, 1);
  if (state.width !== width || state.height !== height) {
    gl.texImage2D(gl.TEXTURE_2D, 0, gl.RGB32F, width, height, 0, gl.RGB, gl.FLOAT, texels);
    state.width = width;
    state.height = height;
  } else {
    gl.texSubImage2D(gl.TEXTURE_2D, 0, 0, 0, width, height, gl.RGB, gl.FLOAT, texels);
  }
}

export class Renderer {
  /** @param gl WebGL2 context (extensions enabled); @param chunks the shader sources by file name */
  constructor(gl, chunks) {
    this.gl = gl;
    this.chunks = chunks;
    this.programs = new Map();
    this.mesh = null;
    this.ndfTexture = floatTexture(gl, gl.CLAMP_TO_EDGE);
    this.ndfState = { width: 0, height: 0, peak: 1 };
    this.diffuseTexture = null;
    this.diffuseState = { width: 0, height: 0 };
    this.environment = null;
    this.envSamples = null;
    this.sampleTables = null;  // { ndf, tables }: the CDF tables of the NDF the samples are drawn from, built once per NDF
    this.prefiltered = null;   // { map, table } textures of `setPrefiltered`
    this.masking = null;       // { rows, texture } of the last G1 table by azimuth
  }

  /**
   * Set or clear the environment (linear radiance, H·W·3 floats, row 0 = +Y, intensity not
   * applied): split as the reference does, mips and irradiance of the smooth rest, the whole
   * map (with mips) for the background. The same steps as ndfshade_core/render/gl_environment.py.
   */
  setEnvironment(radiance, width, height) {
    const gl = this.gl;
    if (this.environment) {
      const { map, background, irradiance, sparse } = this.environment;
      new Set([map, background, irradiance, sparse]).forEach((t) => gl.deleteTexture(t));
      this.environment = null;
    }
    if (!radiance) return;
    const split = splitEnvironment(radiance, width, height);
    const levels = mipChain(split.smooth, width, height);
    const map = equirectTexture(gl, levels);
    const background = split.count ? equirectTexture(gl, mipChain(radiance, width, height)) : map;
    const irradiance = equirectTexture(gl, [{ width: 64, height: 32, data: irradianceMap(split.smooth, width, height) }]);
    const table = new Float32Array(SPARSE_MAX * 2 * 4);
    for (let n = 0; n < split.count; n++) {
      for (let c = 0; c < 3; c++) {
        table[4 * n + c] = split.directions[3 * n + c];
        table[4 * (SPARSE_MAX + n) + c] = split.power[3 * n + c];
      }
    }
    const sparse = tableTexture(gl, SPARSE_MAX, 2, table);
    this.environment = { map, background, irradiance, sparse, sparseCount: split.count, width, height, maxLod: levels.length - 1 };
    this.setPrefiltered(null);
  }

  /**
   * Set or clear what ENV_PREFILTERED variants read: `built` = { width, lobes, tangents, table,
   * azimuths } from env/prefiltered.js (`mapLobes`, `texelTangents`, `directionalTable`; made off the
   * main thread by env/prefiltered-builder.js from the NDF). M is drawn here from the environment's
   * smooth map (`drawPrefilteredMap`). Cleared with each environment; the caller rebuilds it after each
   * change of the NDF, the environment or the terms.
   */
  setPrefiltered(built) {
    const gl = this.gl;
    if (this.prefiltered) {
      gl.deleteTexture(this.prefiltered.map);
      gl.deleteTexture(this.prefiltered.table);
      this.prefiltered = null;
    }
    if (!built) return;
    const { width, height, data } = directionalTexels(built.table, built.azimuths);
    this.prefiltered = { map: this.drawPrefilteredMap(built), table: tableTexture(gl, width, height, data, gl.LINEAR) };
  }

  /**
   * M as a new 3D texture: env_prefilter.frag drawn into each layer from the lobe table and texel
   * tangents over the environment's smooth map (ndfshade_core/render/gl_prefilter.py). Queued on the
   * GPU like a frame, nothing read back; the framebuffer and viewport are restored.
   */
  drawPrefilteredMap({ width, lobes, tangents }) {
    const gl = this.gl, rows = width / 2, layers = MAP_SCALES.length;
    let entry = this.programs.get("prefilter");
    if (!entry) {
      const { vertex, fragment } = prefilterPassSources(this.chunks);
      entry = linkProgram(gl, vertex, fragment);
      entry.vao = gl.createVertexArray();
      this.programs.set("prefilter", entry);
    }
    const texture = prefilteredTexture(gl, width, layers);
    const lobeTexture = tableTexture(gl, MAP_SAMPLES, 2 * layers, Float32Array.from(lobes));
    const tangentTexture = tableTexture(gl, width, rows, rgba(tangents, width * rows));
    const framebuffer = gl.createFramebuffer();
    const previous = { framebuffer: gl.getParameter(gl.FRAMEBUFFER_BINDING), viewport: gl.getParameter(gl.VIEWPORT) };
    gl.bindFramebuffer(gl.FRAMEBUFFER, framebuffer);
    gl.viewport(0, 0, width, rows);
    for (const capability of [gl.DEPTH_TEST, gl.CULL_FACE, gl.BLEND, gl.SCISSOR_TEST]) gl.disable(capability);
    gl.useProgram(entry.program);
    const u = entry.uniforms;
    [[ENV_UNIT, u.u_env, this.environment.map], [ENV_IRRADIANCE_UNIT, u.u_prefilter_lobe, lobeTexture],
      [ENV_SPARSE_UNIT, u.u_prefilter_tangents, tangentTexture]].forEach(([unit, location, bound]) => {
      gl.activeTexture(gl.TEXTURE0 + unit);
      gl.bindTexture(gl.TEXTURE_2D, bound);
      gl.uniform1i(location, unit);
    });
    gl.uniform1f(u.u_env_texel_solid_angle, (4 * Math.PI) / (this.environment.width * this.environment.height));
    gl.bindVertexArray(entry.vao);
    for (let layer = 0; layer < layers; layer++) {
      gl.framebufferTextureLayer(gl.FRAMEBUFFER, gl.COLOR_ATTACHMENT0, texture, 0, layer);
      gl.uniform1i(u.u_prefilter_level, layer);
      gl.drawArrays(gl.TRIANGLES, 0, 3);
    }
    gl.bindVertexArray(null);
    gl.bindFramebuffer(gl.FRAMEBUFFER, previous.framebuffer);
    gl.viewport(...previous.viewport);
    gl.deleteFramebuffer(framebuffer);
    gl.deleteTexture(lobeTexture);
    gl.deleteTexture(tangentTexture);
    return texture;
  }

  /** The texture of a G1 table by azimuth, made once per table. */
  maskingTable(rows) {
    if (this.masking?.rows === rows) return this.masking.texture;
    if (this.masking) this.gl.deleteTexture(this.masking.texture);
    this.masking = { rows, texture: maskingTexture(this.gl, rows) };
    return this.masking.texture;
  }

  /**
   * The NDF sample texture for `count` samples of the current NDF (ndfshade_core/environment/sampling.py),
   * the Hammersley set rotated by `offset` (progressive refinement's passes; [0, 0] otherwise).
   */
  envSampleTexture(count, offset = [0, 0]) {
    const held = this.envSamples;
    if (held && held.count === count && held.ndf === this.ndfState.normalized && held.offset.every((v, i) => v === offset[i])) return held.texture;
    if (held) this.gl.deleteTexture(held.texture);
    const { normalized, width, height } = this.ndfState;
    if (this.sampleTables?.ndf !== normalized) this.sampleTables = { ndf: normalized, tables: buildTables(normalized.data, width, height) };
    const texels = ndfSamples(normalized.data, width, height, count, offset, this.sampleTables.tables);
    const texture = tableTexture(this.gl, count, 1, texels);
    this.envSamples = { count, ndf: normalized, offset: [...offset], texture };
    return texture;
  }

  /**
   * Draw the environment along each pixel's view ray into the bound framebuffer (alpha 0),
   * or display values with `toneMap` (env_background.frag).
   */
  drawBackground(width, height, frame, toneMap = null, gain = 1) {
    const gl = this.gl;
    const env = frame.environment;
    const key = `background|${toneMap}`;
    let entry = this.programs.get(key);
    if (!entry) {
      const { vertex, fragment } = backgroundPassSources(this.chunks, toneMap);
      entry = linkProgram(gl, vertex, fragment);
      entry.vao = gl.createVertexArray();
      this.programs.set(key, entry);
    }
    const { camera } = frame;
    const [near, far] = clipPlanes(camera.eye, this.mesh.bounds.centre, this.mesh.bounds.radius);
    const viewProjection = multiply(projectionMatrix(camera.yfovDeg, width / height, near, far), viewMatrix(camera.eye, camera.target, camera.up));
    gl.disable(gl.DEPTH_TEST);
    gl.disable(gl.CULL_FACE);
    gl.useProgram(entry.program);
    const u = entry.uniforms;
    gl.uniformMatrix4fv(u.u_inverse_view_projection, false, invert(viewProjection));
    gl.uniform2f(u.u_viewport, width, height);
    gl.uniform3fv(u.u_eye, camera.eye);
    gl.uniform1f(u.u_env_background_lod, env.background === "environment" ? 0 : Math.min(blurredBackgroundLod(this.environment.width), this.environment.maxLod));
    this.bindEnvironmentMap(u, this.environment.background, env);
    if (u.u_display_gain !== undefined) gl.uniform1f(u.u_display_gain, gain);
    gl.bindVertexArray(entry.vao);
    gl.drawArrays(gl.TRIANGLES, 0, 3);
    gl.bindVertexArray(null);
  }

  /** env_map.glsl's uniforms: the map (where read), its turn and intensity. */
  bindEnvironmentMap(uniforms, texture, env) {
    const gl = this.gl;
    const angle = (env.rotationDeg * Math.PI) / 180;
    if (uniforms.u_env !== undefined) {
      gl.activeTexture(gl.TEXTURE0 + ENV_UNIT);
      gl.bindTexture(gl.TEXTURE_2D, texture);
      gl.uniform1i(uniforms.u_env, ENV_UNIT);
    }
    if (uniforms.u_env_rotation !== undefined) gl.uniform2f(uniforms.u_env_rotation, Math.cos(angle), Math.sin(angle));
    if (uniforms.u_env_intensity !== undefined) gl.uniform1f(uniforms.u_env_intensity, env.intensity);
  }

  /**
   * The linked program of a variant, compiled on first use: `output` "radiance" (float
   * targets), "coords" (view_coords.frag) or a tone map name (straight to the screen).
   */
  program(variant, output = "radiance") {
    const key = `${variantKey(variant)}|${output}`;
    let entry = this.programs.get(key);
    if (!entry) {
      const options = output === "coords" ? { coords: true } : output === "radiance" ? {} : { toneMap: output };
      const { vertex, fragment } = assembleProgramSources(this.chunks, variant, options);
      entry = linkProgram(this.gl, vertex, fragment);
      this.programs.set(key, entry);
    }
    return entry;
  }

  /** Replace the mesh (a parsed packed mesh); keeps which attributes it holds. */
  setMesh(mesh) {
    const gl = this.gl;
    if (this.mesh) {
      gl.deleteVertexArray(this.mesh.vao);
      this.mesh.buffers.forEach((b) => gl.deleteBuffer(b));
    }
    const vao = gl.createVertexArray();
    gl.bindVertexArray(vao);
    const buffers = [];
    for (const [name, data] of Object.entries(mesh.attributes)) {
      const location = ATTRIBUTE_LOCATIONS[name];
      if (location === undefined) continue;
      const buffer = gl.createBuffer();
      gl.bindBuffer(gl.ARRAY_BUFFER, buffer);
      gl.bufferData(gl.ARRAY_BUFFER, data, gl.STATIC_DRAW);
      gl.enableVertexAttribArray(location);
      gl.vertexAttribPointer(location, data.length / mesh.vertexCount, gl.FLOAT, false, 0, 0);
      buffers.push(buffer);
    }
    const indexBuffer = gl.createBuffer();
    gl.bindBuffer(gl.ELEMENT_ARRAY_BUFFER, indexBuffer);
    gl.bufferData(gl.ELEMENT_ARRAY_BUFFER, mesh.indices, gl.STATIC_DRAW);
    buffers.push(indexBuffer);
    gl.bindVertexArray(null);
    this.mesh = { vao, buffers, indexCount: mesh.indexCount, vertexCount: mesh.vertexCount, bounds: mesh.bounds, attributes: new Set(Object.keys(mesh.attributes)) };
  }

  /** True when the current mesh holds every attribute the variant reads. */
  meshServes(variant) {
    return Boolean(this.mesh) && variantAttributes(variant).every((a) => this.mesh.attributes.has(a));
  }

  /** Upload a normalized NDF ({data H×W×3, peak}) as data/peak; the peak goes in a uniform. */
  setNdf(normalized, width, height) {
    const { data, peak } = normalized;
    const scaled = new Float32Array(data.length);
    const inverse = peak > 0 ? 1 / peak : 0;
    for (let k = 0; k < data.length; k++) scaled[k] = data[k] * inverse;
    uploadRgb(this.gl, this.ndfTexture, this.ndfState, width, height, scaled);
    this.ndfState.peak = peak;
    this.ndfState.normalized = normalized;
  }

  /** Set or clear the diffuse texture (linear RGB float texels, row 0 = top of the image). */
  setDiffuse(image) {
    if (!image) {
      this.diffuse = null;
      return;
    }
    if (!this.diffuseTexture) this.diffuseTexture = floatTexture(this.gl, this.gl.REPEAT);
    uploadRgb(this.gl, this.diffuseTexture, this.diffuseState, image.width, image.height, Float32Array.from(image.texels));
    this.diffuse = image;
  }

  /**
   * Draw the mesh into `target` (a float target): frame = { variant, camera {eye, target,
   * up, yfovDeg}, lights [{type, vector, color, intensity}], material {ka, kd, ks, f0,
   * tangentAxis}, background, cullBackFaces, environment {intensity, rotationDeg, background}
   * or null }. Coverage alpha is 1 on the mesh, 0 elsewhere.
   */
  draw(target, frame) {
    this.drawInto(target.framebuffer, target.width, target.height, frame, "radiance");
  }

  /**
   * One pass of progressive refinement into the float target `accumulated`: `frame` (a sampled
   * variant) with the sample set rotated by `pass.offset` and the mip level of `pass.samples`
   * samples in all, blended in with weight `pass.weight` (1 / passes so far: the running mean;
   * EXT_float_blend), so no second target and no read-back.
   */
  accumulate(accumulated, frame, pass) {
    const gl = this.gl;
    gl.enable(gl.BLEND);
    gl.blendColor(0, 0, 0, pass.weight);
    gl.blendFunc(gl.CONSTANT_ALPHA, gl.ONE_MINUS_CONSTANT_ALPHA);
    try {
      this.drawInto(accumulated.framebuffer, accumulated.width, accumulated.height, frame, "radiance", { pass });
    } finally {
      gl.disable(gl.BLEND);
    }
  }

  /**
   * Show the float image `accumulated` (radiance, coverage alpha) on the canvas: the backdrop or
   * the environment behind, as `drawToScreen` draws them, then its covered pixels through the
   * display pass (display_pass.frag with COVERED_ONLY).
   */
  showAccumulated(accumulated, frame, exposure) {
    const gl = this.gl;
    const { width, height } = accumulated;
    gl.bindFramebuffer(gl.FRAMEBUFFER, null);
    gl.viewport(0, 0, width, height);
    if (frame.environment && this.environment && frame.environment.background !== "colour" && this.mesh) {
      this.drawBackground(width, height, frame, frame.toneMap, 2 ** exposure);
    } else {
      clearToBackdrop(gl, width, height);
    }
    const key = `accumulated|${frame.toneMap}`;
    let entry = this.programs.get(key);
    if (!entry) {
      const { vertex, fragment } = displayPassSources(this.chunks, frame.toneMap, { coveredOnly: true });
      entry = linkProgram(gl, vertex, fragment);
      entry.vao = gl.createVertexArray();
      this.programs.set(key, entry);
    }
    gl.disable(gl.DEPTH_TEST);
    gl.disable(gl.CULL_FACE);
    gl.useProgram(entry.program);
    gl.activeTexture(gl.TEXTURE0);
    gl.bindTexture(gl.TEXTURE_2D, accumulated.texture);
    gl.uniform1i(entry.uniforms.u_image, 0);
    gl.uniform1f(entry.uniforms.u_display_gain, 2 ** exposure);
    gl.bindVertexArray(entry.vao);
    gl.drawArrays(gl.TRIANGLES, 0, 3);
    gl.bindVertexArray(null);
  }

  /**
   * Draw, into a float target, the NDF coordinates (h·t, h·b) of light `lightIndex`'s half
   * vector per pixel (view_coords.frag; `frame.variant` must be anisotropic), z = 1 where
   * that light has a specular term, alpha = coverage.
   */
  drawCoords(target, frame, lightIndex) {
    this.drawInto(target.framebuffer, target.width, target.height, { ...frame, background: [0, 0, 0] }, "coords", { lightIndex });
  }

  /**
   * Draw the mesh straight to the canvas (width × height) in display values: the same
   * program with DISPLAY_OUTPUT and `frame.toneMap`'s define, so no float target and no
   * second pass (the editor's view), over the neutral backdrop.
   */
  drawToScreen(width, height, frame, exposure) {
    this.drawInto(null, width, height, frame, frame.toneMap, { gain: 2 ** exposure });
  }

  /** One draw into `framebuffer` with the program for `output` (see `program`). */
  drawInto(framebuffer, width, height, frame, output, { gain = 1, lightIndex = 0, pass = null } = {}) {
    const gl = this.gl;
    const { variant, camera, lights, material, background, masking } = frame;
    const display = output !== "radiance" && output !== "coords";
    const { program, uniforms } = this.program(variant, output);
    gl.bindFramebuffer(gl.FRAMEBUFFER, framebuffer);
    gl.viewport(0, 0, width, height);
    const behind = frame.environment && this.environment && frame.environment.background !== "colour" && output !== "coords" && this.mesh;
    if (pass) {
      // a refinement pass blends into what the target holds: nothing cleared but depth
    } else if (display && !behind) {
      clearToBackdrop(gl, width, height);
    } else {
      gl.clearColor(background[0], background[1], background[2], 0);
      gl.clear(gl.COLOR_BUFFER_BIT);
    }
    if (behind) this.drawBackground(width, height, frame, display ? output : null, gain);
    gl.clearDepth(1);
    gl.enable(gl.DEPTH_TEST);
    gl.depthFunc(gl.LESS);
    if (frame.cullBackFaces) {
      gl.enable(gl.CULL_FACE);
      gl.cullFace(gl.BACK);
      gl.frontFace(gl.CCW);
    } else {
      gl.disable(gl.CULL_FACE);
    }
    gl.clear(gl.DEPTH_BUFFER_BIT);
    if (!this.mesh) return;
    gl.useProgram(program);
    const [near, far] = clipPlanes(camera.eye, this.mesh.bounds.centre, this.mesh.bounds.radius);
    const projection = projectionMatrix(camera.yfovDeg, width / height, near, far);
    const set = (name, fn) => uniforms[name] !== undefined && fn(uniforms[name]);
    set("u_view_projection", (u) => gl.uniformMatrix4fv(u, false, multiply(projection, viewMatrix(camera.eye, camera.target, camera.up))));
    set("u_eye", (u) => gl.uniform3fv(u, camera.eye));
    const used = lights.slice(0, variant.lights);
    set("u_light_vector", (u) => gl.uniform4fv(u, used.flatMap((l) => (l.type === "point" ? [...l.vector, 1] : [...normalize(l.vector), 0]))));
    set("u_light_radiance", (u) => gl.uniform3fv(u, used.flatMap((l) => l.color.map((c) => c * l.intensity))));
    set("u_ka", (u) => gl.uniform3fv(u, material.ka));
    set("u_kd", (u) => gl.uniform3fv(u, material.kd));
    set("u_ks", (u) => gl.uniform3fv(u, material.ks));
    set("u_f0", (u) => gl.uniform3fv(u, material.f0));
    set("u_tangent_axis", (u) => gl.uniform3fv(u, normalize(material.tangentAxis)));
    gl.activeTexture(gl.TEXTURE0 + NDF_UNIT);
    gl.bindTexture(gl.TEXTURE_2D, this.ndfTexture);
    set("u_ndf", (u) => gl.uniform1i(u, NDF_UNIT));
    set("u_ndf_peak", (u) => gl.uniform1f(u, this.ndfState.peak));
    if (variant.maskingByAzimuth) {
      gl.activeTexture(gl.TEXTURE0 + MASKING_UNIT);
      gl.bindTexture(gl.TEXTURE_2D, this.maskingTable(masking));
      set("u_g1_table", (u) => gl.uniform1i(u, MASKING_UNIT));
    } else if (variant.ndfMasking) {
      set("u_g1", (u) => gl.uniform1fv(u, maskingByTheta(masking)));
    }
    if (display) set("u_display_gain", (u) => gl.uniform1f(u, gain));
    set("u_coords_light", (u) => gl.uniform1i(u, lightIndex));
    if (variant.diffuseTexture && this.diffuseTexture) {
      gl.activeTexture(gl.TEXTURE0 + DIFFUSE_UNIT);
      gl.bindTexture(gl.TEXTURE_2D, this.diffuseTexture);
      set("u_diffuse_texture", (u) => gl.uniform1i(u, DIFFUSE_UNIT));
    }
    if (variant.environment && this.environment) {
      const env = this.environment;
      this.bindEnvironmentMap(uniforms, env.map, frame.environment);
      gl.activeTexture(gl.TEXTURE0 + ENV_SPARSE_UNIT);
      gl.bindTexture(gl.TEXTURE_2D, env.sparse);
      set("u_env_sparse", (u) => gl.uniform1i(u, ENV_SPARSE_UNIT));
      set("u_env_sparse_count", (u) => gl.uniform1i(u, env.sparseCount));
      gl.activeTexture(gl.TEXTURE0 + ENV_IRRADIANCE_UNIT);
      gl.bindTexture(gl.TEXTURE_2D, env.irradiance);
      set("u_env_irradiance", (u) => gl.uniform1i(u, ENV_IRRADIANCE_UNIT));
      if (variant.envSamples > 0) {
        gl.activeTexture(gl.TEXTURE0 + ENV_SAMPLES_UNIT);
        gl.bindTexture(gl.TEXTURE_2D, this.envSampleTexture(variant.envSamples, pass?.offset));
        set("u_env_samples", (u) => gl.uniform1i(u, ENV_SAMPLES_UNIT));
        // the mip level follows the samples' spacing, log2 of 1/sqrt(N Ω p): a pass of progressive
        // refinement reads the level of all its passes' samples (N × passes), as if Ω were that much larger
        const spread = pass ? pass.samples / variant.envSamples : 1;
        set("u_env_texel_solid_angle", (u) => gl.uniform1f(u, (spread * 4 * Math.PI) / (env.width * env.height)));
        set("u_env_max_lod", (u) => gl.uniform1f(u, env.maxLod));
      }
      if (variant.envPrefiltered) {
        if (!this.prefiltered) throw new Error("the prefiltered environment is not built yet (Renderer.setPrefiltered)");
        gl.activeTexture(gl.TEXTURE0 + ENV_PREFILTERED_UNIT);
        gl.bindTexture(gl.TEXTURE_3D, this.prefiltered.map);
        set("u_env_prefiltered", (u) => gl.uniform1i(u, ENV_PREFILTERED_UNIT));
        gl.activeTexture(gl.TEXTURE0 + ENV_DIRECTIONAL_UNIT);
        gl.bindTexture(gl.TEXTURE_2D, this.prefiltered.table);
        set("u_env_directional", (u) => gl.uniform1i(u, ENV_DIRECTIONAL_UNIT));
      }
    }
    gl.bindVertexArray(this.mesh.vao);
    gl.drawElements(gl.TRIANGLES, this.mesh.indexCount, gl.UNSIGNED_INT, 0);
    gl.bindVertexArray(null);
  }
}
