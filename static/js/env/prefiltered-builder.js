/**
 * Builds what ENV_PREFILTERED reads in a module worker (env/prefiltered-worker.js), so a stroke
 * never waits for it (M takes about 0.8 s in JS on a shared 2-core machine). The newest request
 * wins: a reply to an older one is dropped, so a burst of strokes pays one build at a time.
 */

export class PrefilteredBuilder {
  constructor(workerUrl = new URL("./prefiltered-worker.js", import.meta.url)) {
    this.worker = new Worker(workerUrl, { type: "module" });
    this.latest = 0;
    this.pending = new Map();
    this.worker.onmessage = ({ data: reply }) => {
      const entry = this.pending.get(reply.id);
      this.pending.delete(reply.id);
      if (!entry) return;
      if (reply.id !== this.latest) entry.resolve(null);
      else if (reply.error) entry.reject(new Error(reply.error));
      else entry.resolve({ ...reply.built, ms: reply.ms });
    };
  }

  /**
   * Resolves to { map, table, azimuths, ms } for `request` (the worker's request without its id),
   * or to null when a newer request superseded it.
   */
  build(request) {
    const id = ++this.latest;
    return new Promise((resolve, reject) => {
      this.pending.set(id, { resolve, reject });
      this.worker.postMessage({ ...request, id });
    });
  }

  terminate() {
    this.worker.terminate();
  }
}
