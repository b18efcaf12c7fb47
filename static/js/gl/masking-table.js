/**
 * The G1 table of `"shadowing": "ndf"` (POST /api/masking; ndfshade_core/ndf/masking.py) as the
 * shaders read it: by θ alone (91 values, the `u_g1` uniform array) or, for an anisotropic NDF, 91
 * rows by azimuth (the R32F `u_g1_table` texture, static/shaders/model.glsl `ndfMaskingByAzimuth`).
 */

/** The table of an /api/masking answer: its rows by azimuth where it has them, else its values by θ. */
export const maskingTableOf = (answer) => answer.g1_by_azimuth ?? answer.g1;

/** Whether a table is by azimuth (rows of values) rather than by θ alone. */
export const isByAzimuth = (table) => Array.isArray(table?.[0]);

/** G1 by θ alone: the table, or the mean of each row of a table by azimuth (what /api/masking calls g1). */
export const maskingByTheta = (table) => (isByAzimuth(table) ? table.map((row) => row.reduce((a, b) => a + b, 0) / row.length) : table);

/** The texels of a table by azimuth: row i is θ = i°, column j φ = 360° j / width (R32F, row 0 first). */
export const maskingTexels = (rows) => ({ width: rows[0].length, height: rows.length, data: new Float32Array(rows.flat()) });
