/** Paths of the shared real DEMs and small helpers for the reader tests. */
import { readFileSync } from 'node:fs';
import { fileURLToPath } from 'node:url';

export const DATA = (rel: string): string => fileURLToPath(new URL(`../../../../shared/data/${rel}`, import.meta.url));

export function bytesOf(rel: string): Uint8Array {
  return new Uint8Array(readFileSync(DATA(rel)));
}

export function textOf(rel: string): string {
  return readFileSync(DATA(rel), 'utf8');
}

export function nanCount(a: Float32Array): number {
  let n = 0;
  for (let i = 0; i < a.length; i++) if (a[i] !== a[i]) n++;
  return n;
}

/** Elevation at a CRS point by the DEM's corner transform (north-up only), nearest cell. */
export function sampleAt(dem: { width: number; height: number; elevations: Float32Array; georef: { transform: number[] } }, X: number, Y: number): number {
  const t = dem.georef.transform;
  const col = Math.floor((X - t[0]) / t[1]);
  const row = Math.floor((Y - t[3]) / t[5]);
  if (col < 0 || row < 0 || col >= dem.width || row >= dem.height) throw new Error(`(${X}, ${Y}) is outside ${dem.width}×${dem.height}`);
  return dem.elevations[row * dem.width + col];
}

const R = 6378137;
export function lonLatToMercator(lon: number, lat: number): [number, number] {
  return [(R * lon * Math.PI) / 180, R * Math.log(Math.tan(Math.PI / 4 + (lat * Math.PI) / 360))];
}
