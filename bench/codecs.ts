/**
 * Deflate in the GeoTIFF writer and reader, JavaScript against node:zlib (issue #11, item 1), on the export-phases
 * inputs: writing the 3-band displacement GeoTIFF of a 1024² DEM, and reading that DEM (float32, predictor 3) and the
 * Fuji sample (int16, predictor 2, 512² tiles). In one process: the JavaScript reads run first, then the native
 * decoders are registered (a process-wide switch) and the same reads run again.
 */
import { mkdtempSync, readFileSync, rmSync } from 'node:fs';
import { join } from 'node:path';
import { tmpdir } from 'node:os';
import { parseProject } from '../src/core/project';
import { prepareDeformation } from '../src/core/pipeline';
import { deformGrid, preloadKernel } from '../src/core/deformation/index';
import { makePhaseInputs } from './export-phases';
import { writeGeoTiff, writeGeoTiffAsync } from '../src/core/export/geotiff-writer';
import { readDem } from '../src/core/readers';
import type { Displacement } from '../src/core/deformation/reference';
import type { Dem } from '../src/core/dem';
import { nodeDeflate, nodeDeflateAsync, registerNodeDecoders } from '../src/node/codecs';

const RUNS = 7;
const median = (a: number[]) => { const s = [...a].sort((x, y) => x - y); const m = s.length >> 1; return s.length % 2 ? s[m] : (s[m - 1] + s[m]) / 2; };

async function time(f: () => unknown): Promise<number> {
  await f();
  const t: number[] = [];
  for (let i = 0; i < RUNS; i++) { const t0 = performance.now(); await f(); t.push(performance.now() - t0); }
  return median(t);
}

export interface CodecResult {
  write: Record<'fflate' | 'nodeSync' | 'nodeParallel', { ms: number; bytes: number }>;
  read: Record<string, { js: number; native: number }>;
}

export async function codecs(repo: string): Promise<CodecResult> {
  const dir = mkdtempSync(join(tmpdir(), 'berann-codecs-'));
  try {
    const { tif, project, dem } = await makePhaseInputs(repo, dir);
    const p = prepareDeformation(dem, parseProject(readFileSync(project, 'utf8'), 'project.json'));
    await preloadKernel();
    return await measure(repo, dem, tif, deformGrid(p.grid, p.controlPoints, p.params));
  } finally {
    rmSync(dir, { recursive: true, force: true });
  }
}

async function measure(repo: string, dem: Dem, tif: string, d: Displacement): Promise<CodecResult> {
  const opts = { width: dem.width, height: dem.height, bands: [d.dx, d.dy, d.dz], georef: dem.georef, nodata: -3.4028234663852886e38 };
  const size = (b: Uint8Array) => b.length;
  const write = {
    fflate: { ms: await time(() => writeGeoTiff(opts)), bytes: size(writeGeoTiff(opts)) },
    nodeSync: { ms: await time(() => writeGeoTiff({ ...opts, deflate: nodeDeflate })), bytes: size(writeGeoTiff({ ...opts, deflate: nodeDeflate })) },
    nodeParallel: { ms: await time(() => writeGeoTiffAsync(opts, nodeDeflateAsync)), bytes: size(await writeGeoTiffAsync(opts, nodeDeflateAsync)) },
  };
  const files = {
    'utm32n-1024.tif (float32, predictor 3, strips)': new Uint8Array(readFileSync(tif)),
    'fuji_srtm1_cog.tif (int16, predictor 2, 512² tiles)': new Uint8Array(readFileSync(join(repo, '..', 'shared', 'data', 'samples', 'fuji_srtm1_cog.tif'))),
  };
  const read: CodecResult['read'] = {};
  for (const [name, bytes] of Object.entries(files)) read[name] = { js: await time(() => readDem(bytes, { name })), native: NaN };
  registerNodeDecoders();
  for (const [name, bytes] of Object.entries(files)) read[name].native = await time(() => readDem(bytes, { name }));
  return { write, read };
}

export function codecsMarkdown(r: CodecResult): string {
  const w = r.write;
  return `Deflate, JavaScript against node:zlib (median of ${RUNS} in-process runs):

| write the displacement GeoTIFF (3 × 1024² float32) | time | size |
|---|---|---|
| fflate (level 1, mem 3), the core's default | ${w.fflate.ms.toFixed(0)} ms | ${(w.fflate.bytes / 2 ** 20).toFixed(2)} MiB |
| node:zlib deflateSync (level 1, memLevel 9) | ${w.nodeSync.ms.toFixed(0)} ms | ${(w.nodeSync.bytes / 2 ** 20).toFixed(2)} MiB |
| node:zlib deflate, strips in parallel on the threadpool (the CLI) | ${w.nodeParallel.ms.toFixed(0)} ms | ${(w.nodeParallel.bytes / 2 ** 20).toFixed(2)} MiB |

| read (readDem) | geotiff.js (pako) | node:zlib |
|---|---|---|
${Object.entries(r.read).map(([k, v]) => `| ${k} | ${v.js.toFixed(0)} ms | ${v.native.toFixed(0)} ms |`).join('\n')}
`;
}
