/**
 * The terrain view as a PNG at a multiple of its size on screen. The renderer sizes its canvas from its container
 * when it draws, so the container is enlarged, one frame drawn and captured, and the container restored — all in one
 * task, so the page never paints the enlarged layout. Sizes beyond what the GPU can draw in one piece would need
 * tiled rendering with camera view offsets, which the renderer (src/render) does not offer yet; they are refused.
 */
import type { TerrainView } from '../../render/contract';

export const PNG_SCALES = [1, 2, 3, 4] as const;

/** The largest canvas side the GPU draws in one piece. */
export function maxCanvasSide(canvas: HTMLCanvasElement): number {
  const gl = canvas.getContext('webgl2') as WebGL2RenderingContext | null;
  if (!gl) return 4096;
  const dims = gl.getParameter(gl.MAX_VIEWPORT_DIMS) as Int32Array;
  return Math.min(gl.getParameter(gl.MAX_TEXTURE_SIZE) as number, gl.getParameter(gl.MAX_RENDERBUFFER_SIZE) as number, dims[0], dims[1]);
}

export class PngSizeError extends Error {}

export async function captureView(view: TerrainView, container: HTMLElement, scale: number): Promise<Blob> {
  const canvas = container.querySelector('canvas');
  if (!canvas) throw new PngSizeError('There is no view to save.');
  const w = container.clientWidth, h = container.clientHeight;
  const ratio = canvas.width / Math.max(1, w);
  const max = maxCanvasSide(canvas);
  if (Math.max(w, h) * scale * ratio > max) {
    const fits = Math.max(1, Math.floor(max / (Math.max(w, h) * ratio)));
    throw new PngSizeError(`${scale}× the view (${Math.round(w * scale * ratio)} × ${Math.round(h * scale * ratio)} pixels) is larger than this GPU draws in one piece (${max} pixels a side); choose ${fits}× or make the window smaller.`);
  }
  if (scale === 1) {
    await view.renderNow();
    return toBlob(canvas);
  }
  const saved = container.getAttribute('style');
  let blob: Promise<Blob>;
  try {
    Object.assign(container.style, { position: 'fixed', left: '0', top: '0', width: `${w * scale}px`, height: `${h * scale}px`, flex: 'none' });
    await view.renderNow();
    // toBlob takes its snapshot now, before the restored size is drawn.
    blob = toBlob(canvas);
  } finally {
    if (saved === null) container.removeAttribute('style');
    else container.setAttribute('style', saved);
  }
  await view.renderNow();
  return blob;
}

function toBlob(canvas: HTMLCanvasElement): Promise<Blob> {
  return new Promise((resolve, reject) => canvas.toBlob((b) => (b ? resolve(b) : reject(new PngSizeError('The view could not be saved as a PNG.'))), 'image/png'));
}
