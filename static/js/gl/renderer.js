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
import { assembleProgramSources } from "./sources.js";
import { clipPlanes, normalize, projectionMatrix, viewMatrix } from "../math.js";
import { clearToBackdrop } from "./display.js";

const NDF_UNIT = 0;
const DIFFUSE_UNIT = 1;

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
   * tangentAxis}, background, cullBackFaces }. Coverage alpha is 1 on the mesh, 0 elsewhere.
   */
  draw(target, frame) {
    this.drawInto(target.framebuffer, target.width, target.height, frame, "radiance");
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
  drawInto(framebuffer, width, height, frame, output, { gain = 1, lightIndex = 0 } = {}) {
    const gl = this.gl;
    const { variant, camera, lights, material, background, masking } = frame;
    const display = output !== "radiance" && output !== "coords";
    const { program, uniforms } = this.program(variant, output);
    gl.bindFramebuffer(gl.FRAMEBUFFER, framebuffer);
    gl.viewport(0, 0, width, height);
    if (display) {
      clearToBackdrop(gl, width, height);
    } else {
      gl.clearColor(background[0], background[1], background[2], 0);
      gl.clear(gl.COLOR_BUFFER_BIT);
    }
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
    if (variant.ndfMasking) set("u_g1", (u) => gl.uniform1fv(u, masking));
    if (display) set("u_display_gain", (u) => gl.uniform1f(u, gain));
    set("u_coords_light", (u) => gl.uniform1i(u, lightIndex));
    if (variant.diffuseTexture && this.diffuseTexture) {
      gl.activeTexture(gl.TEXTURE0 + DIFFUSE_UNIT);
      gl.bindTexture(gl.TEXTURE_2D, this.diffuseTexture);
      set("u_diffuse_texture", (u) => gl.uniform1i(u, DIFFUSE_UNIT));
    }
    gl.bindVertexArray(this.mesh.vao);
    gl.drawElements(gl.TRIANGLES, this.mesh.indexCount, gl.UNSIGNED_INT, 0);
    gl.bindVertexArray(null);
  }
}
