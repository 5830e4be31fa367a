/**
 * Seeded fuzzing of everything a stranger can hand Berann (docs/security.md): shared links, project files, and the
 * four DEM readers. Every input must either be accepted or be refused with the project's own error types (DemError,
 * ProjectError, LinkError), each within a second; an accepted project holds only finite numbers within the schema's
 * bounds. The seeds are fixed, so a failure is reproducible: the message gives the case.
 */
import { describe, expect, it } from 'vitest';
import { deflateSync } from 'fflate';
import { DemError } from '../../src/core/dem';
import { readDem } from '../../src/core/readers/index';
import { ProjectError } from '../../src/core/project/errors';
import { handlesOf, newProject, paramsOf, parseProject, serializeProject, withHandles, type Project } from '../../src/core/project';
import { LINK_PREFIX, LinkError, decodeProjectLink, encodeProjectLink } from '../../src/core/project/link';
import { bytesOf } from './readers/data';

/** A small deterministic generator (mulberry32). */
function rng(seed: number) {
  let a = seed >>> 0;
  const next = () => {
    a = (a + 0x6d2b79f5) >>> 0;
    let t = a;
    t = Math.imul(t ^ (t >>> 15), t | 1);
    t ^= t + Math.imul(t ^ (t >>> 7), t | 61);
    return ((t ^ (t >>> 14)) >>> 0) / 4294967296;
  };
  const int = (n: number) => Math.floor(next() * n);
  const pick = <T>(xs: readonly T[]): T => xs[int(xs.length)];
  return { next, int, pick };
}
type Rng = ReturnType<typeof rng>;

const OWN_ERRORS = [DemError, ProjectError, LinkError];
const MAX_RUN_MS = 1000;

interface Tally { runs: number; accepted: number; refused: number; slowest: number }

/** Runs one case: returns whether it was accepted; anything but our own errors, or a run over MAX_RUN_MS, fails. */
async function attempt(t: Tally, label: string, run: () => unknown): Promise<boolean> {
  const t0 = performance.now();
  let ok = true;
  try {
    await run();
  } catch (e) {
    ok = false;
    if ((e as Error)?.name === 'AssertionError') throw e; // an accepted input broke a promise (checkAccepted)
    if (!OWN_ERRORS.some((E) => e instanceof E)) {
      throw new Error(`${label}: not one of Berann's own errors: ${(e as Error)?.stack ?? String(e)}`);
    }
    expect((e as Error).message.length, `${label}: an empty message`).toBeGreaterThan(0);
  }
  const ms = performance.now() - t0;
  t.runs++; if (ok) t.accepted++; else t.refused++;
  t.slowest = Math.max(t.slowest, ms);
  expect(ms, `${label} took ${ms.toFixed(0)} ms`).toBeLessThan(MAX_RUN_MS);
  return ok;
}

const tally = (): Tally => ({ runs: 0, accepted: 0, refused: 0, slowest: 0 });

// ---- projects

const SHA = 'a'.repeat(64);

function sampleProject(): Project {
  const p = newProject({ name: 'fuji.tif', sha256: SHA, source: 'sample:fuji' }, 'Fuji');
  return withHandles(p, [
    { id: 'h1', kind: 'point', from: [138.73, 35.36, 3700], to: [138.74, 35.37, 3800] },
    { id: 'h2', kind: 'vertical', from: [138.7, 35.3, 2000], to: [138.7, 35.3, 2500] },
    { id: 'h3', kind: 'radial', from: [138.8, 35.4, 1500], to: [138.8, 35.4, 1500], radius: 3000, strength: 0.4 },
  ]);
}

/** Values an attacker or a broken program might put anywhere. */
const HOSTILE: readonly unknown[] = [
  null, true, false, 0, -0, -1, 1, 0.5, 1e39, -1e39, 1e308, -1e308, 1e-300, 5e-324, 2 ** 53 + 1, 1e9, -5, 100, 0.001,
  '', ' ', 'x', '\u001b]0;owned\u0007', '\u001b[2K\rwrote /etc/passwd', 'a\u0000b', '\u202e', 'https://10.0.0.1/dem.tif',
  'https://user:pass@example.org/d.tif', 'javascript:alert(1)', 'sample:../../etc', 'file', 'x'.repeat(100_000),
  [], [1, 2], [1, 2, 3], [1e39, 0, 0], ['a', 'b', 'c'], {}, { __proto__: { polluted: 1 } }, { constructor: { prototype: { x: 1 } } },
];

/** Every path to a value in a JSON tree. */
function paths(v: unknown, at: (string | number)[] = [], out: (string | number)[][] = []): (string | number)[][] {
  out.push(at);
  if (Array.isArray(v)) v.forEach((x, i) => paths(x, [...at, i], out));
  else if (v && typeof v === 'object') for (const k of Object.keys(v)) paths((v as Record<string, unknown>)[k], [...at, k], out);
  return out;
}

const put = (o: Record<string | number, unknown>, k: string | number, v: unknown) =>
  Object.defineProperty(o, k, { value: JSON.parse(JSON.stringify(v)), enumerable: true, writable: true, configurable: true });

function mutateTree(root: unknown, r: Rng): unknown {
  const tree = JSON.parse(JSON.stringify(root));
  const n = 1 + r.int(3);
  for (let k = 0; k < n; k++) {
    const all = paths(tree).filter((p) => p.length > 0);
    const p = r.pick(all);
    let parent = tree;
    for (const key of p.slice(0, -1)) parent = parent[key];
    const key = p[p.length - 1];
    const op = r.int(10);
    if (op === 0 && !Array.isArray(parent)) delete parent[key];
    // Own properties, as JSON.parse makes them (plain assignment to "__proto__" would change the prototype instead).
    else if (op === 1) put(parent, r.pick(['__proto__', 'constructor', 'extra', 'history', 'view', 'bending']), r.pick(HOSTILE));
    else put(parent, key, r.pick(HOSTILE));
  }
  return tree;
}

/** JSON text mutations the tree cannot express: overflowing literals, broken syntax, deep nesting. */
function mutateText(text: string, r: Rng): string {
  const op = r.int(6);
  const at = r.int(text.length);
  switch (op) {
    case 0: return text.replace(/-?\d+(\.\d+)?/g, (m) => (r.int(8) === 0 ? r.pick(['1e999', '-1e999', '1e-999', '0e0', '1E+400']) : m));
    case 1: return text.slice(0, at);
    case 2: return text.slice(0, at) + r.pick(['{', '}', '[', ']', ',', '"', ':', '\\', '\u0000']) + text.slice(at);
    case 3: return text.slice(0, at) + '['.repeat(5000) + text.slice(at);
    case 4: return text.replace('"handles"', '"handles":[],"handles"');
    default: return text.slice(0, at) + text.slice(at + 1 + r.int(20));
  }
}

/** What an accepted project promises: it re-serialises, and every number in it is finite and in range. */
function checkAccepted(p: Project, label: string): void {
  const text = serializeProject(p);
  expect(parseProject(JSON.parse(text)), label).toBeTruthy();
  handlesOf(p); paramsOf(p);
  for (const path of paths(p)) {
    let v: unknown = p;
    for (const k of path) v = (v as Record<string | number, unknown>)[k];
    if (typeof v === 'number') {
      expect(Number.isFinite(v), `${label}: ${path.join('.')} = ${v}`).toBe(true);
      expect(Math.abs(v), `${label}: ${path.join('.')} = ${v}`).toBeLessThan(1e9);
    }
    if (typeof v === 'string' && (path.at(-1) === 'name' || path.at(-1) === 'id')) {
      expect(/[\u0000-\u001f\u007f-\u009f]/.test(v), `${label}: control character in ${path.join('.')}`).toBe(false);
    }
  }
}

// ---- links: the real encoding of arbitrary JSON (checksum included), so mutations get past the envelope

const CRC = (() => {
  const t = new Uint32Array(256);
  for (let n = 0; n < 256; n++) { let c = n; for (let k = 0; k < 8; k++) c = c & 1 ? 0xedb88320 ^ (c >>> 1) : c >>> 1; t[n] = c >>> 0; }
  return t;
})();
const crc32 = (b: Uint8Array) => { let c = 0xffffffff; for (const x of b) c = CRC[(c ^ x) & 0xff] ^ (c >>> 8); return (c ^ 0xffffffff) >>> 0; };
const base64url = (b: Uint8Array) => Buffer.from(b).toString('base64').replace(/\+/g, '-').replace(/\//g, '_').replace(/=+$/, '');

function linkOf(json: string): string {
  const raw = new TextEncoder().encode(json);
  const d = deflateSync(raw, { level: 6 });
  const payload = new Uint8Array(d.length + 4);
  payload.set(d);
  new DataView(payload.buffer).setUint32(d.length, crc32(raw));
  return LINK_PREFIX + base64url(payload);
}

function mutateLink(link: string, r: Rng): string {
  const op = r.int(6), at = r.int(link.length);
  const chars = 'AZaz09-_.=&%#+/ \u0000\u00ff';
  switch (op) {
    case 0: return link.slice(0, at) + chars[r.int(chars.length)] + link.slice(at + 1);
    case 1: return link.slice(0, at);
    case 2: return r.pick(['#p=', 'p=', 'https://x.org/#p=', '#p=%E0%A4%A', '#x=1&p=', '']) + link;
    case 3: return link.replace(/^b1\./, r.pick(['b2.', 'b0.', 'b999999.', 'b1', 'c1.', 'b01.']));
    case 4: return link + link.slice(3, 3 + r.int(500));
    default: return link.slice(0, 3) + 'A'.repeat(r.int(4)) + link.slice(3);
  }
}

describe('fuzzing (seeded; 0 foreign exceptions, no run over 1 s)', () => {
  it('project files: 3,000 mutated projects are accepted with bounded numbers or refused with a ProjectError', async () => {
    const r = rng(0xbe2a), t = tally(), base = JSON.parse(serializeProject(sampleProject()));
    const text = JSON.stringify(base);
    for (let i = 0; i < 3000; i++) {
      const label = `project case ${i}`;
      const json = i % 3 === 2 ? mutateText(text, r) : JSON.stringify(mutateTree(base, r));
      await attempt(t, label, () => {
        let parsed: unknown;
        try { parsed = JSON.parse(json); } catch { throw new ProjectError('not JSON'); }
        const p = parseProject(parsed, 'fuzz.json');
        checkAccepted(p, label);
      });
    }
    expect(t.refused).toBeGreaterThan(1000);
    expect(t.accepted).toBeGreaterThan(100); // the mutations are not all fatal: accepted projects were checked too
  });

  it('links: 3,000 mutated links (valid envelopes around mutated projects, and mutated envelopes) never escape', async () => {
    const r = rng(0x11ce), t = tally(), base = JSON.parse(serializeProject(sampleProject()));
    const good = encodeProjectLink(sampleProject());
    for (let i = 0; i < 3000; i++) {
      const label = `link case ${i}`;
      const link = i % 2 === 0 ? linkOf(JSON.stringify(mutateTree(base, r))) : mutateLink(good, r);
      await attempt(t, label, () => checkAccepted(decodeProjectLink(link), label));
    }
    expect(t.refused).toBeGreaterThan(1000);
    expect(t.accepted).toBeGreaterThan(50);
  });

  /** Byte mutations of a real file: flips, overwrites with boundary values (often in the header), cuts, splices. */
  function mutateBytes(src: Uint8Array, r: Rng, header: number): Uint8Array {
    let b = src.slice();
    const n = 1 + r.int(8);
    for (let k = 0; k < n; k++) {
      const inHeader = r.int(3) > 0;
      const at = inHeader ? r.int(Math.min(header, b.length)) : r.int(b.length);
      switch (r.int(5)) {
        case 0: b[at] ^= 1 << r.int(8); break;
        case 1: b[at] = r.pick([0, 1, 0x7f, 0x80, 0xff]); break;
        case 2: { const v = r.pick([0, 1, 0xffffffff, 0x7fffffff, 0x80000000, 65535, 20000, b.length, b.length - 1]);
          if (at + 4 <= b.length) new DataView(b.buffer).setUint32(at, v, r.int(2) === 0); break; }
        case 3: b = b.slice(0, Math.max(1, at)); break;
        default: { const from = r.int(b.length), len = Math.min(r.int(64), b.length - at);
          b.copyWithin(at, from, from + len); }
      }
    }
    return b;
  }

  async function fuzzReader(file: string, name: string, cases: number, header: number, seed: number, prj?: string) {
    const src = bytesOf(file), r = rng(seed), t = tally();
    // The file as it is reads.
    await readDem(src, { name, prj });
    for (let i = 0; i < cases; i++) {
      const b = mutateBytes(src, r, header);
      await attempt(t, `${name} case ${i}`, () => readDem(b, { name, prj, maxCells: 4_000_000 }));
    }
    return t;
  }

  it('GeoTIFF: 600 mutations of a real GeoTIFF (most in its header and tags)', async () => {
    const t = await fuzzReader('test/eudem_subset_N2000000E4000000_epsg3035.tif', 'eudem.tif', 600, 1024, 0x71ff);
    expect(t.refused).toBeGreaterThan(100);
  });

  it('Esri ASCII grid: 300 mutations of a real .asc (most in its header)', async () => {
    const t = await fuzzReader('test/landlab_pre_runout_DEM.asc', 'landlab.asc', 300, 200, 0xa5c);
    expect(t.refused).toBeGreaterThan(50);
  });

  it('Terrarium PNG: 200 mutations of a real tile', async () => {
    const t = await fuzzReader('test/frontrange_srtmgl3_terrarium_11_423_773.png', 'frontrange_srtmgl3_terrarium_11_423_773.png', 200, 256, 0x9e6);
    expect(t.refused).toBeGreaterThan(50);
  });

  it('SRTM .hgt: 40 mutations of a real tile (the format has no header: values, cuts and names)', async () => {
    const t = await fuzzReader('test/N46W122.hgt', 'N46W122.hgt', 40, 2_884_802, 0x46);
    expect(t.runs).toBe(40);
  });
});
