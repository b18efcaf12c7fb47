/** Tiny DOM helpers; text always goes in through textContent, never as HTML. */

/**
 * The element with this id (throws if the page lacks it, so typos fail loudly).
 * @param {string} id
 * @returns {any} an input, select, canvas, … as the page has it (the caller knows which)
 */
export function byId(id) {
  const element = document.getElementById(id);
  if (!element) throw new Error(`page has no #${id}`);
  return element;
}

/** Create an element with attributes/properties and optional text content. */
export function el(tag, props = {}, text = null) {
  const element = document.createElement(tag);
  for (const [key, value] of Object.entries(props)) {
    if (key in element) element[key] = value;
    else element.setAttribute(key, value);
  }
  if (text !== null) element.textContent = text;
  return element;
}

/** Parse "x, y, z" into three finite numbers, or null. */
export function parseVec3(text) {
  const parts = String(text).split(/[\s,]+/).filter(Boolean).map(Number);
  return parts.length === 3 && parts.every(Number.isFinite) ? parts : null;
}

/** Format a number compactly for a readout. */
export const fmt = (x, digits = 4) => (Number.isFinite(x) ? Number(x.toPrecision(digits)).toString() : String(x));

/**
 * The moves a pointermove stands for: its coalesced events (every position since the last
 * move dispatched, when moves arrive faster than frames), or the event itself where the
 * list is empty (an untrusted event) or unsupported.
 */
export function coalescedEvents(event) {
  const list = event.getCoalescedEvents?.() ?? [];
  return list.length ? list : [event];
}
