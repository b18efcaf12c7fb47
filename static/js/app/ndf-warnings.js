/**
 * Warnings about an NDF that normalization would turn into something the artist did not
 * paint: an extreme scale (very little paint, blown up to integrate to 1), or energy that
 * comes mostly from texels too faint to see on the disk (residue of erased or black-painted
 * strokes, which the scale turns into blocky blobs). An empty or mostly-residue NDF is not
 * shared: it has no highlight of its own.
 */

import { centreX, centreY } from "../ndf/projection.js";

/** Scales above this blow faint paint up into visible light (a full dab of radius ≈ 0.013). */
export const EXTREME_SCALE = 2000;
/** Texels whose every channel is at most this (of 65535) display as black on the disk (sRGB ≤ 2/255). */
export const FAINT_TEXEL = 40;
/** More than this share of the disk's luminance in faint texels counts as "mostly residue". */
export const RESIDUE_SHARE = 0.5;

const LUMA = [0.2126, 0.7152, 0.0722];

/** Share of the disk-integrated luminance carried by faint texels (0 for an empty NDF). */
export function residueShare({ width, height, texels }) {
  let faint = 0;
  let total = 0;
  for (let i = 0; i < height; i++) {
    const y = centreY(i, height);
    for (let j = 0; j < width; j++) {
      const x = centreX(j, width);
      if (x * x + y * y > 1) continue;
      const k = (i * width + j) * 3;
      const luma = LUMA[0] * texels[k] + LUMA[1] * texels[k + 1] + LUMA[2] * texels[k + 2];
      total += luma;
      if (Math.max(texels[k], texels[k + 1], texels[k + 2]) <= FAINT_TEXEL) faint += luma;
    }
  }
  return total > 0 ? faint / total : 0;
}

/**
 * { warnings: [text], shareBlock: text | null } for a bitmap, its normalization result
 * ({ scale }) or error, and the normalization mode.
 */
export function ndfWarnings(ndf, normalized, error, mode) {
  if (error) return { warnings: [], shareBlock: `Nothing to share: ${error}.` };
  const warnings = [];
  let shareBlock = null;
  if (mode !== "none") {
    const scale = Math.max(...normalized.scale);
    const residue = residueShare(ndf);
    if (residue > RESIDUE_SHARE) {
      const percent = Math.round(residue * 100);
      warnings.push(`${percent}% of this NDF's light comes from texels too faint to see on the disk (left over from erasing or painting black); normalization multiplies them ×${Math.round(scale)}, so the highlight shows blocky blobs. Clear the disk or paint a visible lobe.`);
      shareBlock = `Not shared: the NDF is practically empty (${percent}% of its light is invisible residue). Paint a visible lobe first.`;
    } else if (scale > EXTREME_SCALE) {
      warnings.push(`Normalization multiplies this NDF ×${Math.round(scale)}: very little is painted, so faint strokes become bright and texels show as blocks. Paint more, or raise the NDF size for a sharp glint.`);
    }
  }
  return { warnings, shareBlock };
}
