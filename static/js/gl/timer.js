/**
 * Frame timing: GPU time from EXT_disjoint_timer_query_webgl2 where offered (results
 * arrive a few frames later), else wall time until the frame is complete. "Complete" is
 * forced by reading back one pixel: Chromium's gl.finish() returns before a software
 * (SwiftShader) frame is done, a one-pixel readPixels cannot.
 */

/** Block until everything drawn so far is finished (one-pixel read of the bound framebuffer). */
export function syncGpu(gl) {
  const framebuffer = gl.getParameter(gl.READ_FRAMEBUFFER_BINDING);
  if (framebuffer) gl.readPixels(0, 0, 1, 1, gl.RGBA, gl.FLOAT, new Float32Array(4));
  else gl.readPixels(0, 0, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, new Uint8Array(4));
}

export class FrameTimer {
  constructor(gl, timerExt) {
    this.gl = gl;
    this.ext = timerExt;
    this.pending = [];
    this.lastMs = null;
    this.kind = timerExt ? "GPU" : "wall";
  }

  /** Time `draw()`; returns nothing, updates `lastMs` when a measurement is ready. */
  measure(draw) {
    const gl = this.gl;
    if (this.ext) {
      const query = gl.createQuery();
      gl.beginQuery(this.ext.TIME_ELAPSED_EXT, query);
      draw();
      gl.endQuery(this.ext.TIME_ELAPSED_EXT);
      this.pending.push(query);
      this.poll();
      return;
    }
    const start = performance.now();
    draw();
    syncGpu(gl);
    this.lastMs = performance.now() - start;
  }

  poll() {
    const gl = this.gl;
    const disjoint = gl.getParameter(this.ext.GPU_DISJOINT_EXT);
    while (this.pending.length && gl.getQueryParameter(this.pending[0], gl.QUERY_RESULT_AVAILABLE)) {
      const query = this.pending.shift();
      if (!disjoint) this.lastMs = gl.getQueryParameter(query, gl.QUERY_RESULT) / 1e6;
      gl.deleteQuery(query);
    }
  }
}

/** Median wall ms of `frames` runs of `draw`, each waited for, after one warm-up run. */
export function timeFrames(gl, draw, frames = 5) {
  draw();
  syncGpu(gl);
  const times = [];
  for (let k = 0; k < frames; k++) {
    const start = performance.now();
    draw();
    syncGpu(gl);
    times.push(performance.now() - start);
  }
  times.sort((a, b) => a - b);
  return times[Math.floor(times.length / 2)];
}

/**
 * Median GPU ms of `frames` runs of `draw` measured with EXT_disjoint_timer_query_webgl2
 * (results arrive asynchronously); null when the GPU reported a disjoint interval.
 */
export async function timeFramesGpu(gl, ext, draw, frames = 5) {
  draw();
  const queries = [];
  for (let k = 0; k < frames; k++) {
    const query = gl.createQuery();
    gl.beginQuery(ext.TIME_ELAPSED_EXT, query);
    draw();
    gl.endQuery(ext.TIME_ELAPSED_EXT);
    queries.push(query);
  }
  const last = queries[queries.length - 1];
  while (!gl.getQueryParameter(last, gl.QUERY_RESULT_AVAILABLE)) await new Promise((r) => requestAnimationFrame(r));
  const disjoint = gl.getParameter(ext.GPU_DISJOINT_EXT);
  const times = queries.map((q) => gl.getQueryParameter(q, gl.QUERY_RESULT) / 1e6).sort((a, b) => a - b);
  queries.forEach((q) => gl.deleteQuery(q));
  return disjoint ? null : times[Math.floor(times.length / 2)];
}
