/**
 * A WebGL2 context with the extensions the renderer cannot work without: float render
 * targets (EXT_color_buffer_float) and LINEAR filtering of float textures
 * (OES_texture_float_linear; without it such textures silently sample 0).
 */

/** WebGL2 missing or unusable, with a sentence to show the user. */
export class GlUnavailable extends Error {}

/** The canvas's WebGL2 context with required extensions enabled, plus the optional timer. */
export function createContext(canvas) {
  const gl = canvas.getContext("webgl2", { antialias: false, alpha: false, depth: true, powerPreference: "high-performance" });
  if (!gl) throw new GlUnavailable("This browser cannot create a WebGL2 context, which the editor needs. Try a current Chrome, Firefox or Safari with hardware acceleration enabled.");
  for (const name of ["EXT_color_buffer_float", "OES_texture_float_linear"]) {
    if (!gl.getExtension(name)) throw new GlUnavailable(`WebGL2 here lacks ${name}, which the editor needs for float NDF textures and targets.`);
  }
  return { gl, timer: gl.getExtension("EXT_disjoint_timer_query_webgl2") };
}

/** Compile and link a program from two sources; errors carry the driver's log. */
export function linkProgram(gl, vertexSource, fragmentSource, attributeLocations = {}) {
  const compile = (type, source) => {
    const shader = gl.createShader(type);
    gl.shaderSource(shader, source);
    gl.compileShader(shader);
    if (!gl.getShaderParameter(shader, gl.COMPILE_STATUS)) {
      const log = gl.getShaderInfoLog(shader);
      gl.deleteShader(shader);
      throw new Error(`${type === gl.VERTEX_SHADER ? "vertex" : "fragment"} shader failed to compile: ${log}`);
    }
    return shader;
  };
  const vs = compile(gl.VERTEX_SHADER, vertexSource);
  const fs = compile(gl.FRAGMENT_SHADER, fragmentSource);
  const program = gl.createProgram();
  gl.attachShader(program, vs);
  gl.attachShader(program, fs);
  for (const [name, location] of Object.entries(attributeLocations)) gl.bindAttribLocation(program, location, name);
  gl.linkProgram(program);
  gl.deleteShader(vs);
  gl.deleteShader(fs);
  if (!gl.getProgramParameter(program, gl.LINK_STATUS)) throw new Error(`program failed to link: ${gl.getProgramInfoLog(program)}`);
  const uniforms = {};
  const count = gl.getProgramParameter(program, gl.ACTIVE_UNIFORMS);
  for (let i = 0; i < count; i++) {
    const info = gl.getActiveUniform(program, i);
    const name = info.name.replace(/\[0\]$/, "");
    uniforms[name] = gl.getUniformLocation(program, info.name);
  }
  return { program, uniforms };
}

/** An RGBA32F colour + depth framebuffer of a size (the float target every tier renders into). */
export function createFloatTarget(gl, width, height) {
  const texture = gl.createTexture();
  gl.bindTexture(gl.TEXTURE_2D, texture);
  gl.texStorage2D(gl.TEXTURE_2D, 1, gl.RGBA32F, width, height);
  gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MIN_FILTER, gl.NEAREST);
  gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MAG_FILTER, gl.NEAREST);
  const depth = gl.createRenderbuffer();
  gl.bindRenderbuffer(gl.RENDERBUFFER, depth);
  gl.renderbufferStorage(gl.RENDERBUFFER, gl.DEPTH_COMPONENT32F, width, height);
  const framebuffer = gl.createFramebuffer();
  gl.bindFramebuffer(gl.FRAMEBUFFER, framebuffer);
  gl.framebufferTexture2D(gl.FRAMEBUFFER, gl.COLOR_ATTACHMENT0, gl.TEXTURE_2D, texture, 0);
  gl.framebufferRenderbuffer(gl.FRAMEBUFFER, gl.DEPTH_ATTACHMENT, gl.RENDERBUFFER, depth);
  const status = gl.checkFramebufferStatus(gl.FRAMEBUFFER);
  gl.bindFramebuffer(gl.FRAMEBUFFER, null);
  if (status !== gl.FRAMEBUFFER_COMPLETE) throw new Error(`float render target is incomplete (0x${status.toString(16)})`);
  return {
    width, height, texture, framebuffer,
    dispose() {
      gl.deleteFramebuffer(framebuffer);
      gl.deleteRenderbuffer(depth);
      gl.deleteTexture(texture);
    },
  };
}

/** Read a float target back as Float32Array H×W×4 with row 0 at the top (the wire layout). */
export function readFloatTarget(gl, target) {
  const { width, height } = target;
  const bottomUp = new Float32Array(width * height * 4);
  gl.bindFramebuffer(gl.FRAMEBUFFER, target.framebuffer);
  gl.readPixels(0, 0, width, height, gl.RGBA, gl.FLOAT, bottomUp);
  gl.bindFramebuffer(gl.FRAMEBUFFER, null);
  const out = new Float32Array(bottomUp.length);
  const row = width * 4;
  for (let i = 0; i < height; i++) out.set(bottomUp.subarray((height - 1 - i) * row, (height - i) * row), i * row);
  return out;
}
