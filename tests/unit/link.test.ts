import { deflateSync } from 'fflate';
import { describe, expect, it } from 'vitest';
import { newProject, withHandles, type Project } from '../../src/core/project';
import {
  LINK_PREFIX, LinkError, MAX_LINK_CHARS, decodeProjectLink, encodeProjectLink, linkedDem, projectUrl,
} from '../../src/core/project/link';
import type { Handle } from '../../src/core/handle';

const SHA = 'a'.repeat(64);

/** A deterministic generator, so a failing case can be replayed. */
function rng(seed: number): () => number {
  let s = seed >>> 0;
  return () => {
    s = (s * 1664525 + 1013904223) >>> 0;
    return s / 2 ** 32;
  };
}

function projectWith(n: number, seed = 1): Project {
  const r = rng(seed);
  const handles: Handle[] = [];
  for (let i = 0; i < n; i++) {
    // Full-precision doubles, the least compressible coordinates a real drag can produce.
    const from: [number, number, number] = [138.5 + r() * 0.5, 35.1 + r() * 0.5, r() * 3776];
    const to: [number, number, number] = [from[0] + (r() - 0.5) * 0.01, from[1] + (r() - 0.5) * 0.01, from[2] + (r() - 0.5) * 500];
    const kind = i % 3 === 0 ? 'point' : i % 3 === 1 ? 'vertical' : 'radial';
    handles.push(kind === 'radial' ? { id: `h${i}`, kind, from, to, radius: 100 + r() * 5000, strength: r() * 1.6 - 0.8 } : { id: `h${i}`, kind, from, to });
  }
  const p = withHandles(newProject({ name: 'fuji_srtm1_cog.tif', sha256: SHA, source: 'sample:fuji' }, 'Fuji'), handles);
  return { ...p, view: { camera: { position: [1, 2, 3], target: [4, 5, 6], fov: 35, mapCentre: [4, 5], mapHeight: 900 }, fov: 35 } };
}

function refusal(f: () => unknown): LinkError {
  try {
    f();
  } catch (e) {
    if (e instanceof LinkError) return e;
    throw new Error(`expected a LinkError, got ${String(e)}`);
  }
  throw new Error('expected a LinkError, but it was accepted');
}

/** A hand-made v1 payload around arbitrary JSON text, as a foreign or hostile encoder would make it. */
function craft(json: string): string {
  const raw = new TextEncoder().encode(json);
  const d = deflateSync(raw);
  const payload = new Uint8Array(d.length + 4);
  payload.set(d);
  let c = 0xffffffff;
  for (const b of raw) {
    c ^= b;
    for (let k = 0; k < 8; k++) c = c & 1 ? 0xedb88320 ^ (c >>> 1) : c >>> 1;
  }
  new DataView(payload.buffer).setUint32(d.length, (c ^ 0xffffffff) >>> 0);
  return LINK_PREFIX + Buffer.from(payload).toString('base64url');
}

describe('project links', () => {
  it('round-trip a project exactly, in every accepted spelling', () => {
    const p = projectWith(12);
    const link = encodeProjectLink(p);
    expect(link.startsWith('b1.')).toBe(true);
    expect(link).toMatch(/^b1\.[A-Za-z0-9_-]+$/);
    for (const s of [link, `#p=${link}`, `p=${link}`, `#${link}`, `https://berann.app/?x=1#p=${link}`, `#v=2&p=${link}`, ` ${link}\n`]) {
      expect(decodeProjectLink(s)).toEqual(p);
    }
  });

  it('projectUrl puts the link in the fragment and keeps the rest of the URL', () => {
    const p = projectWith(3);
    const url = projectUrl('https://example.org/berann/index.html?lang=de#old', p);
    const u = new URL(url);
    expect(u.pathname).toBe('/berann/index.html');
    expect(u.search).toBe('?lang=de');
    expect(u.hash.startsWith('#p=b1.')).toBe(true);
    expect(decodeProjectLink(u.hash)).toEqual(p);
  });

  it('carries unicode names and XSS-looking text as plain data', () => {
    const names = ['Mönch, Eiger & Jungfrau — 富士山 🏔️', '<img src=x onerror=alert(1)>', '"></script><script>alert(1)</script>', "javascript:alert('x')"];
    for (const name of names) {
      const p = { ...projectWith(2), name };
      const back = decodeProjectLink(encodeProjectLink(p));
      expect(back.name).toBe(name);
      expect(back).toEqual(p);
    }
  });

  it('leaves out the history, and drops one a foreign link carries', () => {
    const p = { ...projectWith(2), history: { version: 1, entries: [1, 2, 3] } };
    const back = decodeProjectLink(encodeProjectLink(p));
    expect(back.history).toBeUndefined();
    const { history: _h, ...rest } = p;
    expect(back).toEqual(rest);
    const crafted = craft(JSON.stringify(p));
    expect(decodeProjectLink(crafted).history).toBeUndefined();
  });

  it('fits 1024 full-precision handles under the cap', () => {
    const p = projectWith(1024, 7);
    const link = encodeProjectLink(p);
    expect(link.length).toBeLessThanOrEqual(MAX_LINK_CHARS);
    expect(decodeProjectLink(`#p=${link}`)).toEqual(p);
  });

  it('refuses clearly to make a link that would be too long', () => {
    const r = rng(3);
    // An opaque section full of incompressible numbers: the schema takes it, the link cannot.
    const noise = Array.from({ length: 20000 }, () => r());
    const e = refusal(() => encodeProjectLink({ ...projectWith(1), texture: { noise } }));
    expect(e.problem).toBe('too-large');
    expect(e.message).toMatch(/too large for a link/);
  });

  it('refuses every flipped character as damaged, never as a different project', () => {
    const p = projectWith(8);
    const link = encodeProjectLink(p);
    const body = link.slice(LINK_PREFIX.length);
    const alphabet = 'ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789-_';
    let refused = 0;
    for (let i = 0; i < body.length; i++) {
      const c = body[i];
      const other = alphabet[(alphabet.indexOf(c) + 1 + (i % 63)) % 64];
      const tampered = LINK_PREFIX + body.slice(0, i) + other + body.slice(i + 1);
      let result: Project | LinkError;
      try { result = decodeProjectLink(tampered); } catch (e) { result = e as LinkError; }
      if (result instanceof LinkError) {
        expect(result.problem).toBe('damaged');
        expect(result.message).toMatch(/^This link is damaged \(/);
        refused++;
      } else {
        // Only the padding bits of the last character carry no data; anything else must not decode.
        expect(i).toBe(body.length - 1);
        expect(result).toEqual(p);
      }
    }
    expect(refused).toBeGreaterThanOrEqual(body.length - 1);
  });

  it('refuses truncated links as damaged', () => {
    const link = encodeProjectLink(projectWith(8));
    for (const keep of [link.length - 1, link.length - 2, link.length - 5, Math.floor(link.length / 2), LINK_PREFIX.length + 3, LINK_PREFIX.length]) {
      const e = refusal(() => decodeProjectLink(link.slice(0, keep)));
      expect(e.problem).toBe('damaged');
    }
  });

  it('refuses oversized input before decoding it', () => {
    const big = `${LINK_PREFIX}${'A'.repeat(MAX_LINK_CHARS + 10)}`;
    expect(refusal(() => decodeProjectLink(big)).problem).toBe('too-large');
    expect(refusal(() => decodeProjectLink(`#p=${'A'.repeat(5_000_000)}`)).message).toBe('This link is too large to be a Berann project link.');
  });

  it('refuses a zip bomb while inflating', () => {
    // 64 MiB of zeros deflate to ~65 kB, a payload that passes the length cap.
    const bomb = deflateSync(new Uint8Array(64 * 1024 * 1024), { level: 9 });
    const payload = new Uint8Array(bomb.length + 4);
    payload.set(bomb);
    const link = LINK_PREFIX + Buffer.from(payload).toString('base64url');
    expect(link.length).toBeLessThan(MAX_LINK_CHARS);
    const heapBefore = process.memoryUsage().arrayBuffers;
    const e = refusal(() => decodeProjectLink(link));
    expect(e.problem).toBe('too-large');
    // Far less than the 64 MiB a one-shot inflate would have allocated.
    expect(process.memoryUsage().arrayBuffers - heapBefore).toBeLessThan(16 * 1024 * 1024);
  });

  it('refuses garbage and other links as foreign', () => {
    for (const s of ['', '#', 'hello world', '#section-2', 'https://example.org/page#intro', '#q=abc&r=def', 'x1.AAAA', '{"format":"berann-project"}']) {
      const e = refusal(() => decodeProjectLink(s));
      expect(e.problem).toBe('foreign');
      expect(e.message).toBe('This link is not a Berann project link.');
    }
    expect(refusal(() => decodeProjectLink(`${LINK_PREFIX}<script>alert(1)</script>`)).problem).toBe('damaged');
    expect(refusal(() => decodeProjectLink(`${LINK_PREFIX}////`)).problem).toBe('damaged');
  });

  it('refuses valid payloads of foreign JSON, invalid projects and newer versions', () => {
    expect(refusal(() => decodeProjectLink(craft('{"type":"FeatureCollection","features":[]}'))).problem).toBe('foreign');
    expect(refusal(() => decodeProjectLink(craft('[1,2,3]'))).problem).toBe('foreign');
    expect(refusal(() => decodeProjectLink(craft('"berann"'))).problem).toBe('foreign');
    expect(refusal(() => decodeProjectLink(craft('{not json'))).message).toMatch(/damaged \(its content is not valid JSON\)/);

    const good = JSON.parse(JSON.stringify(projectWith(2)));
    const bad = { ...good, handles: [{ ...good.handles[0], to: [1, 'x', 3] }] };
    const e = refusal(() => decodeProjectLink(craft(JSON.stringify(bad))));
    expect(e.problem).toBe('damaged');
    expect(e.message).toMatch(/handles\[0\]\.to\[1\]/);
    const evil = { ...good, dem: { ...good.dem, source: 'javascript:alert(1)' } };
    expect(refusal(() => decodeProjectLink(craft(JSON.stringify(evil)))).message).toMatch(/dem\.source/);

    const newerProject = refusal(() => decodeProjectLink(craft(JSON.stringify({ ...good, version: 2 }))));
    expect(newerProject.problem).toBe('newer');
    expect(newerProject.message).toMatch(/^This link was made by a newer Berann/);
    const newerLink = refusal(() => decodeProjectLink(`b2.${encodeProjectLink(projectWith(1)).slice(3)}`));
    expect(newerLink.problem).toBe('newer');
    expect(newerLink.message).toMatch(/^This link was made by a newer Berann \(link version 2\)/);
  });

  it('says where the DEM of a link comes from', () => {
    const base = projectWith(1);
    const withSource = (source: string) => decodeProjectLink(encodeProjectLink({ ...base, dem: { ...base.dem, source } }));
    expect(linkedDem(withSource('sample:fuji'))).toEqual({ kind: 'sample', id: 'fuji', name: 'fuji_srtm1_cog.tif', sha256: SHA });
    expect(linkedDem(withSource('https://example.org/dem/a.tif?x=1'))).toEqual({ kind: 'https', url: 'https://example.org/dem/a.tif?x=1', name: 'fuji_srtm1_cog.tif', sha256: SHA });
    expect(linkedDem(withSource('file'))).toEqual({ kind: 'file', name: 'fuji_srtm1_cog.tif', sha256: SHA });
  });
});
