/**
 * PNG encode/decode without a canvas, so NDF texels round-trip exactly (a 2D canvas
 * premultiplies alpha and is 8-bit only). Decodes every non-interlaced PNG the server's
 * pypng reads: grey/RGB/palette/grey+alpha/RGBA, 1–16 bit, tRNS. zlib comes from the
 * platform's CompressionStream/DecompressionStream ("deflate" = zlib format).
 */

const SIGNATURE = [137, 80, 78, 71, 13, 10, 26, 10];
const CHANNELS = { 0: 1, 2: 3, 3: 1, 4: 2, 6: 4 };

/** A PNG that cannot be read, with a message fit to show the user. */
export class PngError extends Error {}

let crcTable = null;
function crc32(bytes, start, end) {
  if (!crcTable) {
    crcTable = new Uint32Array(256);
    for (let n = 0; n < 256; n++) {
      let c = n;
      for (let k = 0; k < 8; k++) c = c & 1 ? 0xedb88320 ^ (c >>> 1) : c >>> 1;
      crcTable[n] = c >>> 0;
    }
  }
  let c = 0xffffffff;
  for (let i = start; i < end; i++) c = crcTable[(c ^ bytes[i]) & 255] ^ (c >>> 8);
  return (c ^ 0xffffffff) >>> 0;
}

async function pipe(bytes, stream) {
  const response = new Response(new Blob([bytes]).stream().pipeThrough(stream));
  return new Uint8Array(await response.arrayBuffer());
}

/** zlib-compress bytes. */
export const deflate = (bytes) => pipe(bytes, new CompressionStream("deflate"));
/** zlib-decompress bytes. */
export const inflate = (bytes) => pipe(bytes, new DecompressionStream("deflate"));

function chunk(type, data) {
  const out = new Uint8Array(12 + data.length);
  const view = new DataView(out.buffer);
  view.setUint32(0, data.length);
  for (let i = 0; i < 4; i++) out[4 + i] = type.charCodeAt(i);
  out.set(data, 8);
  view.setUint32(8 + data.length, crc32(out, 4, 8 + data.length));
  return out;
}

/**
 * Encode interleaved samples (Uint8Array for 8-bit, Uint16Array for 16-bit) as a PNG with
 * 1 (grey), 3 (RGB) or 4 (RGBA) channels. Filter 0 on every row (exact, simple).
 */
export async function encodePng(width, height, channels, bitDepth, samples) {
  const colourType = { 1: 0, 3: 2, 4: 6 }[channels];
  if (colourType === undefined || (bitDepth !== 8 && bitDepth !== 16)) throw new PngError("encodePng: 1/3/4 channels, 8/16 bit");
  const bytesPerSample = bitDepth / 8;
  const stride = width * channels * bytesPerSample;
  const raw = new Uint8Array((stride + 1) * height);
  for (let i = 0; i < height; i++) {
    let o = i * (stride + 1) + 1;
    for (let k = i * width * channels; k < (i + 1) * width * channels; k++) {
      if (bitDepth === 16) raw[o++] = samples[k] >> 8;
      raw[o++] = samples[k] & 255;
    }
  }
  const header = new Uint8Array(13);
  const hv = new DataView(header.buffer);
  hv.setUint32(0, width);
  hv.setUint32(4, height);
  header.set([bitDepth, colourType, 0, 0, 0], 8);
  const parts = [new Uint8Array(SIGNATURE), chunk("IHDR", header), chunk("IDAT", await deflate(raw)), chunk("IEND", new Uint8Array(0))];
  const out = new Uint8Array(parts.reduce((n, p) => n + p.length, 0));
  let offset = 0;
  for (const part of parts) {
    out.set(part, offset);
    offset += part.length;
  }
  return out;
}

function paeth(a, b, c) {
  const p = a + b - c;
  const pa = Math.abs(p - a);
  const pb = Math.abs(p - b);
  const pc = Math.abs(p - c);
  return pa <= pb && pa <= pc ? a : pb <= pc ? b : c;
}

function unfilter(data, height, stride, bpp) {
  const out = new Uint8Array(height * stride);
  for (let i = 0; i < height; i++) {
    const type = data[i * (stride + 1)];
    const src = i * (stride + 1) + 1;
    const row = i * stride;
    const prev = row - stride;
    for (let k = 0; k < stride; k++) {
      const a = k >= bpp ? out[row + k - bpp] : 0;
      const b = i > 0 ? out[prev + k] : 0;
      const c = k >= bpp && i > 0 ? out[prev + k - bpp] : 0;
      const x = data[src + k];
      let v;
      if (type === 0) v = x;
      else if (type === 1) v = x + a;
      else if (type === 2) v = x + b;
      else if (type === 3) v = x + ((a + b) >> 1);
      else if (type === 4) v = x + paeth(a, b, c);
      else throw new PngError(`PNG row ${i} has an unknown filter type ${type}`);
      out[row + k] = v & 255;
    }
  }
  return out;
}

/**
 * Decode PNG bytes into { width, height, channels (1–4, alpha last), maxValue, samples
 * (Uint16Array, interleaved, 0..maxValue) }. Palette images come out as RGB(A) with
 * maxValue 255; tRNS becomes an alpha channel as pypng's asDirect does.
 */
export async function decodePng(bytes, maxPixels = 4096 * 4096) {
  for (let i = 0; i < 8; i++) if (bytes[i] !== SIGNATURE[i]) throw new PngError("not a PNG file");
  const view = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  let offset = 8;
  let header = null;
  let palette = null;
  let trns = null;
  const idat = [];
  while (offset + 8 <= bytes.length) {
    const len = view.getUint32(offset);
    const type = String.fromCharCode(...bytes.subarray(offset + 4, offset + 8));
    if (offset + 12 + len > bytes.length) throw new PngError(`PNG is truncated (in chunk ${type})`);
    const data = bytes.subarray(offset + 8, offset + 8 + len);
    if (type === "IHDR") {
      header = { width: view.getUint32(offset + 8), height: view.getUint32(offset + 12), bitDepth: data[8], colourType: data[9], interlace: data[12] };
    } else if (type === "PLTE") palette = data;
    else if (type === "tRNS") trns = data;
    else if (type === "IDAT") idat.push(data);
    else if (type === "IEND") break;
    offset += 12 + len;
  }
  if (!header) throw new PngError("PNG has no IHDR chunk");
  const { width, height, bitDepth, colourType, interlace } = header;
  if (!(colourType in CHANNELS)) throw new PngError(`PNG colour type ${colourType} is not valid`);
  if (interlace) throw new PngError("interlaced PNGs are not supported; save it without interlacing");
  if (width < 1 || height < 1) throw new PngError(`PNG is empty (${width}×${height})`);
  if (width * height > maxPixels) throw new PngError(`PNG is ${width}×${height} = ${width * height} pixels, above the limit of ${maxPixels}`);
  if (!idat.length) throw new PngError("PNG has no image data");
  const packed = new Uint8Array(idat.reduce((n, d) => n + d.length, 0));
  let o = 0;
  for (const d of idat) {
    packed.set(d, o);
    o += d.length;
  }
  const channelsIn = CHANNELS[colourType];
  const bitsPerPixel = channelsIn * bitDepth;
  const stride = Math.ceil((width * bitsPerPixel) / 8);
  let raw;
  try {
    raw = await inflate(packed);
  } catch {
    throw new PngError("PNG image data is corrupt or truncated");
  }
  if (raw.length < (stride + 1) * height) throw new PngError("PNG image data is truncated");
  const rows = unfilter(raw, height, stride, Math.max(1, bitsPerPixel >> 3));
  const count = width * height * channelsIn;
  const samples = new Uint16Array(count);
  for (let i = 0; i < height; i++) {
    for (let k = 0; k < width * channelsIn; k++) {
      let v;
      if (bitDepth === 16) v = (rows[i * stride + 2 * k] << 8) | rows[i * stride + 2 * k + 1];
      else if (bitDepth === 8) v = rows[i * stride + k];
      else {
        const bit = k * bitDepth;
        v = (rows[i * stride + (bit >> 3)] >> (8 - bitDepth - (bit & 7))) & ((1 << bitDepth) - 1);
      }
      samples[i * width * channelsIn + k] = v;
    }
  }
  return expand({ width, height, bitDepth, colourType, samples, palette, trns });
}

/** Apply the palette and tRNS, giving direct grey/RGB samples with optional alpha. */
function expand({ width, height, bitDepth, colourType, samples, palette, trns }) {
  const n = width * height;
  if (colourType === 3) {
    if (!palette) throw new PngError("palette PNG has no PLTE chunk");
    const channels = trns ? 4 : 3;
    const out = new Uint16Array(n * channels);
    for (let p = 0; p < n; p++) {
      const index = samples[p];
      if (index * 3 + 2 >= palette.length) throw new PngError(`PNG palette index ${index} is out of range`);
      for (let c = 0; c < 3; c++) out[p * channels + c] = palette[index * 3 + c];
      if (trns) out[p * channels + 3] = index < trns.length ? trns[index] : 255;
    }
    return { width, height, channels, maxValue: 255, samples: out };
  }
  const maxValue = 2 ** bitDepth - 1;
  const channels = CHANNELS[colourType];
  if (!trns || channels === 2 || channels === 4) return { width, height, channels, maxValue, samples };
  const tv = new DataView(trns.buffer, trns.byteOffset, trns.byteLength);
  const key = Array.from({ length: channels }, (_, c) => tv.getUint16(2 * c));
  const out = new Uint16Array(n * (channels + 1));
  for (let p = 0; p < n; p++) {
    let match = true;
    for (let c = 0; c < channels; c++) {
      const v = samples[p * channels + c];
      out[p * (channels + 1) + c] = v;
      if (v !== key[c]) match = false;
    }
    out[p * (channels + 1) + channels] = match ? 0 : maxValue;
  }
  return { width, height, channels: channels + 1, maxValue, samples: out };
}
