/**
 * Frame timing without blocking. The editor's frames are never waited for: each one is
 * followed by a fence (`fenceSync`), polled with `clientWaitSync(…, 0)` from later tasks,
 * so the page knows when a frame is complete (the busy indicator, "one frame in flight")
 * and, without a timer extension, its wall time. With EXT_disjoint_timer_query_webgl2 the
 * time is the GPU's own, from a query whose result arrives a few frames later.
 *
 * `syncGpu`/`timeFrames` do block (a one-pixel read-back: Chromium's gl.finish() returns
 * before a software (SwiftShader) frame is done, a read cannot): only for deliberate
 * measurements (the trade panel's *measure*, benchmarks), never on the frame path.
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
    this.frames = [];    // frames drawn and not yet complete: { start, sync, query, info }, oldest first
    this.lastMs = null;
    this.lastInfo = null;  // the `info` of the last frame completed
    this.kind = timerExt ? "GPU" : "wall";
    this.lastDone = -Infinity;
  }

  /** True while a frame drawn is not complete or its time not yet known. */
  get pending() { return this.frames.length > 0; }

  /** When (performance.now()) the oldest incomplete frame was drawn; null when none is in flight. */
  get inFlightSince() { return this.frames.length ? this.frames[0].start : null; }

  /** Draw a frame with `draw()` and start timing it; returns at once (see `poll`, which hands `info` back). */
  measure(draw, info = null) {
    const gl = this.gl;
    const start = performance.now();
    let query = null;
    if (this.ext) {
      query = gl.createQuery();
      gl.beginQuery(this.ext.TIME_ELAPSED_EXT, query);
    }
    draw();
    if (query) gl.endQuery(this.ext.TIME_ELAPSED_EXT);
    const sync = gl.fenceSync(gl.SYNC_GPU_COMMANDS_COMPLETE, 0);
    gl.flush();
    this.frames.push({ start, sync, query, info });
  }

  /**
   * Collect the frames completed since the last call (never waits): [{ info, ms }], oldest
   * first (ms null when unknown: a disjoint GPU timer, a lost context). A frame's wall time
   * runs from its draw, or from the previous frame's completion when it was drawn before
   * that, to when its fence is seen signalled.
   */
  poll() {
    const gl = this.gl;
    const completed = [];
    while (this.frames.length) {
      const frame = this.frames[0];
      const status = gl.clientWaitSync(frame.sync, 0, 0);
      if (status === gl.TIMEOUT_EXPIRED) break;
      const failed = status === gl.WAIT_FAILED;  // a lost context: the frame is gone, untimed
      if (!failed && frame.query && !gl.getQueryParameter(frame.query, gl.QUERY_RESULT_AVAILABLE)) break;
      const now = performance.now();
      let ms = null;
      if (frame.query) {
        if (!failed && !gl.getParameter(this.ext.GPU_DISJOINT_EXT)) ms = gl.getQueryParameter(frame.query, gl.QUERY_RESULT) / 1e6;
        gl.deleteQuery(frame.query);
      } else if (!failed) {
        ms = now - Math.max(frame.start, this.lastDone);
      }
      if (ms !== null) this.lastMs = ms;
      this.lastDone = now;
      this.lastInfo = frame.info;
      gl.deleteSync(frame.sync);
      this.frames.shift();
      completed.push({ info: frame.info, ms });
    }
    return completed;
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
