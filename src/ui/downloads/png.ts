/**
 * The terrain view as a PNG at a multiple of its size on screen, up to 4×. Every size is rendered in tiles
 * (TerrainView.renderTile: camera view offsets), at most the GPU's one-piece limit and 4096 pixels a side, stitched
 * into one RGBA buffer and encoded with fast-png (in a worker: png-worker.ts) — a 2D canvas that large may exceed the
 * browser's canvas limit.
 * One code path for all sizes: 1× is the picture on screen, and a size that fits in one tile is one render.
 */
import { encode } from 'fast-png';
import type { TerrainView } from '../../render/contract';

export const PNG_SCALES = [1, 2, 3, 4] as const;
/** The bound: 4× the screen (16× its pixels). */
export const MAX_PNG_SCALE = 4;
/** Tiles no larger than this even where the GPU could draw more: a shorter stall per tile, smaller read-backs. */
const MAX_TILE_SIDE = 4096;

/** The largest canvas side the GPU draws in one piece. */
export function maxCanvasSide(canvas: HTMLCanvasElement): number {
  const gl = canvas.getContext('webgl2') as WebGL2RenderingContext | null;
  if (!gl) return 4096;
  const dims = gl.getParameter(gl.MAX_VIEWPORT_DIMS) as Int32Array;
  return Math.min(gl.getParameter(gl.MAX_TEXTURE_SIZE) as number, gl.getParameter(gl.MAX_RENDERBUFFER_SIZE) as number, dims[0], dims[1]);
}

export class PngSizeError extends Error {}

export interface PngOptions {
  /** Tile side in pixels, below the GPU's limit (tests force tiling with it). */
  tileSide?: number;
  /** Called after each tile and before encoding; fraction 0…1. */
  onProgress?: (fraction: number, label: string) => void;
}

export interface RgbaImage { width: number; height: number; data: Uint8ClampedArray }

/** The view's pixels at `scale` × the canvas on screen, rendered tile by tile; RGBA rows top first. */
export async function renderView(view: TerrainView, container: HTMLElement, scale: number, o: PngOptions = {}): Promise<RgbaImage> {
  const canvas = container.querySelector('canvas');
  if (!canvas || canvas.width < 1 || canvas.height < 1) throw new PngSizeError('There is no view to save.');
  if (!(scale >= 1 && scale <= MAX_PNG_SCALE && Number.isInteger(scale))) {
    throw new PngSizeError(`A PNG of ${scale}× the view is not possible; choose 1× to ${MAX_PNG_SCALE}× the screen.`);
  }
  const width = canvas.width * scale, height = canvas.height * scale;
  const side = Math.max(16, Math.min(maxCanvasSide(canvas), MAX_TILE_SIDE, o.tileSide ?? Infinity));
  let data: Uint8ClampedArray;
  try {
    data = new Uint8ClampedArray(width * height * 4);
  } catch {
    throw new PngSizeError(`${scale}× the view (${width} × ${height} pixels) needs more memory than the browser gives; choose a smaller size or make the window smaller.`);
  }
  const cols = Math.ceil(width / side), rows = Math.ceil(height / side);
  let done = 0;
  for (let ty = 0; ty < rows; ty++) {
    for (let tx = 0; tx < cols; tx++) {
      const tile = { x: tx * side, y: ty * side, width: Math.min(side, width - tx * side), height: Math.min(side, height - ty * side) };
      const px = await view.renderTile({ width, height }, tile);
      for (let r = 0; r < tile.height; r++) {
        data.set(px.subarray(r * tile.width * 4, (r + 1) * tile.width * 4), ((tile.y + r) * width + tile.x) * 4);
      }
      done++;
      o.onProgress?.(done / (cols * rows + 1), `tile ${done} of ${cols * rows}`);
      // Let the page paint the progress bar (and the view, which each tile redraws) between tiles.
      if (done < cols * rows) await new Promise((resolve) => setTimeout(resolve, 0));
    }
  }
  return { width, height, data };
}

/** Encodes an image on this thread (the fallback where no worker is given). */
export function encodeHere(img: RgbaImage): Uint8Array {
  return encode({ width: img.width, height: img.height, data: img.data, depth: 8, channels: 4 });
}

/**
 * The view as a PNG, or null when `encodeImage` gave up (cancelled). `encodeImage` may hand the pixels to a worker
 * (src/ui/downloads/png-worker.ts) and so take ownership of their buffer.
 */
export async function captureView(view: TerrainView, container: HTMLElement, scale: number, o: PngOptions = {},
  encodeImage: (img: RgbaImage) => Promise<Uint8Array | null> = async (img) => encodeHere(img)): Promise<Blob | null> {
  let fraction = 0;
  const img = await renderView(view, container, scale, { ...o, onProgress: (f, l) => { fraction = f; o.onProgress?.(f, l); } });
  o.onProgress?.(fraction, 'encoding');
  await new Promise((resolve) => setTimeout(resolve, 0));
  const bytes = await encodeImage(img);
  return bytes ? new Blob([bytes as Uint8Array<ArrayBuffer>], { type: 'image/png' }) : null;
}
