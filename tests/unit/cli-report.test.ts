// `berann export --report FILE`, the fold-over warning and --prevent-folds (issue #9), on the real CLI and the real
// Fuji DEM at --level 2 (428 × 356 vertices) to keep it fast. Builds the bundle first, as cli.test.ts does.
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { spawn, spawnSync } from 'node:child_process';
import { createHash } from 'node:crypto';
import { chmodSync, existsSync, linkSync, mkdirSync, mkdtempSync, readFileSync, readdirSync, rmSync, symlinkSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { fileURLToPath } from 'node:url';

const repo = fileURLToPath(new URL('../..', import.meta.url));
const bin = join(repo, 'bin', 'berann.js');
const FUJI = join(repo, '..', 'shared', 'data', 'samples', 'fuji_srtm1_cog.tif');
const FUJI_SHA = createHash('sha256').update(readFileSync(FUJI)).digest('hex');
const LEVEL = '2';
const FOLD_WARNING = /^berann: warning: the deformation folds [0-9.]+ km² \([0-9.]+% of the terrain\) over itself; turn on Prevent folds \(--prevent-folds or deformation\.preventFolds\) to reduce it$/;

interface RunResult { code: number | null; stdout: string; stderr: string }

function berann(args: string[]): Promise<RunResult> {
  return new Promise((resolve, reject) => {
    const p = spawn(process.execPath, [bin, ...args], { cwd: repo, env: { ...process.env, BERANN_DEBUG: '', BERANN_REPORT_RSS: '' } });
    let stdout = '', stderr = '';
    p.stdout.setEncoding('utf8').on('data', (d: string) => (stdout += d));
    p.stderr.setEncoding('utf8').on('data', (d: string) => (stderr += d));
    p.on('error', reject);
    p.on('close', (code) => resolve({ code, stdout, stderr }));
  });
}

let dir: string;
const at = (name: string) => join(dir, name);

type V3 = [number, number, number];
/** A project file for Fuji, named after its handles (so two files of the same handles give the same GLB extras). */
function project(file: string, handles: unknown[], deformation: Record<string, unknown> = {}): string {
  const f = at(file);
  writeFileSync(f, JSON.stringify({
    format: 'berann-project', version: 1, name: (handles as { id: string }[]).map((h) => h.id).join('+'),
    dem: { name: 'fuji_srtm1_cog.tif', sha256: FUJI_SHA, source: 'sample:fuji' },
    deformation: { method: 'idw', exponent: 2, alpha: 1, influenceRadius: null, ...deformation },
    handles,
  }));
  return f;
}

const point = (id: string, from: V3, to: V3) => ({ id, kind: 'point', from, to });
/** Two point handles ~5.4 km apart, each dragged onto the other's place: the terrain between them folds. */
const crossing = [point('a', [138.70, 35.36, 2000], [138.76, 35.36, 2000]), point('b', [138.76, 35.36, 2000], [138.70, 35.36, 2000])];
/** A summit raised, a counterweight and a small sideways move: nothing folds. */
const gentle = [
  point('summit', [138.7274, 35.3606, 3700], [138.7274, 35.3606, 4000]),
  point('hold', [138.65, 35.30, 1200], [138.65, 35.30, 1200]),
  point('nudge', [138.80, 35.42, 1500], [138.802, 35.42, 1500]),
  { id: 'lake', kind: 'vertical', from: [138.61, 35.45, 1000], to: [138.61, 35.45, 900] },
];

function warnings(stderr: string): string[] {
  return stderr.split('\n').filter((l) => l.startsWith('berann: warning:'));
}

beforeAll(() => {
  const r = spawnSync(process.execPath, [join(repo, 'scripts', 'build-cli.mjs')], { cwd: repo, encoding: 'utf8' });
  if (r.status !== 0) throw new Error(`CLI build failed: ${r.stderr}`);
  dir = mkdtempSync(join(tmpdir(), 'berann-report-'));
}, 120_000);

// The GLBs add up to ~40 MB per run.
afterAll(() => { if (dir) rmSync(dir, { recursive: true, force: true }); });

describe('berann export --report and the fold warning', () => {
  it('a folding project: foldedCells > 0, the warning line, residuals ≈ 0 for point handles, every documented field', async () => {
    const p = project('crossing.json', crossing);
    const r = await berann(['export', FUJI, '--project', p, '--out', at('crossing.glb'), '--level', LEVEL, '--report', at('crossing-report.json')]);
    expect(r.code, r.stderr).toBe(0);
    expect(r.stdout).toBe('');
    expect(warnings(r.stderr)).toHaveLength(1);
    expect(warnings(r.stderr)[0]).toMatch(FOLD_WARNING);
    expect(r.stderr).toMatch(/wrote .*crossing-report\.json \(report\)/);
    const rep = JSON.parse(readFileSync(at('crossing-report.json'), 'utf8'));
    expect(rep.format).toBe('berann-export-report');
    expect(rep.version).toBe(1);
    expect(rep.generator).toMatch(/^berann \d/);
    expect(rep.dem).toEqual({ file: FUJI, name: 'fuji_srtm1_cog.tif', sha256: FUJI_SHA });
    expect(rep.project).toEqual({ file: p, name: 'a+b', demSha256: FUJI_SHA, handles: 2 });
    expect(rep.output).toEqual({ file: at('crossing.glb'), format: 'glb', bytes: readFileSync(at('crossing.glb')).byteLength });
    expect(rep.level).toBe(2);
    expect(rep.grid).toEqual({ width: 428, height: 356, cells: 427 * 355 });
    expect(rep.params).toEqual({ method: 'idw', exponent: 2, alpha: 1, influenceRadius: null, preventFolds: false, preventFoldsFromCommandLine: false });
    expect(rep.bending).toBe(false);
    expect(rep.foldedCells).toBeGreaterThan(100);
    expect(rep.foldedFraction).toBeGreaterThan(0);
    expect(rep.foldedFraction).toBeLessThan(1);
    // Fuji at level 2: cells of 4 arc seconds, about 101 m × 123 m.
    expect(rep.foldedArea / rep.foldedCells).toBeGreaterThan(9_000);
    expect(rep.foldedArea / rep.foldedCells).toBeLessThan(16_000);
    // The warning names the same area and fraction.
    const [, km2, pct] = /folds ([0-9.]+) km² \(([0-9.]+)%/.exec(warnings(r.stderr)[0])!;
    expect(Number(km2)).toBeCloseTo(rep.foldedArea / 1e6, 1);
    expect(Number(pct)).toBeCloseTo(rep.foldedFraction * 100, 1);

    // The handles move ~5.4 km: the largest displacement is that, near one of them, and horizontal.
    const { horizontal, threeD } = rep.largestDisplacement;
    expect(horizontal.metres).toBeGreaterThan(5000);
    expect(horizontal.metres).toBeLessThan(5600);
    expect(threeD.metres).toBeGreaterThanOrEqual(horizontal.metres);
    expect(Math.hypot(...horizontal.vector)).toBeCloseTo(threeD.metres, 0);
    expect(Math.min(Math.abs(horizontal.at.x - 138.70), Math.abs(horizontal.at.x - 138.76))).toBeLessThan(0.01);
    expect(horizontal.at.y).toBeCloseTo(35.36, 1);
    expect(Number.isInteger(horizontal.at.col) && Number.isInteger(horizontal.at.row)).toBe(true);
    expect(horizontal.at.elevation).toBeGreaterThan(0);

    expect(rep.handles.map((h: { id: string; kind: string }) => [h.id, h.kind])).toEqual([['a', 'point'], ['b', 'point']]);
    // Measured at p and on a ring of 1 m around it: the plain deformation interpolates the handles, and 1 m from one
    // the others' drags (5.4 km away) show only by a fraction of a millimetre.
    for (const h of rep.handles) {
      expect(h.residual).toBeLessThan(1e-3);
      expect(h.horizontal).toBeLessThan(1e-3);
      expect(h.vertical).toBeLessThan(1e-6);
    }
    for (const phase of ['read', 'prepare', 'deform', 'analyse', 'bend', 'write', 'total']) {
      expect(typeof rep.timingsMs[phase], phase).toBe('number');
      expect(rep.timingsMs[phase], phase).toBeGreaterThanOrEqual(0);
    }
    expect(rep.timingsMs.total).toBeGreaterThanOrEqual(rep.timingsMs.deform);

    // Without --report, and with --quiet, the warning is still the one line on stderr.
    const q = await berann(['export', FUJI, '--project', p, '--out', at('crossing-quiet.glb'), '--level', LEVEL, '--quiet']);
    expect(q.code, q.stderr).toBe(0);
    expect(q.stderr.trimEnd().split('\n')).toEqual([warnings(r.stderr)[0]]);
  }, 90_000);

  it('an unfolded project: foldedCells 0, no warning, residuals ≈ 0', async () => {
    const p = project('gentle.json', gentle);
    const r = await berann(['export', FUJI, '--project', p, '--out', at('gentle.tif'), '--level', LEVEL, '--report', at('gentle-report.json')]);
    expect(r.code, r.stderr).toBe(0);
    expect(r.stderr).not.toMatch(/warning/);
    const rep = JSON.parse(readFileSync(at('gentle-report.json'), 'utf8'));
    expect(rep.output.format).toBe('dem');
    expect(rep.foldedCells).toBe(0);
    expect(rep.foldedArea).toBe(0);
    expect(rep.foldedFraction).toBe(0);
    expect(rep.largestDisplacement.threeD.metres).toBeGreaterThan(100);
    expect(rep.handles.map((h: { kind: string }) => h.kind)).toEqual(['point', 'point', 'point', 'vertical']);
    for (const h of rep.handles.filter((h: { kind: string }) => h.kind === 'point')) expect(h.residual, h.id).toBeLessThan(1e-3);
    // A vertical handle reaches its elevation; horizontally it goes where the other handles carry it, by design, so
    // only the vertical miss counts.
    expect(rep.handles[3].vertical).toBeLessThan(1e-3);
    expect(rep.handles[3].horizontal).toBe(0);
    expect(rep.handles[3].residual).toBe(rep.handles[3].vertical);
  }, 60_000);

  it('--prevent-folds (or deformation.preventFolds) is passed to the deformation: the crossing project folds nothing, and both handles land', async () => {
    const plain = project('crossing-plain.json', crossing);
    const on = project('crossing-on.json', crossing, { preventFolds: true });
    const flag = await berann(['export', FUJI, '--project', plain, '--out', at('pf-flag.glb'), '--level', LEVEL, '--prevent-folds', '--report', at('pf-flag.json')]);
    const proj = await berann(['export', FUJI, '--project', on, '--out', at('pf-project.glb'), '--level', LEVEL, '--report', at('pf-project.json')]);
    const without = await berann(['export', FUJI, '--project', plain, '--out', at('pf-without.glb'), '--level', LEVEL, '--report', at('pf-without.json')]);
    for (const r of [flag, proj, without]) expect(r.code, r.stderr).toBe(0);
    const rf = JSON.parse(readFileSync(at('pf-flag.json'), 'utf8'));
    const rp = JSON.parse(readFileSync(at('pf-project.json'), 'utf8'));
    const rw = JSON.parse(readFileSync(at('pf-without.json'), 'utf8'));
    expect(rf.params).toMatchObject({ preventFolds: true, preventFoldsFromCommandLine: true });
    expect(rp.params).toMatchObject({ preventFolds: true, preventFoldsFromCommandLine: false });
    // The two handles are swapped exactly: their straight paths would meet half way, so they bow apart (detours,
    // docs/deformation.md §7) and both land. The steps still leave a crease of slivers on this mesh (the whole
    // terrain between them is sheared), which the fold repair removes: nothing folds, and nothing is warned of.
    expect(rw.foldedCells).toBeGreaterThan(1000);
    expect(rf.foldedCells).toBe(0);
    expect(rf.foldRepaired).toBe(true);
    for (const h of rf.handles) expect(h.residual).toBeLessThan(1e-3);
    for (const r of [flag, proj]) expect(warnings(r.stderr)).toEqual([]);
    expect(rp.handles).toEqual(rf.handles);
    expect(rp.foldedCells).toBe(rf.foldedCells);
    // The flag and the project field are the same thing; the project file itself is not changed by the flag.
    expect(readFileSync(at('pf-flag.glb')).equals(readFileSync(at('pf-project.glb')))).toBe(true);
    expect(JSON.parse(readFileSync(plain, 'utf8')).deformation.preventFolds).toBeUndefined();
    // And it does change the deformation.
    expect(warnings(without.stderr)).toHaveLength(1);
    expect(warnings(without.stderr)[0]).toMatch(FOLD_WARNING);
    expect(readFileSync(at('pf-without.glb')).equals(readFileSync(at('pf-flag.glb')))).toBe(false);
  }, 120_000);

  it('--prevent-folds where the steps still fold: the fold repair untangles them, and the report says so', async () => {
    // Six handles on a ring of 22 cells of level 2 (4″) around the DEM's middle, turned by 90°, six counterweights
    // outside, IDW t = 3 (tests/unit/fold-fixtures.ts): the steps leave slivers on this mesh, which the repair undoes.
    const cx = 138.48514 + 214 * 4 / 3600, cy = 35.51972 - 178 * 4 / 3600, r = 22 * 4 / 3600;
    const on = (a: number, rr: number): V3 => [cx + rr * Math.cos(a), cy + rr * Math.sin(a), 1500];
    const ring = [];
    for (let i = 0; i < 6; i++) {
      const a = (i * Math.PI) / 3 + 0.2;
      ring.push(point(`h${i}`, on(a, r), on(a + Math.PI / 2, r)), point(`c${i}`, on(a + 0.5, 2.2 * r), on(a + 0.5, 2.2 * r)));
    }
    const p = project('ring.json', ring, { exponent: 3 });
    const plain = await berann(['export', FUJI, '--project', p, '--out', at('ring-plain.glb'), '--level', LEVEL, '--report', at('ring-plain.json')]);
    const free = await berann(['export', FUJI, '--project', p, '--out', at('ring-free.glb'), '--level', LEVEL, '--prevent-folds', '--report', at('ring-free.json')]);
    for (const x of [plain, free]) expect(x.code, x.stderr).toBe(0);
    const a = JSON.parse(readFileSync(at('ring-plain.json'), 'utf8')), b = JSON.parse(readFileSync(at('ring-free.json'), 'utf8'));
    expect(a.foldedCells).toBeGreaterThan(0);
    expect(a.foldRepaired).toBe(false);
    expect(b.foldedCells).toBe(0);
    expect(b.foldRepaired).toBe(true);
    expect(warnings(free.stderr)).toEqual([]);
    for (const h of b.handles) expect(h.residual).toBeLessThan(1e-3);
  }, 120_000);

  it('never writes the report over an input or the output: same path, hard link or symlink is refused', async () => {
    const p = project('guard.json', gentle);
    const projectBytes = readFileSync(p);
    const hard = at('guard-hardlink.json');
    linkSync(p, hard);
    const soft = at('fuji-symlink.tif');
    symlinkSync(FUJI, soft);
    const tex = at('tex.png');
    writeFileSync(tex, Buffer.from([0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a]));
    const cases: [string[], RegExp][] = [
      [['--report', FUJI], /--report .*fuji_srtm1_cog\.tif is the DEM; the report is never written over it$/],
      [['--report', soft], /is the DEM;/],
      [['--report', p], /is the project file;/],
      [['--report', hard], /is the project file;/],
      [['--report', join(dir, '.', 'guard.json')], /is the project file;/],
      [['--report', at('guard.glb')], /is the output \(--out\);/],
      [['--report', tex, '--texture', tex], /is the texture;/],
      // Neither exists yet: the same place through a symlinked folder.
      [['--report', join(dir, 'link', 'guard.glb')], /is the output \(--out\);/],
    ];
    mkdirSync(at('real'), { recursive: true });
    symlinkSync(dir, at('link'));
    for (const [extra, pattern] of cases) {
      const r = await berann(['export', FUJI, '--project', p, '--out', at('guard.glb'), '--level', LEVEL, ...extra]);
      expect(r.code, r.stderr).toBe(2);
      expect(r.stdout).toBe('');
      const lines = r.stderr.trim().split('\n');
      expect(lines, r.stderr).toHaveLength(1);
      expect(lines[0]).toMatch(/^berann: export: /);
      expect(lines[0]).toMatch(pattern);
      expect(existsSync(at('guard.glb'))).toBe(false);
    }
    expect(readFileSync(p).equals(projectBytes)).toBe(true);
    expect(createHash('sha256').update(readFileSync(FUJI)).digest('hex')).toBe(FUJI_SHA);
    // A report into a folder that does not exist fails before any work, leaving nothing.
    const r = await berann(['export', FUJI, '--project', p, '--out', at('guard.glb'), '--level', LEVEL, '--report', join(dir, 'nowhere', 'r.json')]);
    expect(r.code).toBe(1);
    expect(r.stderr.trim()).toMatch(/^berann: .*nowhere.* does not exist$/);
    expect(existsSync(at('guard.glb'))).toBe(false);
    expect(readdirSync(dir).filter((f) => f.includes('.tmp-'))).toEqual([]);
    // --out real/x.glb --report link/x.glb with link → real: refused, nothing written.
    symlinkSync(at('real'), at('real-link'));
    const l = await berann(['export', FUJI, '--project', p, '--out', join(dir, 'real', 'x.glb'), '--level', LEVEL, '--report', join(dir, 'real-link', 'x.glb')]);
    expect(l.code, l.stderr).toBe(2);
    expect(l.stderr.trim()).toMatch(/real-link\/x\.glb is the output \(--out\);/);
    expect(readdirSync(at('real'))).toEqual([]);
    // The .prj names beside an .asc DEM, whether or not they exist (checked before the DEM is read).
    for (const prj of ['dem.prj', 'dem.PRJ']) {
      const r2 = await berann(['export', at('dem.asc'), '--project', p, '--out', at('guard.glb'), '--report', at(prj)]);
      expect(r2.code, r2.stderr).toBe(2);
      expect(r2.stderr.trim()).toMatch(/is the \.prj beside the DEM;/);
    }
  }, 90_000);

  it('a report that cannot be written leaves the output as it was', async () => {
    const p = project('unwritable.json', gentle);
    const out = at('unwritable.glb');
    writeFileSync(out, 'the previous export');
    // A folder nobody may write into: chmod 555 does not stop root, /proc does.
    const root = process.getuid?.() === 0;
    const locked = root ? '/proc' : at('locked');
    if (!root) { mkdirSync(locked); chmodSync(locked, 0o555); }
    try {
      const r = await berann(['export', FUJI, '--project', p, '--out', out, '--level', LEVEL, '--report', join(locked, 'unwritable-report.json')]);
      expect(r.code, r.stderr).toBe(1);
      expect(r.stderr.trim().split('\n').at(-1)).toMatch(/^berann: .*unwritable-report\.json: /);
      expect(readFileSync(out, 'utf8')).toBe('the previous export');
      expect(readdirSync(dir).filter((f) => f.includes('.tmp-'))).toEqual([]);
      expect(existsSync(join(locked, 'unwritable-report.json'))).toBe(false);
      // And where there was no output before, none appears.
      const fresh = at('unwritable-fresh.glb');
      const r2 = await berann(['export', FUJI, '--project', p, '--out', fresh, '--level', LEVEL, '--report', join(locked, 'unwritable-report.json')]);
      expect(r2.code, r2.stderr).toBe(1);
      expect(existsSync(fresh)).toBe(false);
      expect(readdirSync(dir).filter((f) => f.includes('.tmp-'))).toEqual([]);
    } finally {
      if (!root) chmodSync(locked, 0o755);
    }
  }, 90_000);
});

describe('the fold warning text', () => {
  it('names the area and fraction, and says when Prevent folds is already on', async () => {
    const { foldWarning, formatArea, formatPercent } = await import('../../src/cli/report');
    const f = (area: number, fraction: number) => ({ flags: new Uint8Array(0), foldedCells: 1, area, fraction });
    expect(foldWarning({ ...f(0, 0), foldedCells: 0 }, false)).toBeNull();
    expect(foldWarning(f(1.2e6, 0.004), false)).toBe('the deformation folds 1.2 km² (0.4% of the terrain) over itself; turn on Prevent folds (--prevent-folds or deformation.preventFolds) to reduce it');
    expect(foldWarning(f(1.2e6, 0.004), true)).toBe('the deformation folds 1.2 km² (0.4% of the terrain) over itself even with Prevent folds on');
    expect(formatArea(33_801_938)).toBe('33.8 km²');
    expect(formatArea(34_000)).toBe('0.034 km²');
    expect(formatArea(850.4)).toBe('850 m²');
    expect(formatPercent(0.1234)).toBe('12%');
    expect(formatPercent(0.0184)).toBe('1.8%');
    expect(formatPercent(0.00003)).toBe('0.003%');
  });
});
