/**
 * The display pass: the float radiance target → the canvas, through the display transform
 * of `ndfshade_core.colour.display_values` (×2^exposure, clip, sRGB encode). Not part of
 * the model, so it lives here rather than in static/shaders.
 */

import { linkProgram } from "./context.js";

const VERTEX = `#version 300 es
void main() {
  vec2 p = vec2(float((gl_VertexID << 1) & 2), float(gl_VertexID & 2));
  gl_Position = vec4(p * 2.0 - 1.0, 0.0, 1.0);
}`;

const FRAGMENT = `#version 300 es
precision highp float;
uniform highp sampler2D u_radiance;
uniform float u_gain;
out vec4 fragColor;
vec3 encode(vec3 c) {
  c = clamp(c, 0.0, 1.0);
  return mix(c * 12.92, 1.055 * pow(c, vec3(1.0 / 2.4)) - 0.055, step(vec3(0.0031308), c));
}
void main() {
  vec4 r = texelFetch(u_radiance, ivec2(gl_FragCoord.xy), 0);
  fragColor = vec4(encode(r.rgb * u_gain), 1.0);
}`;

/** A display pass bound to a context: draw(target, exposure) fills the canvas. */
export function createDisplayPass(gl) {
  const { program, uniforms } = linkProgram(gl, VERTEX, FRAGMENT);
  const vao = gl.createVertexArray();
  return {
    draw(target, exposure) {
      gl.bindFramebuffer(gl.FRAMEBUFFER, null);
      gl.viewport(0, 0, target.width, target.height);
      gl.disable(gl.DEPTH_TEST);
      gl.useProgram(program);
      gl.activeTexture(gl.TEXTURE0);
      gl.bindTexture(gl.TEXTURE_2D, target.texture);
      gl.uniform1i(uniforms.u_radiance, 0);
      gl.uniform1f(uniforms.u_gain, 2 ** exposure);
      gl.bindVertexArray(vao);
      gl.drawArrays(gl.TRIANGLES, 0, 3);
      gl.bindVertexArray(null);
    },
  };
}
