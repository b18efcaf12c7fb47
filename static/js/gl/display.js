/**
 * The look-dev view's display side: the neutral backdrop behind the mesh, and the display
 * pass (static/shaders/display.glsl over a float image, exactly what the server runs for its
 * PNGs) for comparing the browser's tone maps with the server's.
 */

import { linkProgram } from "./context.js";
import { displayPassSources } from "./sources.js";

/** Display (sRGB-encoded) grey of the backdrop at the top and the bottom of the view. */
export const BACKDROP_TOP = [0.36, 0.365, 0.375];
export const BACKDROP_BOTTOM = [0.2, 0.203, 0.21];
const BACKDROP_BANDS = 64;  // steps finer than one 8-bit code of the 0.16 gradient

/**
 * Fill the bound framebuffer with the vertical grey gradient (display values, not radiance:
 * it is the room around the mesh, not part of the scene) using scissored clears: no draw
 * call, and the mesh then covers it. The scene's `background` still colours server renders.
 */
export function clearToBackdrop(gl, width, height) {
  gl.enable(gl.SCISSOR_TEST);
  const bands = Math.min(BACKDROP_BANDS, height);
  for (let k = 0; k < bands; k++) {
    const top = Math.round((k * height) / bands);
    const bottom = Math.round(((k + 1) * height) / bands);
    const s = (k + 0.5) / bands;  // 0 at the top of the view
    const [r, g, b] = BACKDROP_TOP.map((c, i) => c + (BACKDROP_BOTTOM[i] - c) * s);
    gl.scissor(0, height - bottom, width, bottom - top);
    gl.clearColor(r, g, b, 1);
    gl.clear(gl.COLOR_BUFFER_BIT);
  }
  gl.disable(gl.SCISSOR_TEST);
}

/**
 * 8-bit RGBA display values (row 0 first, as given) of linear RGBA floats (row 0 first)
 * through display.glsl's `toneMap` after ×2^exposure: the server's `render.gl_display` pass.
 */
export function displayImage(gl, chunks, rgba, width, height, toneMap, exposure = 0) {
  const { vertex, fragment } = displayPassSources(chunks, toneMap);
  const { program, uniforms } = linkProgram(gl, vertex, fragment);
  const texture = gl.createTexture();
  const target = gl.createTexture();
  const framebuffer = gl.createFramebuffer();
  const vao = gl.createVertexArray();
  try {
    gl.activeTexture(gl.TEXTURE0);
    gl.bindTexture(gl.TEXTURE_2D, texture);
    gl.pixelStorei(gl.UNPACK_ALIGNMENT, 4);
    gl.texImage2D(gl.TEXTURE_2D, 0, gl.RGBA32F, width, height, 0, gl.RGBA, gl.FLOAT, rgba);
    gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MIN_FILTER, gl.NEAREST);
    gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MAG_FILTER, gl.NEAREST);
    gl.bindTexture(gl.TEXTURE_2D, target);
    gl.texStorage2D(gl.TEXTURE_2D, 1, gl.RGBA8, width, height);
    gl.bindFramebuffer(gl.FRAMEBUFFER, framebuffer);
    gl.framebufferTexture2D(gl.FRAMEBUFFER, gl.COLOR_ATTACHMENT0, gl.TEXTURE_2D, target, 0);
    gl.viewport(0, 0, width, height);
    gl.disable(gl.DEPTH_TEST);
    gl.disable(gl.CULL_FACE);
    gl.useProgram(program);
    gl.bindTexture(gl.TEXTURE_2D, texture);
    gl.uniform1i(uniforms.u_image, 0);
    gl.uniform1f(uniforms.u_display_gain, 2 ** exposure);
    gl.bindVertexArray(vao);
    gl.drawArrays(gl.TRIANGLES, 0, 3);
    gl.bindVertexArray(null);
    const out = new Uint8Array(width * height * 4);
    gl.readPixels(0, 0, width, height, gl.RGBA, gl.UNSIGNED_BYTE, out);
    return out;
  } finally {
    gl.bindFramebuffer(gl.FRAMEBUFFER, null);
    gl.deleteVertexArray(vao);
    gl.deleteFramebuffer(framebuffer);
    gl.deleteTexture(target);
    gl.deleteTexture(texture);
    gl.deleteProgram(program);
  }
}
