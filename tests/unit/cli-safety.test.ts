// The CLI and the user's files (issue #10, items 1, 2, 3, 5, 8 and 10): --out is never written over an input, the
// temporary file is random, exclusive and never followed through a link, an existing file keeps its mode, signals
// stop an export at once in any stage with nothing left behind, a project file is read bounded and only from a
// regular file, a non-finite or empty export fails naming the project, and nothing the CLI prints carries raw
// control characters. Spawns the real CLI (bin/berann.js) on the real Fuji DEM and small copies of shared DEMs.
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { spawn, spawnSync } from 'node:child_process';
import { createHash } from 'node:crypto';
import {
  chmodSync, copyFileSync, existsSync, linkSync, lstatSync, mkdirSync, mkdtempSync, readFileSync, readdirSync, readlinkSync,
  rmSync, statSync, symlinkSync, truncateSync, writeFileSync,
} from 'node:fs';
import { constants, tmpdir } from 'node:os';
import { basename, join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { build } from 'esbuild';
import { AtomicOutput, checkOutputPath, CliError, MAX_PROJECT_BYTES, openExclusive, readProjectText } from '../../src/cli/files';
import { UsageError } from '../../src/cli/args';
import { printable, printableJson } from '../../src/cli/terminal';
import { checkExportResult, nonFiniteVertices } from '../../src/cli/result-check';
import type { Dem } from '../../src/core/dem';
import { gridPointsFor } from '../../src/core/deformation/grid';
import { modelSpaceFor } from '../../src/core/model-space';

const repo = fileURLToPath(new URL('../..', import.meta.url));
const bin = join(repo, 'bin', 'berann.js');
const data = join(repo, '..', 'shared', 'data');
const FUJI = join(data, 'samples', 'fuji_srtm1_cog.tif');
const FUJI_SHA = createHash('sha256').update(readFileSync(FUJI)).digest('hex');
const LANDLAB = join(data, 'test', 'landlab_pre_runout_DEM.asc');
/** Anything a terminal could act on, apart from the line feeds that end lines. */
const RAW_CONTROL = /[\u0000-\u0009\u000b-\u001f\u007f-\u009f\u202a-\u202e\u2066-\u2069]/;

interface RunResult { code: number | null; signal: NodeJS.Signals | null; stdout: string; stderr: string; ms: number }

function berann(args: string[], opts: { killAfterMs?: number } = {}): Promise<RunResult> {
  return new Promise((resolve, reject) => {
    const t0 = Date.now();
    const p = spawn(process.execPath, [bin, ...args], { cwd: dir, env: { ...process.env, BERANN_DEBUG: '', BERANN_REPORT_RSS: '' } });
    let stdout = '', stderr = '';
    const timer = opts.killAfterMs ? setTimeout(() => p.kill('SIGKILL'), opts.killAfterMs) : null;
    p.stdout.setEncoding('utf8').on('data', (d: string) => (stdout += d));
    p.stderr.setEncoding('utf8').on('data', (d: string) => (stderr += d));
    p.on('error', reject);
    p.on('close', (code, signal) => { if (timer) clearTimeout(timer); resolve({ code, signal, stdout, stderr, ms: Date.now() - t0 }); });
  });
}

let dir: string;
const at = (...p: string[]) => join(dir, ...p);
const sha = (f: string) => createHash('sha256').update(readFileSync(f)).digest('hex');

/** A Fuji project; `to` of the first handle as given. */
function fujiProject(file: string, handles?: unknown[], name = 'safety'): string {
  writeFileSync(at(file), JSON.stringify({
    format: 'berann-project', version: 1, name,
    dem: { name: 'fuji_srtm1_cog.tif', sha256: FUJI_SHA, source: 'sample:fuji' },
    deformation: { method: 'idw', exponent: 2, alpha: 1, influenceRadius: null },
    handles: handles ?? [
      { id: 'summit', kind: 'point', from: [138.7274, 35.3606, 3700], to: [138.7274, 35.3606, 4000] },
      { id: 'hold', kind: 'point', from: [138.65, 35.30, 1200], to: [138.65, 35.30, 1200] },
    ],
  }));
  return at(file);
}

/** The temporary files in the folder (any name with ".tmp-"). */
const temporaries = (folder = dir) => readdirSync(folder).filter((f) => f.includes('.tmp-'));

beforeAll(() => {
  dir = mkdtempSync(join(tmpdir(), 'berann-safety-'));
  // The bundle is built once here, so no run rebuilds it (and its time is not counted against a signal).
  const b = spawnSync(process.execPath, [join(repo, 'scripts', 'build-cli.mjs')], { cwd: repo, encoding: 'utf8' });
  expect(b.status, b.stderr).toBe(0);
  copyFileSync(FUJI, at('fuji.tif'));
  copyFileSync(LANDLAB, at('dem.asc'));
  fujiProject('p.json');
});
afterAll(() => rmSync(dir, { recursive: true, force: true }));

describe('printable: control characters become visible escapes', () => {
  it('escapes C0, DEL, C1 and bidi controls, and keeps ordinary text', () => {
    expect(printable('a\x1b]0;owned\x07b')).toBe('a\\x1b]0;owned\\x07b');
    expect(printable('x\nwrote y.glb\r')).toBe('x\\nwrote y.glb\\r');
    expect(printable('\u009b2J \u007f \u202eabc\u2066')).toBe('\\x9b2J \\x7f \\u202eabc\\u2066');
    expect(printable('富士山 3776 m, 35.36° × 138.73°, é')).toBe('富士山 3776 m, 35.36° × 138.73°, é');
  });

  it('printableJson is the same JSON value with no raw C1 or bidi characters', () => {
    const v = { name: 'a\x1bb\u009bc\u202ed\u2028' };
    const text = printableJson(JSON.stringify(v));
    expect(text).not.toMatch(RAW_CONTROL);
    expect(JSON.parse(text)).toEqual(v);
  });
});

describe('--out is never one of the inputs (item 1)', () => {
  const inputs = () => [
    { role: 'DEM', path: at('dem.asc') }, { role: 'project file', path: at('p.json') }, { role: 'texture', path: at('tex.png') },
    { role: '.prj beside the DEM', path: at('dem.prj') }, { role: '.prj beside the DEM', path: at('dem.PRJ') },
  ];
  const refusal = (out: string): string | null => {
    try { checkOutputPath(out, inputs()); return null; } catch (e) {
      expect(e).toBeInstanceOf(UsageError);
      return (e as Error).message;
    }
  };

  beforeAll(() => {
    writeFileSync(at('tex.png'), 'png');
    mkdirSync(at('real'));
    symlinkSync(dir, at('real', 'up'));
    symlinkSync(at('dem.asc'), at('dem-link.asc'));
    linkSync(at('p.json'), at('p-hard.json'));
    // Dangling: dem.prj does not exist, so writing to this link would create the .prj beside the DEM.
    symlinkSync(at('dem.prj'), at('prj-link'));
    writeFileSync(at('other.glb'), 'old');
  });

  it('refuses the same file by any path: itself, ./.., a symlink, a hard link, a symlinked folder', () => {
    expect(refusal(at('dem.asc'))).toMatch(/^export: --out .*dem\.asc is the DEM; the export is never written over it$/);
    expect(refusal(join(dir, 'real', '..', '.', 'p.json'))).toMatch(/is the project file;/);
    expect(refusal(at('dem-link.asc'))).toMatch(/is the DEM;/);
    expect(refusal(at('p-hard.json'))).toMatch(/is the project file;/);
    expect(refusal(at('real', 'up', 'tex.png'))).toMatch(/is the texture;/);
  });

  it('refuses the .prj beside the DEM, and a dangling symlink that points at it, though it does not exist', () => {
    expect(existsSync(at('dem.prj'))).toBe(false);
    expect(refusal(at('real', 'up', 'dem.PRJ'))).toMatch(/is the \.prj beside the DEM;/);
    expect(refusal(at('prj-link'))).toMatch(/is the \.prj beside the DEM;/);
  });

  it('accepts an unrelated file, new or existing', () => {
    expect(refusal(at('new.glb'))).toBeNull();
    expect(refusal(at('other.glb'))).toBeNull();
  });

  it('berann export refuses --out DEM and --out project (exit 2), and both files keep their bytes', async () => {
    const demBefore = sha(at('fuji.tif')), projectBefore = sha(at('p.json'));
    const r1 = await berann(['export', 'fuji.tif', '--project', 'p.json', '--out', './fuji.tif', '--format', 'dem']);
    expect(r1.code).toBe(2);
    expect(r1.stderr.trim()).toBe('berann: export: --out ./fuji.tif is the DEM; the export is never written over it');
    const r2 = await berann(['export', 'fuji.tif', '--project', 'p.json', '--out', 'p.json']);
    expect(r2.code).toBe(2);
    expect(r2.stderr).toMatch(/--out p\.json is the project file/);
    expect(sha(at('fuji.tif'))).toBe(demBefore);
    expect(sha(at('p.json'))).toBe(projectBefore);
  });

  it('an existing unrelated file is replaced and keeps its mode (0600 stays 0600)', async () => {
    const out = at('private.glb');
    writeFileSync(out, 'old');
    chmodSync(out, 0o600);
    const r = await berann(['export', 'fuji.tif', '--project', 'p.json', '--out', 'private.glb', '--level', '3', '--quiet']);
    expect(r.code, r.stderr).toBe(0);
    expect(statSync(out).mode & 0o777).toBe(0o600);
    expect(readFileSync(out).subarray(0, 4).toString('latin1')).toBe('glTF');
    expect(temporaries()).toEqual([]);
  }, 30_000);
});

describe('the temporary file (item 2)', () => {
  it('has a random name, different for each output, in the output\'s folder', () => {
    const a = new AtomicOutput(at('same.bin')), b = new AtomicOutput(at('same.bin'));
    a.open(); b.open();
    try {
      for (const o of [a, b]) expect(o.tmp).toMatch(new RegExp(`^${at('same.bin').replace(/[.\\/]/g, '\\$&')}\\.tmp-[0-9a-f]{12}$`));
      expect(a.tmp).not.toBe(b.tmp);
      expect(a.tmp).not.toMatch(new RegExp(`\\.tmp-${process.pid}$`));
    } finally { a.discard(); b.discard(); }
    expect(existsSync(at('same.bin'))).toBe(false);
  });

  it('is never written through a link planted at the old predictable name <out>.tmp-<pid>', async () => {
    // In a folder of its own: the planted link stays, and the other tests check the main folder has no ".tmp-".
    mkdirSync(at('planted'));
    const victim = at('victim.txt');
    writeFileSync(victim, 'precious');
    symlinkSync(victim, at('planted', `out.glb.tmp-${process.pid}`));
    const o = new AtomicOutput(at('planted', 'out.glb'));
    await o.write(new TextEncoder().encode('new output'));
    o.commit();
    expect(readFileSync(victim, 'utf8')).toBe('precious');
    expect(readFileSync(at('planted', 'out.glb'), 'utf8')).toBe('new output');
    expect(readlinkSync(at('planted', `out.glb.tmp-${process.pid}`))).toBe(victim);
    expect(temporaries(at('planted'))).toEqual([`out.glb.tmp-${process.pid}`]);
  });

  it('is created exclusively: a symlink, even a dangling one, at its name is refused (EEXIST), its target untouched', () => {
    symlinkSync(at('not-there.txt'), at('dangling'));
    expect(() => openExclusive(at('dangling'), 0o600)).toThrow(expect.objectContaining({ code: 'EEXIST' }));
    expect(existsSync(at('not-there.txt'))).toBe(false);
  });

  it('a symlink named by --out is replaced by the file; the file it pointed to is not touched', async () => {
    writeFileSync(at('target.txt'), 'keep me');
    symlinkSync(at('target.txt'), at('linked.glb'));
    const o = new AtomicOutput(at('linked.glb'));
    await o.write(new TextEncoder().encode('glb'));
    o.commit();
    expect(lstatSync(at('linked.glb')).isSymbolicLink()).toBe(false);
    expect(readFileSync(at('linked.glb'), 'utf8')).toBe('glb');
    expect(readFileSync(at('target.txt'), 'utf8')).toBe('keep me');
  });
});

describe('signals stop an export at once, in any stage, with nothing left behind (item 3)', () => {
  const SIGNALS = ['SIGINT', 'SIGTERM', 'SIGHUP'] as const;
  // Killed by the signal itself (its default action, in the long synchronous stages) or exited with 128 + n (its
  // handler, while a temporary file exists): either way, not a success.
  const stoppedBy = (r: { code: number | null; signal: NodeJS.Signals | null }, sig: NodeJS.Signals) =>
    r.signal === sig || r.code === 128 + constants.signals[sig];

  /** Starts an export and sends `sig` as soon as stderr shows `stage`. */
  function interrupt(sig: NodeJS.Signals, stage: RegExp, args: string[]): Promise<{ code: number | null; signal: NodeJS.Signals | null; afterSignalMs: number; stderr: string }> {
    return new Promise((resolve, reject) => {
      const p = spawn(process.execPath, [bin, 'export', ...args], { cwd: dir });
      let stderr = '';
      let sentAt = 0;
      p.stderr.setEncoding('utf8').on('data', (d: string) => {
        stderr += d;
        if (!sentAt && stage.test(stderr)) { sentAt = Date.now(); p.kill(sig); }
      });
      p.on('error', reject);
      p.on('close', (code, signal) => resolve({ code, signal, afterSignalMs: sentAt ? Date.now() - sentAt : -1, stderr }));
    });
  }

  beforeAll(() => {
    // A 4096² ESRI ASCII grid (134 MB of text, ~1.5 s to parse on one core): a long synchronous decode.
    const n = 4096;
    const row = Array.from({ length: n }, (_, c) => (1500 + ((c * 37) % 2000) + 0.25).toFixed(2)).join(' ') + '\n';
    writeFileSync(at('big.asc'), `ncols ${n}\nnrows ${n}\nxllcorner 500000\nyllcorner 4000000\ncellsize 30\nNODATA_value -9999\n` + row.repeat(n));
    writeFileSync(at('big.json'), JSON.stringify({
      format: 'berann-project', version: 1, dem: { name: 'big.asc', sha256: '0'.repeat(64), source: 'file' },
      deformation: { method: 'idw', exponent: 2, alpha: 1, influenceRadius: null },
      handles: [{ id: 'a', kind: 'point', from: [560000, 4060000, 2000], to: [560100, 4060000, 2000] }],
    }));
    // 96 handles on one thread: a deformation of seconds on the main thread.
    const many = Array.from({ length: 96 }, (_, k) => {
      const x = 138.6 + 0.25 * ((k % 12) / 12), y = 35.25 + 0.2 * (Math.floor(k / 12) / 8);
      return { id: `h${k}`, kind: 'point', from: [x, y, 1500], to: [x + 0.001, y, 1500 + (k % 3) * 50] };
    });
    fujiProject('many.json', many);
  });
  afterAll(() => rmSync(at('big.asc'), { force: true }));

  // Each stage made long and synchronous, where a JavaScript signal handler cannot run: the decode of a big grid,
  // the deformation on the main thread (--threads 1), the GLB encoding into 16-vertex tiles (~20 s).
  const stages = [
    ['reading (decode)', /reading big\.asc/, ['big.asc', '--project', 'big.json']],
    ['deforming', /deforming /, ['fuji.tif', '--project', 'many.json', '--threads', '1']],
    ['writing (encode)', /writing /, ['fuji.tif', '--project', 'p.json', '--tile-vertices', '16']],
  ] as const;
  for (const [stage, pattern, args] of stages) {
    it(`during ${stage}: SIGINT, SIGTERM, SIGHUP each end it within 1 s, no output, no temporary file`, async () => {
      for (const sig of SIGNALS) {
        const out = `sig-${sig}-${stage.split(' ')[0]}.glb`;
        const r = await interrupt(sig, pattern, [...args, '--out', out]);
        expect(r.afterSignalMs, `${sig}: ${r.stderr}`).toBeGreaterThanOrEqual(0);
        expect(stoppedBy(r, sig), `${sig} during ${stage}: code ${r.code}, signal ${r.signal}; ${r.stderr}`).toBe(true);
        expect(r.afterSignalMs, `${sig} during ${stage}`).toBeLessThan(1000);
        expect(existsSync(at(out))).toBe(false);
        expect(temporaries()).toEqual([]);
      }
    }, 120_000);
  }

  it('while the temporary file exists: each signal removes it and exits with 128 + n within 2 s', async () => {
    // A process holding an open AtomicOutput, as an export does while it writes its output.
    const script = at('hold.mjs');
    await build({
      stdin: {
        contents: `import { AtomicOutput } from ${JSON.stringify(join(repo, 'src/cli/files.ts'))};
          const o = new AtomicOutput(process.argv[2]); o.open(); o.append(new Uint8Array(1024));
          process.stdout.write(o.tmp + '\\n'); setInterval(() => {}, 1000);`,
        resolveDir: repo, loader: 'ts',
      },
      bundle: true, platform: 'node', format: 'esm', outfile: script, logLevel: 'silent',
    });
    for (const sig of SIGNALS) {
      const folder = at(`hold-${sig}`);
      mkdirSync(folder);
      const r = await new Promise<{ code: number | null; signal: NodeJS.Signals | null; ms: number; tmp: string }>((resolve, reject) => {
        const p = spawn(process.execPath, [script, join(folder, 'out.glb')]);
        let stdout = '', t0 = 0;
        p.stdout.setEncoding('utf8').on('data', (d: string) => {
          stdout += d;
          if (!t0 && stdout.endsWith('\n')) {
            expect(existsSync(stdout.trim())).toBe(true);
            t0 = Date.now();
            p.kill(sig);
          }
        });
        p.on('error', reject);
        p.on('close', (code, signal) => resolve({ code, signal, ms: Date.now() - t0, tmp: stdout.trim() }));
      });
      expect(r.code, `${sig}: signal ${r.signal}`).toBe(128 + constants.signals[sig]);
      expect(r.ms).toBeLessThan(2000);
      expect(existsSync(r.tmp)).toBe(false);
      expect(readdirSync(folder)).toEqual([]);
    }
  }, 60_000);
});

describe('project files are read bounded, from regular files only (item 5)', () => {
  it('/dev/zero and a FIFO are refused at once, before anything is read', async () => {
    const zero = await berann(['export', 'fuji.tif', '--project', '/dev/zero', '--out', 'z.glb'], { killAfterMs: 10_000 });
    expect(zero.code).toBe(1);
    expect(zero.stderr.trim()).toBe('berann: /dev/zero: is a device, not a regular file; a project file must be a file');
    expect(spawnSync('mkfifo', [at('fifo.json')]).status).toBe(0);
    const fifo = await berann(['export', 'fuji.tif', '--project', 'fifo.json', '--out', 'f.glb'], { killAfterMs: 10_000 });
    expect(fifo.code).toBe(1);
    expect(fifo.stderr.trim()).toBe('berann: fifo.json: is a pipe (FIFO), not a regular file; a project file must be a file');
    expect(Math.max(zero.ms, fifo.ms)).toBeLessThan(5000);
  }, 30_000);

  it('a 600 MB project is refused by its size, without being read', async () => {
    writeFileSync(at('huge.json'), '');
    truncateSync(at('huge.json'), 600 * 1024 * 1024);
    const r = await berann(['export', 'fuji.tif', '--project', 'huge.json', '--out', 'h.glb'], { killAfterMs: 20_000 });
    expect(r.code).toBe(1);
    expect(r.stderr.trim()).toBe(`berann: huge.json: too large for a project file (629,145,600 bytes; at most ${MAX_PROJECT_BYTES.toLocaleString('en-US')})`);
    expect(r.ms).toBeLessThan(5000);
  }, 30_000);

  it('readProjectText reads up to the limit and refuses one byte more', () => {
    writeFileSync(at('small.json'), '{"a": "富士"}');
    expect(readProjectText(at('small.json'))).toBe('{"a": "富士"}');
    writeFileSync(at('over.json'), '');
    truncateSync(at('over.json'), MAX_PROJECT_BYTES + 1);
    expect(() => readProjectText(at('over.json'))).toThrow(CliError);
    expect(() => readProjectText(at('over.json'))).toThrow(/too large for a project file/);
    // A regular file whose size fstat gives as 0 (Linux /proc) is still read in full, in bounded steps.
    if (existsSync('/proc/self/status')) expect(readProjectText('/proc/self/status')).toMatch(/^Name:[\s\S]*\nPid:/);
  });
});

describe('an empty or non-finite export fails naming the project (item 8)', () => {
  /** A 4 × 3 DEM in metres (EPSG:32632), 10 m cells, elevations 100…111. */
  const tiny = (): Dem => ({
    name: 'tiny.tif', width: 4, height: 3, dtype: 'float32', nodata: null, notices: [],
    elevations: Float32Array.from({ length: 12 }, (_, k) => 100 + k),
    georef: { transform: [500000, 10, 0, 5000000, 0, -10], epsg: 32632, wkt: null, geographic: false, unit: 'metre' },
  }) as unknown as Dem;
  const zeros = (n: number) => ({ width: 4, height: 3, dx: new Float32Array(n), dy: new Float32Array(n), dz: new Float32Array(n) });

  it('a displacement beyond float32 anywhere on the data is refused, naming the project file', () => {
    const dem = tiny(), ms = modelSpaceFor(dem), grid = gridPointsFor(dem, ms);
    const d = zeros(12);
    expect(nonFiniteVertices(grid, d)).toEqual({ bad: 0, valid: 12 });
    checkExportResult('p.json', 'glb', dem, grid, d, ms);
    d.dz[5] = 3e38; // 111 + 3e38 is finite; still fine
    checkExportResult('p.json', 'glb', dem, grid, d, ms);
    d.dz[5] = Infinity;
    d.dx[7] = NaN;
    expect(nonFiniteVertices(grid, d)).toEqual({ bad: 2, valid: 12 });
    for (const format of ['glb', 'dem', 'displacement'] as const) {
      expect(() => checkExportResult('p.json', format, dem, grid, d, ms)).toThrow(/^p\.json: the deformation moves 2 of the 12 terrain points beyond any finite position/);
    }
  });

  it('a deformed DEM with no cell left on the grid is refused; the other formats are not', () => {
    const dem = tiny(), ms = modelSpaceFor(dem), grid = gridPointsFor(dem, ms);
    const d = zeros(12);
    d.dx.fill(1e6); // the whole terrain 1000 km east
    expect(() => checkExportResult('far.json', 'dem', dem, grid, d, ms)).toThrow(/^far\.json: the deformed DEM would be empty/);
    checkExportResult('far.json', 'glb', dem, grid, d, ms);
  });

  it('berann export --format dem of a project that moves all of Fuji off its grid: exit 1, the project named, nothing written', async () => {
    fujiProject('far.json', [{ id: 'away', kind: 'point', from: [138.7, 35.36, 2000], to: [148.7, 35.36, 2000] }]);
    const r = await berann(['export', 'fuji.tif', '--project', 'far.json', '--out', 'far.tif', '--level', '2', '--quiet']);
    expect(r.code).toBe(1);
    expect(r.stderr.trim()).toMatch(/^berann: far\.json: the deformed DEM would be empty: /);
    expect(existsSync(at('far.tif'))).toBe(false);
    expect(temporaries()).toEqual([]);
  }, 30_000);
});

describe('nothing the CLI prints carries raw control characters (item 10)', () => {
  const hostile = 'a\x1b]0;owned\x07\x1b[2J\u009b31m\u202eb';

  it('info: a file name and a .prj CRS name with escape sequences are escaped, in text and in --json', async () => {
    const name = `${hostile}.asc`;
    copyFileSync(LANDLAB, at(name));
    writeFileSync(at(`${hostile}.prj`), `PROJCS["UTM \x1b]0;owned\x07\u009b2J zone 32N",GEOGCS["WGS 84",DATUM["WGS_1984",SPHEROID["WGS 84",6378137,298.257223563]],PRIMEM["Greenwich",0],UNIT["degree",0.0174532925199433]],PROJECTION["Transverse_Mercator"],PARAMETER["central_meridian",9],PARAMETER["scale_factor",0.9996],PARAMETER["false_easting",500000],UNIT["metre",1]]`);
    const text = await berann(['info', name]);
    expect(text.code, text.stderr).toBe(0);
    expect(text.stdout).not.toMatch(RAW_CONTROL);
    expect(text.stdout.split('\n')[0]).toBe(printable(name));
    expect(text.stdout).toMatch(/CRS +UTM \\x1b\]0;owned\\x07\\x9b2J zone 32N/);
    const json = await berann(['info', name, '--json']);
    expect(json.code).toBe(0);
    expect(json.stdout).not.toMatch(RAW_CONTROL);
    // The same value, losslessly.
    const j = JSON.parse(json.stdout);
    expect(j.name).toBe(name);
    expect(j.crs).toBe('UTM \x1b]0;owned\x07\u009b2J zone 32N');
  });

  it('export: progress, warnings (a handle id), the "wrote" line and errors are escaped', async () => {
    // A bidi override in a handle id, outside the DEM: the warning names it.
    fujiProject('ids.json', [{ id: 'x\u202ey', kind: 'point', from: [100, 10, 0], to: [100, 10, 10] }]);
    const dem = `${hostile}.tif`;
    copyFileSync(FUJI, at(dem));
    const out = `${hostile}.glb`;
    const r = await berann(['export', dem, '--project', 'ids.json', '--out', out, '--level', '3']);
    expect(r.code, r.stderr).toBe(0);
    expect(r.stderr).not.toMatch(RAW_CONTROL);
    expect(r.stderr).toContain(`reading ${printable(dem)}…`);
    expect(r.stderr).toContain('handle "x\\u202ey" lies outside');
    expect(r.stderr).toContain(`wrote ${printable(out)} (`);
    const missing = await berann(['info', `missing${hostile}.tif`]);
    expect(missing.code).toBe(1);
    expect(missing.stderr).not.toMatch(RAW_CONTROL);
    expect(missing.stderr.trim()).toBe(`berann: ${printable(`missing${hostile}.tif`)}: no such file`);
  }, 30_000);
});

it('the test folder holds no temporary file at the end', () => {
  expect(temporaries()).toEqual([]);
  expect(basename(dir)).toMatch(/^berann-safety-/);
});
