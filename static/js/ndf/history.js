/**
 * Undo/redo by whole snapshots of the edited state (the editor stores material, scene,
 * render options and the NDF bitmap; a 256² bitmap is 384 KiB, 40 levels kept). Snapshots
 * are stored as given, so the caller hands in copies it will not mutate. Consecutive edits
 * with the same non-null key (one slider being dragged, a name being typed) are one step while
 * each follows the last within MERGE_WINDOW_MS; a pause, or an edit of another control, starts a
 * new one. The stacks are plain data, so a draft can store them and undo survives a reload.
 */

/** How long (ms) after an edit a further edit of the same control still joins its undo step. */
export const MERGE_WINDOW_MS = 1000;

export class History {
  constructor(limit = 40, stored = null) {
    this.limit = limit;
    this.undoStack = stored ? [...stored.undo].slice(-limit) : [];
    this.redoStack = stored ? [...stored.redo].slice(-limit) : [];
    this.lastKey = null;
    this.lastTime = -Infinity;
  }

  /**
   * Remember `state` as it is *before* an edit; `key` names the control, and an edit of the same
   * control within MERGE_WINDOW_MS of the previous one (`now`, ms) joins its step.
   */
  record(state, key = null, now = Date.now()) {
    const merge = key !== null && key === this.lastKey && now - this.lastTime <= MERGE_WINDOW_MS && this.undoStack.length > 0;
    this.lastKey = key;
    this.lastTime = now;
    this.redoStack = [];
    if (merge) return;
    this.undoStack.push(state);
    if (this.undoStack.length > this.limit) this.undoStack.shift();
  }

  /** The state to show after undoing from `current`, or null when nothing is left. */
  undo(current) {
    this.lastKey = null;
    if (!this.undoStack.length) return null;
    this.redoStack.push(current);
    return this.undoStack.pop();
  }

  /** The state to show after redoing from `current`, or null. */
  redo(current) {
    this.lastKey = null;
    if (!this.redoStack.length) return null;
    this.undoStack.push(current);
    return this.redoStack.pop();
  }

  /** Take back the last recorded edit without a redo step (a gesture that was not an edit). */
  drop() {
    this.lastKey = null;
    return this.undoStack.pop() ?? null;
  }

  get canUndo() { return this.undoStack.length > 0; }
  get canRedo() { return this.redoStack.length > 0; }

  /** The stacks as storable data (structured-clonable). */
  stored() { return { undo: this.undoStack, redo: this.redoStack }; }
}
