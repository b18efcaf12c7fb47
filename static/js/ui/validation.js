/**
 * Field checks that say what is wrong next to the field: an invalid value is marked
 * (aria-invalid, red outline) and explained in a message beside it, and never applied.
 */

/** Check number text against a range; { value } or { error } in words. */
export function checkNumber(text, { min = -Infinity, max = Infinity, integer = false, optional = false } = {}) {
  const trimmed = String(text ?? "").trim();
  if (trimmed === "") return optional ? { value: null } : { error: "enter a number" };
  const value = Number(trimmed);
  const range = `from ${min} to ${max}`;
  if (!Number.isFinite(value)) return { error: `"${trimmed}" is not a number; enter one ${range}` };
  if (integer && !Number.isInteger(value)) return { error: `must be a whole number ${range} (it is ${value})` };
  if (value < min || value > max) return { error: `must be ${range} (it is ${value})` };
  return { value };
}

/** Check "x, y, z" text: { value: [x, y, z] } or { error }. */
export function checkVec3(text, { nonZero = false, min = -1e6, max = 1e6 } = {}) {
  const parts = String(text ?? "").split(/[\s,]+/).filter(Boolean);
  if (parts.length !== 3) return { error: `give three numbers separated by commas, e.g. -1, 0, 0 (got ${parts.length})` };
  const value = parts.map(Number);
  if (!value.every(Number.isFinite)) return { error: "each of the three values must be a number" };
  if (value.some((v) => v < min || v > max)) return { error: `each value must be from ${min} to ${max}` };
  if (nonZero && value.every((v) => v === 0)) return { error: "must not be 0, 0, 0 (it gives no direction)" };
  return { value };
}

/** Show `message` beside `field` (after `anchor`, default the field's label) or clear it (null). */
export function markField(field, message, anchor = null) {
  const id = `${field.id || field.dataset.fieldId || (field.dataset.fieldId = `field-${Math.random().toString(36).slice(2)}`)}-error`;
  let note = document.getElementById(id);
  if (message == null) {
    field.removeAttribute("aria-invalid");
    note?.remove();
    return;
  }
  field.setAttribute("aria-invalid", "true");
  if (!note) {
    note = document.createElement("span");
    note.id = id;
    note.className = "field-error";
    note.setAttribute("role", "alert");
    (anchor ?? field.closest("label") ?? field).insertAdjacentElement("afterend", note);
    field.setAttribute("aria-describedby", id);
  }
  note.textContent = message;
}

/**
 * Validate `field` on every input and change: invalid values are marked and explained;
 * valid ones go to onValid(value) on `change` (and on `input` when `live`).
 */
export function bindChecked(field, check, onValid, { live = false, anchor = null } = {}) {
  const run = (apply) => {
    const result = check(field.value);
    markField(field, result.error ?? null, anchor);
    if (!result.error && apply) onValid(result.value);
    return !result.error;
  };
  field.addEventListener("input", () => run(live));
  field.addEventListener("change", () => run(true));
  return () => run(false);
}
