/**
 * The editor's material ↔ material JSON (`ndfshade.material/1`, see
 * `ndfshade_core.material`): the NDF travels as a 16-bit RGB PNG data URI of the painted
 * bitmap, the diffuse texture as the PNG or JPEG bytes the user gave ({ bytes, mime }).
 * A file without `tangent` takes the default axis (-1, 0, 0): right on the disk is right on
 * the mesh for the default front view; stored materials always carry their axis.
 */

import { decodePng, encodePng } from "./png.js";
import { rawFromDecoded } from "./ndf/io.js";
import { MAX_VALUE } from "./ndf/paint.js";

export const MATERIAL_FORMAT = "ndfshade.material/1";
const DATA_URI_PREFIX = "data:image/png;base64,";
/** Image types a diffuse texture may have, by the data URI's media type. */
export const DIFFUSE_TYPES = ["image/png", "image/jpeg"];

/** Default material parameters (those of `Material`), without the NDF bitmap. */
export const DEFAULT_PARAMETERS = Object.freeze({
  name: "untitled",
  ka: [0, 0, 0],
  kd: [0.2, 0.2, 0.2],
  ks: [1, 1, 1],
  f0: [0.04, 0.04, 0.04],
  shadowing: true,
  fresnel: true,
  specularConvention: "seed",
  normalize: "luminance",
  isotropy: "auto",
  tangentSource: "axis",
  tangentAxis: [-1, 0, 0],
});

/** Base64 of bytes (browser and node). */
export function toBase64(bytes) {
  let s = "";
  for (let i = 0; i < bytes.length; i += 0x8000) s += String.fromCharCode(...bytes.subarray(i, i + 0x8000));
  return btoa(s);
}

/** Bytes of base64 text. */
export function fromBase64(text) {
  const s = atob(text);
  const out = new Uint8Array(s.length);
  for (let i = 0; i < s.length; i++) out[i] = s.charCodeAt(i);
  return out;
}

/** PNG bytes → data URI. */
export const pngDataUri = (bytes) => DATA_URI_PREFIX + toBase64(bytes);

/** Data URI → PNG bytes, with a readable error for anything else. */
export function dataUriBytes(uri, field) {
  if (typeof uri !== "string" || !uri.startsWith(DATA_URI_PREFIX)) throw new Error(`${field}: expected a data:image/png;base64 URI`);
  return fromBase64(uri.slice(DATA_URI_PREFIX.length));
}

/** The media type of image bytes from their signature (PNG or JPEG), or null. */
export function imageType(bytes) {
  if (bytes.length >= 8 && bytes[0] === 0x89 && bytes[1] === 0x50 && bytes[2] === 0x4e && bytes[3] === 0x47) return "image/png";
  if (bytes.length >= 3 && bytes[0] === 0xff && bytes[1] === 0xd8 && bytes[2] === 0xff) return "image/jpeg";
  return null;
}

/** A diffuse texture's data URI ({ bytes, mime }). */
const diffuseDataUri = ({ bytes, mime }) => `data:${mime};base64,${toBase64(bytes)}`;

/** A diffuse texture data URI (PNG or JPEG) → { bytes, mime }. */
export function diffuseFromDataUri(uri) {
  const match = typeof uri === "string" ? /^data:(image\/(?:png|jpeg));base64,/.exec(uri) : null;
  if (!match) throw new Error("diffuse_texture: expected a data:image/png;base64 or data:image/jpeg;base64 URI");
  return { bytes: fromBase64(uri.slice(match[0].length)), mime: match[1] };
}

/** The NDF bitmap as a 16-bit RGB PNG. */
export const encodeNdfPng = (ndf) => encodePng(ndf.width, ndf.height, 3, 16, ndf.texels);

/** PNG bytes → 16-bit NDF bitmap (alpha multiplied in, as the server decodes it). */
export async function decodeNdfBitmap(bytes, encoding = "linear") {
  const decoded = await decodePng(bytes);
  const raw = rawFromDecoded(decoded, encoding);
  const texels = new Uint16Array(raw.length);
  for (let k = 0; k < raw.length; k++) texels[k] = Math.round(raw[k] * MAX_VALUE);
  return { width: decoded.width, height: decoded.height, texels };
}

/** Material JSON for `params` (DEFAULT_PARAMETERS' keys), the bitmap and an optional diffuse image { bytes, mime }. */
export async function materialToJson(params, ndf, diffuse = null) {
  return {
    format: MATERIAL_FORMAT,
    name: params.name,
    ka: [...params.ka], kd: [...params.kd], ks: [...params.ks], f0: [...params.f0],
    shadowing: params.shadowing,
    fresnel: params.fresnel,
    // omitted at its default, as the core's Material.to_json does (content ids stay put)
    ...(params.specularConvention && params.specularConvention !== "seed" ? { specular_convention: params.specularConvention } : {}),
    ndf: {
      image: pngDataUri(await encodeNdfPng(ndf)), normalize: params.normalize, encoding: "linear",
      // omitted at its default, as the core's Material.to_json does (content ids stay put)
      ...(params.isotropy && params.isotropy !== "auto" ? { isotropy: params.isotropy } : {}),
    },
    diffuse_texture: diffuse ? diffuseDataUri(diffuse) : null,
    tangent: { source: params.tangentSource, axis: [...params.tangentAxis] },
  };
}

/** Material JSON → { params, ndf, diffuse } for the editor. */
export async function materialFromJson(json) {
  if (!json || json.format !== MATERIAL_FORMAT) throw new Error(`format: expected ${MATERIAL_FORMAT}`);
  const ndfSpec = json.ndf || {};
  const d = DEFAULT_PARAMETERS;
  const params = {
    name: typeof json.name === "string" ? json.name : d.name,
    ka: json.ka ?? [...d.ka], kd: json.kd ?? [...d.kd], ks: json.ks ?? [...d.ks], f0: json.f0 ?? [...d.f0],
    shadowing: json.shadowing ?? d.shadowing,
    fresnel: json.fresnel ?? d.fresnel,
    specularConvention: json.specular_convention ?? d.specularConvention,
    normalize: ndfSpec.normalize ?? d.normalize,
    isotropy: ndfSpec.isotropy ?? d.isotropy,
    tangentSource: json.tangent?.source ?? d.tangentSource,
    tangentAxis: json.tangent?.axis ?? [...d.tangentAxis],
  };
  const ndf = await decodeNdfBitmap(dataUriBytes(ndfSpec.image, "ndf.image"), ndfSpec.encoding ?? "linear");
  const diffuse = json.diffuse_texture ? diffuseFromDataUri(json.diffuse_texture) : null;
  return { params, ndf, diffuse };
}

/** Linear RGB texels of a diffuse image ({ bytes, mime }): PNGs exactly (png.js), JPEGs through the browser's decoder. */
export async function decodeDiffuseImage({ bytes, mime }) {
  if (mime === "image/png") {
    const decoded = await decodePng(bytes);
    return { width: decoded.width, height: decoded.height, texels: rawFromDecoded(decoded, "srgb") };
  }
  const bitmap = await createImageBitmap(new Blob([bytes], { type: mime }), { colorSpaceConversion: "none", premultiplyAlpha: "none" });
  const canvas = new OffscreenCanvas(bitmap.width, bitmap.height);
  const context = canvas.getContext("2d");
  context.drawImage(bitmap, 0, 0);
  const { data } = context.getImageData(0, 0, bitmap.width, bitmap.height);
  bitmap.close();
  return { width: canvas.width, height: canvas.height, texels: rawFromDecoded({ width: canvas.width, height: canvas.height, channels: 4, maxValue: 255, samples: data }, "srgb") };
}
