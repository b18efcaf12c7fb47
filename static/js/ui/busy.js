/**
 * The busy indicator over the lit view: shown while a frame has been in flight, or a server
 * request open, for longer than BUSY_AFTER_MS, and saying which ("drawing…", "server…").
 * It keeps its place when hidden (visibility, not display), so nothing moves as it comes
 * and goes.
 */

export const BUSY_AFTER_MS = 300;

export class BusyIndicator {
  /** @param element the indicator (its text is set here) */
  constructor(element) {
    this.element = element;
    this.frameSince = null;   // performance.now() when the oldest incomplete frame was drawn
    this.jobs = new Map();    // id → { path, start }
    this.nextId = 0;
    this.recheck = null;
  }

  /** A server request to `path` starts; returns the function that ends it (api.js `trackRequests`). */
  begin(path) {
    const id = ++this.nextId;
    this.jobs.set(id, { path, start: performance.now() });
    this.update();
    return () => {
      this.jobs.delete(id);
      this.update();
    };
  }

  /** The oldest incomplete frame was drawn at `since` (performance.now()), or null: none is in flight. */
  frame(since) {
    if (since === this.frameSince) return;
    this.frameSince = since;
    this.update();
  }

  /** Show what has been busy for BUSY_AFTER_MS or longer; look again when the next thing would reach it. */
  update() {
    const now = performance.now();
    let wait = Infinity;
    const late = (start) => {
      const age = now - start;
      if (age < BUSY_AFTER_MS) wait = Math.min(wait, BUSY_AFTER_MS - age);
      return age >= BUSY_AFTER_MS;
    };
    const reasons = [];
    if (this.frameSince !== null && late(this.frameSince)) reasons.push("drawing…");
    const slowJobs = [...this.jobs.values()].filter((job) => late(job.start));
    if (slowJobs.length) reasons.push("server…");
    const text = reasons.join(" ") || "idle";
    if (this.element.textContent !== text) this.element.textContent = text;
    this.element.title = slowJobs.length ? `waiting for ${slowJobs.map((job) => job.path.split("?")[0]).join(", ")}` : "";
    this.element.classList.toggle("on", reasons.length > 0);
    clearTimeout(this.recheck);
    this.recheck = Number.isFinite(wait) ? setTimeout(() => this.update(), wait + 1) : null;
  }
}
