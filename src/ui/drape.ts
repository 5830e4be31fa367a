/**
 * Draping an image over the terrain: a PNG or JPEG taken to cover the DEM's extent, or an RGB GeoTIFF, decoded in the
 * page with geotiff.js, whose extent must match the DEM's.
 */
import { fromArrayBuffer } from 'geotiff';
import { DemError, type Dem } from '../core/dem';
import { track, type Drape, type Store } from './store';

/** Extents may differ by this fraction of the DEM's width or height (rounding of corner coordinates). */
const EXTENT_TOLERANCE = 0.01;

function demBounds(dem: Dem): [number, number, number, number] {
  const t = dem.georef.transform;
  const xs = [t[0], t[0] + dem.width * t[1], t[0] + dem.height * t[2], t[0] + dem.width * t[1] + dem.height * t[2]];
  const ys = [t[3], t[3] + dem.width * t[4], t[3] + dem.height * t[5], t[3] + dem.width * t[4] + dem.height * t[5]];
  return [Math.min(...xs), Math.min(...ys), Math.max(...xs), Math.max(...ys)];
}

async function decodeGeoTiff(file: File, dem: Dem): Promise<Drape> {
  let tiff;
  try {
    tiff = await fromArrayBuffer(await file.arrayBuffer());
  } catch {
    throw new DemError(`${file.name} is not a readable GeoTIFF image.`);
  }
  const image = await tiff.getImage();
  let bbox: number[] | null = null;
  try { bbox = image.getBoundingBox(); } catch { bbox = null; }
  if (bbox) {
    const [x0, y0, x1, y1] = demBounds(dem);
    const tx = (x1 - x0) * EXTENT_TOLERANCE, ty = (y1 - y0) * EXTENT_TOLERANCE;
    if (Math.abs(bbox[0] - x0) > tx || Math.abs(bbox[2] - x1) > tx || Math.abs(bbox[1] - y0) > ty || Math.abs(bbox[3] - y1) > ty) {
      throw new DemError(`${file.name} covers a different extent than ${dem.name}; drape an image with the DEM's extent.`);
    }
  }
  let rgb;
  try {
    rgb = await image.readRGB({ interleave: true });
  } catch {
    throw new DemError(`${file.name} is not an RGB image that can be draped.`);
  }
  const w = image.getWidth(), h = image.getHeight();
  const canvas = document.createElement('canvas');
  canvas.width = w; canvas.height = h;
  const ctx = canvas.getContext('2d')!;
  const data = ctx.createImageData(w, h);
  const src = rgb as unknown as ArrayLike<number>;
  for (let i = 0, j = 0; i < w * h; i++, j += 3) {
    data.data[i * 4] = src[j]; data.data[i * 4 + 1] = src[j + 1]; data.data[i * 4 + 2] = src[j + 2]; data.data[i * 4 + 3] = 255;
  }
  ctx.putImageData(data, 0, 0);
  return { name: file.name, image: canvas };
}

export async function drapeFile(store: Store, file: File): Promise<void> {
  const dem = store.getState().dem;
  if (!dem) return;
  await track(store, async () => {
    store.dispatch({ type: 'progress', progress: { label: `Reading ${file.name}`, fraction: null } });
    try {
      let drape: Drape;
      if (/\.tiff?$/i.test(file.name)) {
        drape = await decodeGeoTiff(file, dem);
      } else {
        const bytes = new Uint8Array(await file.arrayBuffer());
        const mimeType = bytes[0] === 0x89 && bytes[1] === 0x50 ? 'image/png' : bytes[0] === 0xff && bytes[1] === 0xd8 ? 'image/jpeg' : null;
        if (!mimeType) throw new DemError(`${file.name} is neither a PNG nor a JPEG image.`);
        let image: ImageBitmap;
        try {
          image = await createImageBitmap(new Blob([bytes], { type: mimeType }));
        } catch {
          throw new DemError(`${file.name} could not be decoded as an image.`);
        }
        drape = { name: file.name, image, encoded: { bytes, mimeType } };
      }
      store.dispatch({ type: 'setDrape', drape });
      store.dispatch({ type: 'error', message: null });
      store.dispatch({ type: 'status', text: `Draped ${file.name} (${drape.image.width} × ${drape.image.height} pixels).` });
    } catch (e) {
      store.dispatch({ type: 'error', message: e instanceof DemError ? e.message : `${file.name} could not be draped: ${(e as Error).message}` });
    } finally {
      store.dispatch({ type: 'progress', progress: null });
    }
  });
}

/** The drape as PNG or JPEG bytes for the export (a decoded GeoTIFF is encoded as PNG). */
export async function encodedDrape(drape: Drape): Promise<{ bytes: Uint8Array; mimeType: 'image/png' | 'image/jpeg' }> {
  if (drape.encoded) return drape.encoded;
  const c = document.createElement('canvas');
  c.width = drape.image.width; c.height = drape.image.height;
  c.getContext('2d')!.drawImage(drape.image, 0, 0);
  const blob = await new Promise<Blob | null>((r) => c.toBlob(r, 'image/png'));
  if (!blob) throw new DemError(`The draped image ${drape.name} could not be encoded for the export.`);
  return { bytes: new Uint8Array(await blob.arrayBuffer()), mimeType: 'image/png' };
}
