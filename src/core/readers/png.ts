/**
 * Elevation tiles encoded as RGB PNGs on the XYZ (Web Mercator, EPSG:3857) tile grid:
 *   Terrarium:          elevation = R·256 + G + B/256 − 32768
 *   Mapbox Terrain-RGB: elevation = −10000 + (R·65536 + G·256 + B)·0.1
 * Decoded with fast-png (pure JS, Node and browser). Fully transparent pixels are nodata.
 */
import { convertIndexedToRgb, decode } from 'fast-png';
import { type Dem, DemError, MAX_CELLS } from '../dem';
import { asDemError, checkDimensions, decimateDem, requireValid } from './common';

export type PngEncoding = 'terrarium' | 'terrainrgb';

export interface PngReadOptions {
  name: string;
  tile?: { z: number; x: number; y: number };
  encoding?: PngEncoding;
  maxCells?: number;
}

/** Half the width of the Web Mercator world in metres. */
const HALF_WORLD = 20037508.342789244;

export function isPngSignature(b: Uint8Array): boolean {
  return b.length >= 8 && b[0] === 0x89 && b[1] === 0x50 && b[2] === 0x4e && b[3] === 0x47 && b[4] === 0x0d && b[5] === 0x0a && b[6] === 0x1a && b[7] === 0x0a;
}

export function encodingFromName(name: string): PngEncoding | null {
  const n = name.toLowerCase();
  if (n.includes('terrarium')) return 'terrarium';
  if (n.includes('terrainrgb') || n.includes('terrain-rgb') || n.includes('terrain_rgb') || n.includes('mapbox')) return 'terrainrgb';
  return null;
}

/** z/x/y from a name ending in _z_x_y.png (also -z-x-y or /z/x/y.png). */
export function tileFromName(name: string): { z: number; x: number; y: number } | null {
  const m = /(\d{1,2})[_\-/\\](\d{1,9})[_\-/\\](\d{1,9})(?:@2x)?\.png$/i.exec(name);
  return m ? { z: Number(m[1]), x: Number(m[2]), y: Number(m[3]) } : null;
}

export function readPngTile(bytes: Uint8Array, opts: PngReadOptions): Dem {
  const { name } = opts;
  const encoding = opts.encoding ?? encodingFromName(name);
  if (encoding === null) {
    throw new DemError(
      `${name} is a PNG, but Berann cannot tell whether it is a Terrarium or a Mapbox Terrain-RGB elevation tile; ` +
        `choose the encoding, or put "terrarium" or "terrainrgb" in the file name.`,
    );
  }
  const tile = opts.tile ?? tileFromName(name);
  if (tile === null) {
    throw new DemError(`${name} is an elevation tile without a position; give its z/x/y, or name it like tile_12_2154_1465.png.`);
  }
  const { z, x, y } = tile;
  const ok = Number.isInteger(z) && z >= 0 && z <= 30 && Number.isInteger(x) && Number.isInteger(y) && x >= 0 && y >= 0 && x < 2 ** z && y < 2 ** z;
  if (!ok) throw new DemError(`${name}: tile ${z}/${x}/${y} does not exist on the XYZ tile grid.`);

  const width = bytes.length >= 24 ? new DataView(bytes.buffer, bytes.byteOffset).getUint32(16) : 0;
  const height = bytes.length >= 24 ? new DataView(bytes.buffer, bytes.byteOffset).getUint32(20) : 0;
  checkDimensions(name, width, height);
  if (width * height > 64 * 1024 * 1024) {
    throw new DemError(`${name} declares ${width} × ${height} pixels, far more than an elevation tile has.`);
  }

  let png;
  try {
    png = decode(bytes);
  } catch (e) {
    throw asDemError(name, e);
  }
  let data = png.data;
  let channels = png.channels;
  if (png.palette) {
    data = convertIndexedToRgb(png);
    channels = png.transparency ? 4 : 3;
  }
  if (png.depth !== 8 && !png.palette) {
    throw new DemError(`${name} has ${png.depth}-bit channels; Terrarium and Terrain-RGB tiles have 8-bit RGB.`);
  }
  if (channels < 3) {
    throw new DemError(`${name} is a greyscale PNG; Berann reads only Terrarium or Terrain-RGB encoded (RGB) elevation tiles.`);
  }
  const n = png.width * png.height;
  if (data.length < n * channels) throw new DemError(`${name} is truncated or corrupt: it decodes to fewer pixels than it declares.`);
  const elevations = new Float32Array(n);
  const hasAlpha = channels === 4;
  if (encoding === 'terrarium') {
    for (let i = 0, p = 0; i < n; i++, p += channels) {
      elevations[i] = hasAlpha && data[p + 3] === 0 ? NaN : data[p] * 256 + data[p + 1] + data[p + 2] / 256 - 32768;
    }
  } else {
    for (let i = 0, p = 0; i < n; i++, p += channels) {
      elevations[i] = hasAlpha && data[p + 3] === 0 ? NaN : -10000 + (data[p] * 65536 + data[p + 1] * 256 + data[p + 2]) * 0.1;
    }
  }
  const tileSize = (2 * HALF_WORLD) / 2 ** z;
  const dem: Dem = {
    name,
    width: png.width,
    height: png.height,
    elevations,
    georef: {
      transform: [-HALF_WORLD + x * tileSize, tileSize / png.width, 0, HALF_WORLD - y * tileSize, 0, -tileSize / png.height],
      epsg: 3857,
      wkt: null,
      geographic: false,
      unit: 'metre',
      rasterType: 'PixelIsArea',
    },
    nodata: null,
    dtype: `${encoding}-png`,
    notices: [],
  };
  return decimateDem(requireValid(dem), opts.maxCells ?? MAX_CELLS);
}
