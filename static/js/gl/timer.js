/**
 * Frame timing: GPU time from EXT_disjoint_timer_query_webgl2 where offered (results
 * arrive a few frames later), else CPU time to gl.finish() (what the trade panel uses too).
 */

export class FrameTimer {
  constructor(gl, timerExt) {
    this.gl = gl;
    this.ext = timerExt;
    this.pending = [];
    this.lastMs = null;
    this.kind = timerExt ? "GPU" : "finish";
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
    gl.finish();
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

/** Median ms of `frames` finish()-timed runs of `draw` after one warm-up run. */
export function timeFrames(gl, draw, frames = 5) {
  draw();
  gl.finish();
  const times = [];
  for (let k = 0; k < frames; k++) {
    const start = performance.now();
    draw();
    gl.finish();
    times.push(performance.now() - start);
  }
  times.sort((a, b) => a - b);
  return times[Math.floor(times.length / 2)];
}
