/**
 * Whether the user is dragging: a pointer held down anywhere on the page (a stroke, an
 * orbit, a slider, a light gizmo), or a wheel turned within WHEEL_SETTLE_MS. `onSettle` is
 * called when that ends, so the editor draws the full-resolution frame (app/editor.js).
 */

export const WHEEL_SETTLE_MS = 250;

export class DragWatch {
  constructor(target, onSettle) {
    this.pointers = new Set();
    this.wheelTimer = null;
    this.onSettle = onSettle;
    const options = { capture: true, passive: true };
    target.addEventListener("pointerdown", (event) => this.pointers.add(event.pointerId), options);
    target.addEventListener("pointerup", (event) => this.release(event.pointerId), options);
    target.addEventListener("pointercancel", (event) => this.release(event.pointerId), options);
    // a button released where the page could not see it (outside the window) ends the drag at the next move
    target.addEventListener("pointermove", (event) => { if (event.buttons === 0) this.release(event.pointerId); }, options);
    target.addEventListener("blur", () => [...this.pointers].forEach((id) => this.release(id)), options);
    target.addEventListener("wheel", () => {
      clearTimeout(this.wheelTimer);
      this.wheelTimer = setTimeout(() => {
        this.wheelTimer = null;
        if (!this.active) this.onSettle();
      }, WHEEL_SETTLE_MS);
    }, options);
  }

  /** True while a pointer is held down or the wheel was just turned. */
  get active() { return this.pointers.size > 0 || this.wheelTimer !== null; }

  release(pointerId) {
    if (this.pointers.delete(pointerId) && !this.active) this.onSettle();
  }
}
