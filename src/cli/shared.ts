/** Reading the DEM argument the same way for every command. */
import { basename } from 'node:path';
import { readDem } from '../core/readers';
import type { Dem } from '../core/dem';
import { UsageError } from './args';
import { readInput, siblingPrj } from './files';
import type { Progress } from './progress';

export const DEM_OPTIONS = { encoding: { value: true }, tile: { value: true } } as const;

export function tileOption(command: string, v: string | undefined): { z: number; x: number; y: number } | undefined {
  if (v === undefined) return undefined;
  const m = /^(\d{1,2})\/(\d{1,9})\/(\d{1,9})$/.exec(v);
  if (!m) throw new UsageError(`${command}: --tile must look like z/x/y (e.g. 10/906/404), not "${v.slice(0, 40)}"`);
  const [z, x, y] = [Number(m[1]), Number(m[2]), Number(m[3])];
  if (z > 30 || x >= 2 ** z || y >= 2 ** z) throw new UsageError(`${command}: --tile ${v} is not a tile address (x and y must be below 2^z)`);
  return { z, x, y };
}

export function encodingOption(command: string, v: string | undefined): 'terrarium' | 'terrainrgb' | undefined {
  if (v === undefined) return undefined;
  if (v === 'terrarium' || v === 'terrainrgb') return v;
  throw new UsageError(`${command}: --encoding must be terrarium or terrainrgb, not "${v.slice(0, 40)}"`);
}

export interface LoadedDem {
  dem: Dem;
  bytes: Uint8Array;
}

export async function loadDem(
  path: string,
  opts: { tile?: { z: number; x: number; y: number }; encoding?: 'terrarium' | 'terrainrgb'; fullResolution?: boolean },
  progress: Progress,
): Promise<LoadedDem> {
  const bytes = readInput(path, 'DEM');
  const prj = siblingPrj(path);
  progress.stage(`reading ${basename(path)}…`);
  const dem = await readDem(bytes, {
    name: basename(path),
    prj,
    ...(opts.tile ? { tile: opts.tile } : {}),
    ...(opts.encoding ? { encoding: opts.encoding } : {}),
    // The app's 4096² limit protects a GPU; an export reads every cell (memory permitting, docs/cli.md).
    ...(opts.fullResolution ? { maxCells: Number.MAX_SAFE_INTEGER } : {}),
    onProgress: (f) => progress.fraction(f),
  });
  return { dem, bytes };
}
