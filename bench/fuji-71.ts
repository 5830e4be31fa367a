/**
 * Writes bench/fuji-71.json: the 71-handle project of the export benchmark, on the Fuji sample DEM. Deterministic
 * (seeded), elevations sampled from the DEM, so `node scripts/bench.mjs --make-fuji` regenerates the same file.
 * Mix: 30 moved point handles, 25 counterweights, 8 vertical and 8 radial handles.
 */
import { readFileSync, writeFileSync } from 'node:fs';
import { createHash } from 'node:crypto';
import { readDem } from '../src/core/readers';

export async function makeFuji71(tif: string, out: string): Promise<void> {
  const bytes = new Uint8Array(readFileSync(tif));
  const dem = await readDem(bytes, { name: 'fuji_srtm1_cog.tif' });
  const t = dem.georef.transform;
  let s = 71;
  const rnd = () => { s = (s * 16807) % 2147483647; return s / 2147483647; };
  const elevationAt = (lon: number, lat: number) => {
    const col = Math.floor((lon - t[0]) / t[1]), row = Math.floor((lat - t[3]) / t[5]);
    const z = dem.elevations[row * dem.width + col];
    return z === z ? Math.round(z * 10) / 10 : 0;
  };
  // Inside the extent, away from the border wedge of nodata.
  const lon0 = t[0] + 0.1 * dem.width * t[1], lon1 = t[0] + 0.9 * dem.width * t[1];
  const lat0 = t[3] + 0.1 * dem.height * t[5], lat1 = t[3] + 0.9 * dem.height * t[5];
  const mPerDegLon = 111320 * Math.cos((35.4 * Math.PI) / 180), mPerDegLat = 110950;
  const round = (v: number) => Math.round(v * 1e7) / 1e7;
  const handles: unknown[] = [];
  for (let i = 0; i < 71; i++) {
    const lon = round(lon0 + rnd() * (lon1 - lon0)), lat = round(lat0 + rnd() * (lat1 - lat0));
    const z = elevationAt(lon, lat);
    const from = [lon, lat, z];
    const id = `h${i + 1}`;
    if (i < 30) {
      const dx = (rnd() - 0.5) * 3000, dy = (rnd() - 0.5) * 3000, dz = (rnd() - 0.3) * 600;
      handles.push({ id, kind: 'point', from, to: [round(lon + dx / mPerDegLon), round(lat + dy / mPerDegLat), Math.round(z + dz)] });
    } else if (i < 55) {
      handles.push({ id, kind: 'point', from, to: [...from] });
    } else if (i < 63) {
      handles.push({ id, kind: 'vertical', from, to: [lon, lat, Math.round(z + (rnd() - 0.3) * 800)] });
    } else {
      const moved = i % 2 === 0;
      const to = moved ? [round(lon + (rnd() - 0.5) * 800 / mPerDegLon), round(lat + (rnd() - 0.5) * 800 / mPerDegLat), z] : [...from];
      handles.push({ id, kind: 'radial', from, to, radius: Math.round(800 + rnd() * 3000), strength: Math.round((rnd() * 1.8 - 0.9) * 100) / 100 });
    }
  }
  const project = {
    format: 'berann-project',
    version: 1,
    name: 'Fuji, 71 handles (export benchmark)',
    dem: { name: 'fuji_srtm1_cog.tif', sha256: createHash('sha256').update(bytes).digest('hex'), source: 'sample:fuji' },
    deformation: { method: 'idw', exponent: 2, alpha: 1, influenceRadius: null },
    handles,
  };
  writeFileSync(out, JSON.stringify(project, null, 2) + '\n');
}
