/**
 * The native baseline of issue #11, measured here rather than quoted: the public Rust crate `moving-least-squares`
 * (bench/native/, `deform_rigid`, one thread, release build) deforms the export-phases benchmark's grid with its
 * handles, in the model space the CLI deforms in. The crate's weights are 1/d² (α = 1, the benchmark's), no radius.
 * Runs only where cargo is installed and the crate can be fetched or is cached; otherwise the bench says why and
 * falls back on the figure (NATIVE_CRATE_S).
 */
import { spawnSync } from 'node:child_process';
import { mkdtempSync, rmSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { tmpdir } from 'node:os';
import type { ControlPoint } from '../src/core/handle';
import type { GridPoints } from '../src/core/deformation/reference';

export interface NativeBaseline {
  /** Each run's milliseconds. */
  ms: number[];
  medianMs: number;
  /** The crate's mean horizontal displacement over the grid, m: the same case as the kernel's, as a check. */
  meanDisplacement: number;
}

const median = (a: number[]) => { const s = [...a].sort((x, y) => x - y); const m = s.length >> 1; return s.length % 2 ? s[m] : (s[m - 1] + s[m]) / 2; };

/** The crate's time on this grid and these point handles, or a sentence saying why it could not run. */
export function nativeBaseline(repo: string, grid: GridPoints, cps: readonly ControlPoint[], runs: number): NativeBaseline | string {
  const manifest = join(repo, 'bench', 'native', 'Cargo.toml');
  const cargo = spawnSync('cargo', ['build', '--release', '--quiet', '--manifest-path', manifest], { encoding: 'utf8' });
  if (cargo.error) return 'cargo is not installed';
  if (cargo.status !== 0) return `cargo could not build bench/native: ${(cargo.stderr || '').trim().split('\n').slice(-2).join(' ')}`;
  const t = grid.transform;
  if (t[2] !== 0 || t[4] !== 0) return 'the grid is rotated (the case file holds an axis-aligned grid)';
  const dir = mkdtempSync(join(tmpdir(), 'berann-native-'));
  try {
    const lines = [`${t[0]} ${t[1]} ${t[3]} ${t[5]} ${grid.width} ${grid.height}`, `${runs}`];
    for (const c of cps) lines.push(`${c.p[0]} ${c.p[1]} ${c.q[0]} ${c.q[1]}`);
    const file = join(dir, 'case.txt');
    writeFileSync(file, `${lines.join('\n')}\n`);
    const exe = join(repo, 'bench', 'native', 'target', 'release', 'berann-native-baseline');
    const r = spawnSync(exe, [file], { encoding: 'utf8' });
    if (r.status !== 0) return `the native baseline failed: ${(r.stderr || '').trim()}`;
    const out = JSON.parse(r.stdout) as { ms: number[]; meanDisplacement: number };
    return { ms: out.ms, medianMs: median(out.ms), meanDisplacement: out.meanDisplacement };
  } finally {
    rmSync(dir, { recursive: true, force: true });
  }
}
