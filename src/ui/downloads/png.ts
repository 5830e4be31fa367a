/**
 * The terrain view as a PNG of an exact pixel size. Every size is rendered in tiles (TerrainView.renderTile: camera
 * view offsets), at most the GPU's one-piece limit and 4096 pixels a side, stitched into one RGBA buffer and encoded
 * with fast-png (in a worker: png-worker.ts) — a 2D canvas that large may exceed the browser's canvas limit.
 * One code path for all sizes: the screen's size is the picture on screen, and a size that fits in one tile is one
 * render. By default the picture is clean: the terrain without the handles or the overlays.
 */
import type { TerrainView } from '../../render/contract';
import { encodePng, type RgbaImage } from './png-file';

export type { RgbaImage } from './png-file';

/** The "PNG size" presets: multiples of the view on screen. Any other size is typed in the width and height fields. */
export const PNG_SCALES = [1, 2, 3, 4] as const;
/** Tiles no larger than this even where the GPU could draw more: a shorter stall per tile, smaller read-backs. */
const MAX_TILE_SIDE = 4096;
/** The largest side a picture may have: 2.7 m at 300 DPI. */
export const MAX_PNG_SIDE = 32768;
/** At most 2²⁸ pixels (e.g. 16384 × 16384): 1 GiB of RGBA in the page, and as much again while the worker encodes. */
export const MAX_PNG_PIXELS = 2 ** 28;

export interface PngSize { width: number; height: number }

/** The largest canvas side the GPU draws in one piece. */
export function maxCanvasSide(canvas: HTMLCanvasElement): number {
  const gl = canvas.getContext('webgl2') as WebGL2RenderingContext | null;
  if (!gl) return 4096;
  const dims = gl.getParameter(gl.MAX_VIEWPORT_DIMS) as Int32Array;
  return Math.min(gl.getParameter(gl.MAX_TEXTURE_SIZE) as number, gl.getParameter(gl.MAX_RENDERBUFFER_SIZE) as number, dims[0], dims[1]);
}

export class PngSizeError extends Error {}

/** The view's size in device pixels (its CSS size × the device pixel ratio the view renders at), or null without one. */
export function screenPngSize(container: HTMLElement): PngSize | null {
  const canvas = container.querySelector('canvas');
  return canvas && canvas.width >= 1 && canvas.height >= 1 ? { width: canvas.width, height: canvas.height } : null;
}

/** Why a picture of `size` cannot be made, in the user's words, or null when it can. */
export function pngSizeProblem(size: PngSize): string | null {
  const { width, height } = size;
  if (!(Number.isInteger(width) && width >= 1) || !(Number.isInteger(height) && height >= 1)) {
    return 'The PNG\'s width and height are whole numbers of pixels, 1 or more.';
  }
  if (width > MAX_PNG_SIDE || height > MAX_PNG_SIDE) {
    return `A PNG of ${width} × ${height} pixels is larger than Berann makes: at most ${MAX_PNG_SIDE} pixels a side. Choose a smaller size, or a lower DPI for the same print size.`;
  }
  if (width * height > MAX_PNG_PIXELS) {
    return `A PNG of ${width} × ${height} pixels is larger than Berann makes in the browser: at most ${Math.round(MAX_PNG_PIXELS / 1e6)} million pixels (e.g. 16384 × 16384). Choose a smaller size, or a lower DPI for the same print size.`;
  }
  return null;
}

export interface PngOptions {
  /** Tile side in pixels, below the GPU's limit (tests force tiling with it). */
  tileSide?: number;
  /** Draws the handles and the overlays shown, as on screen (default: the terrain alone). */
  includeHandles?: boolean;
  /** Called after each tile and before encoding; fraction 0…1. */
  onProgress?: (fraction: number, label: string) => void;
}

/** The view's pixels at `size`, rendered tile by tile; RGBA rows top first. */
export async function renderView(view: TerrainView, container: HTMLElement, size: PngSize, o: PngOptions = {}): Promise<RgbaImage> {
  const canvas = container.querySelector('canvas');
  if (!canvas || !screenPngSize(container)) throw new PngSizeError('There is no view to save.');
  const problem = pngSizeProblem(size);
  if (problem) throw new PngSizeError(problem);
  const { width, height } = size;
  const side = Math.max(16, Math.min(maxCanvasSide(canvas), MAX_TILE_SIDE, o.tileSide ?? Infinity));
  let data: Uint8ClampedArray;
  try {
    data = new Uint8ClampedArray(width * height * 4);
  } catch {
    throw new PngSizeError(`A PNG of ${width} × ${height} pixels needs more memory than the browser gives; choose a smaller size.`);
  }
  const shows = { handles: o.includeHandles ?? false, overlays: o.includeHandles ?? false };
  const cols = Math.ceil(width / side), rows = Math.ceil(height / side);
  let done = 0;
  for (let ty = 0; ty < rows; ty++) {
    for (let tx = 0; tx < cols; tx++) {
      const tile = { x: tx * side, y: ty * side, width: Math.min(side, width - tx * side), height: Math.min(side, height - ty * side) };
      const px = await view.renderTile({ width, height }, tile, shows);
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
export function encodeHere(img: RgbaImage, dpi: number): Uint8Array {
  return encodePng(img, dpi);
}

/**
 * The view as a PNG that states `dpi`, or null when `encodeImage` gave up (cancelled). `encodeImage` may hand the
 * pixels to a worker (src/ui/downloads/png-worker.ts) and so take ownership of their buffer.
 */
export async function captureView(view: TerrainView, container: HTMLElement, size: PngSize, dpi: number, o: PngOptions = {},
  encodeImage: (img: RgbaImage, dpi: number) => Promise<Uint8Array | null> = async (img, d) => encodeHere(img, d)): Promise<Blob | null> {
  let fraction = 0;
  const img = await renderView(view, container, size, { ...o, onProgress: (f, l) => { fraction = f; o.onProgress?.(f, l); } });
  o.onProgress?.(fraction, 'encoding');
  await new Promise((resolve) => setTimeout(resolve, 0));
  const bytes = await encodeImage(img, dpi);
  return bytes ? new Blob([bytes as Uint8Array<ArrayBuffer>], { type: 'image/png' }) : null;
}
