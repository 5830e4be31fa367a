/**
 * The strip panorama download: the view renders a cylindrical strip (src/render/strip.ts) as tall as the terrain view
 * and as wide as its field of view needs for square pixels at the centre; this encodes it as a PNG and saves it.
 */
import type { TerrainView } from '../../render/contract';

const MAX_SIDE = 8192;

/** Strip size for square pixels at the centre: the vertical scale there is (H/2)/tan(vfov/2) pixels per radian. */
export function stripSize(height: number, horizontalFov: number, verticalFov: number): { width: number; height: number } {
  const perRadian = height / 2 / Math.tan((verticalFov * Math.PI) / 360);
  let w = Math.round((horizontalFov * Math.PI / 180) * perRadian), h = Math.round(height);
  if (w > MAX_SIDE) { h = Math.max(1, Math.round((h * MAX_SIDE) / w)); w = MAX_SIDE; }
  return { width: Math.max(1, w), height: Math.max(1, h) };
}

/** Renders, encodes and downloads the strip; returns the file name. */
export function downloadStrip(view: TerrainView, viewportEl: HTMLElement, horizontalFov: number, verticalFov: number): string {
  const size = stripSize(viewportEl.clientHeight * Math.min(window.devicePixelRatio || 1, 2), horizontalFov, verticalFov);
  const rgba = view.renderStrip({ ...size, horizontalFov });
  const canvas = document.createElement('canvas');
  canvas.width = size.width; canvas.height = size.height;
  const ctx = canvas.getContext('2d');
  if (!ctx) throw new Error('this browser gives no 2D canvas to encode the PNG');
  ctx.putImageData(new ImageData(new Uint8ClampedArray(rgba), size.width, size.height), 0, 0);
  const name = `strip-panorama-${Math.round(horizontalFov)}deg.png`;
  canvas.toBlob((blob) => {
    if (!blob) return;
    const a = document.createElement('a');
    a.href = URL.createObjectURL(blob);
    a.download = name;
    document.body.append(a);
    a.click();
    a.remove();
    setTimeout(() => URL.revokeObjectURL(a.href), 10_000);
  }, 'image/png');
  return name;
}
