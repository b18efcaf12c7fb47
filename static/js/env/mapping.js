/**
 * The equirectangular mapping of ndfshade_core/environment/mapping.py (+Y up):
 * u = 0.5 + atan2(d.x, −d.z) / 2π, v = acos(d.y) / π; texel (i, j) of an H×W map is the
 * direction at u = (j + ½)/W, v = (i + ½)/H, row 0 nearest +Y.
 */

/** The unit direction [x, y, z] at (u, v). */
export function uvToDirection(u, v) {
  const theta = Math.PI * v;
  const phi = 2 * Math.PI * (u - 0.5);
  const s = Math.sin(theta);
  return [s * Math.sin(phi), Math.cos(theta), -s * Math.cos(phi)];
}

/** H·W·3 Float64Array of texel-centre directions, row-major. */
export function texelDirections(height, width) {
  const out = new Float64Array(height * width * 3);
  for (let i = 0; i < height; i++) {
    for (let j = 0; j < width; j++) {
      const d = uvToDirection((j + 0.5) / width, (i + 0.5) / height);
      out.set(d, (i * width + j) * 3);
    }
  }
  return out;
}

/** Per row (H), the exact solid angle of one texel: (2π/W)(cos θ_top − cos θ_bottom). */
export function rowSolidAngles(height, width) {
  const out = new Float64Array(height);
  for (let i = 0; i < height; i++) {
    out[i] = (2 * Math.PI / width) * (Math.cos(Math.PI * i / height) - Math.cos(Math.PI * (i + 1) / height));
  }
  return out;
}
