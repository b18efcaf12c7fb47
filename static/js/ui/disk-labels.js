/**
 * Where the paint disk's labels go: each label takes the first of its candidate places whose box
 * is inside the canvas and overlaps no label or marker placed before it, so no two labels cover
 * each other at any disk size. Pure: text is measured through the function it is given.
 */

/** Whether two boxes { left, top, right, bottom } overlap (touching edges do not). */
export const intersects = (a, b) => a.left < b.right && b.left < a.right && a.top < b.bottom && b.top < a.bottom;

export class LabelLayout {
  /**
   * `measure(text, px)` gives { width, ascent, descent } of `text` at font size `px` (canvas
   * pixels); `bounds` is the canvas box; `pad` the halo around every label.
   */
  constructor(measure, bounds, pad) {
    this.measure = measure;
    this.bounds = bounds;
    this.pad = pad;
    this.taken = [];
    /** @type {{ text: string, px: number, x: number, y: number, align: string, box: object, colour?: string }[]} */
    this.labels = [];
  }

  /** Keep `box` free of labels (a light's marker). */
  block(box) {
    this.taken.push(box);
  }

  /**
   * The label's box and baseline when its corner sits at (x, y): `h` "left" puts the text right of
   * x, "right" left of it; `v` "above" puts the text above y, "below" under it.
   */
  fit(text, px, { x, y, h, v }) {
    const { width, ascent, descent } = this.measure(text, px);
    const baseline = v === "above" ? y - descent - this.pad : y + ascent + this.pad;
    const left = h === "left" ? x : x - width;
    const box = { left: left - this.pad, right: left + width + this.pad, top: baseline - ascent - this.pad, bottom: baseline + descent + this.pad };
    return { text, px, x, y: baseline, align: h, box };
  }

  /**
   * Place `text` (drawn in `colour`) at the first free candidate and return it; when none is free,
   * the first candidate inside the canvas if `required` (the label must show), else nothing (the
   * label is left out).
   */
  place(text, px, candidates, { required = false, colour = "" } = {}) {
    const fits = candidates.map((candidate) => this.fit(text, px, candidate)).filter(({ box }) => this.inside(box));
    const free = fits.find(({ box }) => !this.taken.some((other) => intersects(box, other)));
    const chosen = free ?? (required ? fits[0] : undefined);
    if (!chosen) return null;
    this.taken.push(chosen.box);
    this.labels.push({ ...chosen, colour });
    return chosen;
  }

  inside(box) {
    const b = this.bounds;
    return box.left >= b.left && box.top >= b.top && box.right <= b.right && box.bottom <= b.bottom;
  }
}
