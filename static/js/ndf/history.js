/** Undo/redo of NDF bitmaps by whole snapshots (a 256² bitmap is 384 KiB; 64 levels kept). */

import { cloneNdf } from "./paint.js";

export class History {
  constructor(limit = 64) {
    this.limit = limit;
    this.undoStack = [];
    this.redoStack = [];
  }

  /** Remember `ndf` as it is *before* an edit. */
  push(ndf) {
    this.undoStack.push(cloneNdf(ndf));
    if (this.undoStack.length > this.limit) this.undoStack.shift();
    this.redoStack = [];
  }

  /** The state to show after undoing from `current`, or null when nothing is left. */
  undo(current) {
    if (!this.undoStack.length) return null;
    this.redoStack.push(cloneNdf(current));
    return this.undoStack.pop();
  }

  /** The state to show after redoing from `current`, or null. */
  redo(current) {
    if (!this.redoStack.length) return null;
    this.undoStack.push(cloneNdf(current));
    return this.redoStack.pop();
  }

  get canUndo() { return this.undoStack.length > 0; }
  get canRedo() { return this.redoStack.length > 0; }
}
