/**
 * The orthographic projection of the hemisphere of h onto the NDF image (seed Fig. 1),
 * as in `ndfshade_core.ndf.projection`: row 0 is the top (y = +1), column 0 the left.
 */

/** Disk x of the centre of column j in an image `width` wide. */
export const centreX = (j, width) => (2 * j + 1) / width - 1;

/** Disk y of the centre of row i in an image `height` tall. */
export const centreY = (i, height) => 1 - (2 * i + 1) / height;

/** Column (fractional) whose centre has disk coordinate x. */
export const columnOf = (x, width) => ((x + 1) * width - 1) / 2;

/** Row (fractional) whose centre has disk coordinate y. */
export const rowOf = (y, height) => ((1 - y) * height - 1) / 2;

/** Uint8Array H×W: 1 where the pixel centre lies in the closed unit disk. */
export function diskMask(height, width) {
  const mask = new Uint8Array(height * width);
  for (let i = 0; i < height; i++) {
    const y = centreY(i, height);
    for (let j = 0; j < width; j++) {
      const x = centreX(j, width);
      mask[i * width + j] = x * x + y * y <= 1 ? 1 : 0;
    }
  }
  return mask;
}

