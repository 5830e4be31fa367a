/**
 * Remote DEMs in links and typed addresses (issue #10, items 6, 7 and 14): credentials are refused, intranet hosts
 * are recognised for the consent dialog, a malformed % escape gives a name instead of "URI malformed", and a remote
 * DEM is downloaded whole only when its HEAD says it is small, and then checked against the link's SHA-256.
 */
import { describe, expect, it, vi } from 'vitest';
import { createHash } from 'node:crypto';
import { LinkError, linkedDem, linkedDemAddress } from '../../src/core/project/link';
import { fileNameOfUrl, isIntranetHost } from '../../src/core/project/remote-dem';
import { parseProject } from '../../src/core/project';
import { DemError } from '../../src/core/dem';
import { fingerprintRemoteDem, identitySha256, linkedRemoteDem, MAX_WHOLE_REMOTE_BYTES } from '../../src/ui/projects/remote-dem';

const SHA = 'a'.repeat(64);
const withSource = (source: string) => parseProject({
  format: 'berann-project', version: 1, dem: { name: 'dem.tif', sha256: SHA, source },
  deformation: { method: 'idw', exponent: 2, alpha: 1, influenceRadius: null }, handles: [],
});

describe('link DEM addresses', () => {
  it('refuses a user name or password in the DEM address, naming the host but not the secret', () => {
    for (const url of ['https://user:secret@dem.example.org/a.tif', 'https://user@dem.example.org/a.tif', 'https://:secret@dem.example.org/a.tif']) {
      let err: unknown;
      try { linkedDem(withSource(url)); } catch (e) { err = e; }
      expect(err).toBeInstanceOf(LinkError);
      expect((err as LinkError).problem).toBe('unsafe');
      expect((err as LinkError).message).toContain('dem.example.org');
      expect((err as LinkError).message).toMatch(/user name or password/);
      expect((err as LinkError).message).not.toContain('secret');
    }
    expect(linkedDem(withSource('https://dem.example.org/a.tif')).kind).toBe('https');
  });

  it('names the host and file for the consent dialog, and flags hosts on the reader\'s own network', () => {
    expect(linkedDemAddress('https://dem.example.org:8443/cogs/fuji%20cog.tif?x=1')).toEqual({
      url: 'https://dem.example.org:8443/cogs/fuji%20cog.tif?x=1', host: 'dem.example.org:8443', fileName: 'fuji cog.tif', intranet: false,
    });
    const intranet = ['localhost', 'a.localhost', '127.0.0.1', '127.8.9.1', '10.0.0.1', '192.168.1.20', '172.16.0.1', '172.31.255.1',
      '169.254.1.1', '0.0.0.0', '[::1]', '[fd00::1]', '[fe80::1]', '[::ffff:127.0.0.1]', 'nas.local', 'intranet', '2130706433', '0x7f.1'];
    for (const h of intranet) expect(linkedDemAddress(`https://${h}/x.tif`).intranet, h).toBe(true);
    for (const h of ['dem.example.org', '8.8.8.8', '172.32.0.1', '192.169.0.1', '[2001:db8::1]', 'localhost.example.org']) {
      expect(linkedDemAddress(`https://${h}/x.tif`).intranet, h).toBe(false);
    }
    expect(isIntranetHost('LOCALHOST.')).toBe(true);
  });

  it('gives a malformed % escape back as written, for links and for Open URL, instead of "URI malformed"', async () => {
    expect(fileNameOfUrl(new URL('https://h.example/%E0%A4%A.tif'))).toBe('%E0%A4%A.tif');
    expect(linkedDemAddress('https://h.example/d/%ZZ.tif').fileName).toBe('%ZZ.tif');
    vi.stubGlobal('location', { href: 'http://127.0.0.1:4173/' });
    try {
      const { urlRequest } = await import('../../src/ui/loading');
      expect(urlRequest('https://h.example/%E0%A4%A.tif')).toMatchObject({ kind: 'url', name: '%E0%A4%A.tif' });
      expect(() => urlRequest('https://me:pw@h.example/a.tif')).toThrow(DemError);
      expect(() => urlRequest('https://me:pw@h.example/a.tif')).toThrow(/user name or password/);
    } finally {
      vi.unstubAllGlobals();
    }
  });
});

/** A fake host: answers HEAD with `declared` (or the real size) and GET with the bytes, counting what it sends. */
function host(bytes: Uint8Array, opts: { declared?: number | null; etag?: string } = {}) {
  const log = { heads: 0, gets: 0, sent: 0 };
  const fetcher = (async (_url: string, init?: RequestInit) => {
    const headers: Record<string, string> = {};
    if (opts.etag) headers.etag = opts.etag;
    if (init?.method === 'HEAD') {
      log.heads++;
      if (opts.declared !== null) headers['content-length'] = String(opts.declared ?? bytes.length);
      return new Response(null, { status: 200, headers });
    }
    log.gets++;
    let at = 0;
    const body = new ReadableStream<Uint8Array>({
      pull(c) {
        if (at >= bytes.length) { c.close(); return; }
        const chunk = bytes.subarray(at, at + 65536);
        at += chunk.length;
        log.sent += chunk.length;
        c.enqueue(chunk);
      },
    });
    return new Response(body, { status: 200, headers });
  }) as typeof fetch;
  return { fetcher, log };
}

const sha = (b: Uint8Array) => createHash('sha256').update(b).digest('hex');

describe('remote DEM fingerprints', () => {
  it('states its limit: 64 MiB', () => expect(MAX_WHOLE_REMOTE_BYTES).toBe(64 * 1024 * 1024));

  it('hashes the bytes of a small file, downloaded once', async () => {
    const bytes = new Uint8Array(300_000).map((_, i) => i * 7);
    const { fetcher, log } = host(bytes);
    const print = await fingerprintRemoteDem('https://h.example/a.tif', { fetcher });
    expect(print.kind).toBe('whole');
    expect(print.sha256).toBe(sha(bytes));
    expect(log).toEqual({ heads: 1, gets: 1, sent: bytes.length });
  });

  it('never downloads a file larger than the limit: it is identified by address, size and ETag', async () => {
    const { fetcher, log } = host(new Uint8Array(10), { declared: 3 * 1024 ** 3, etag: '"v1"' });
    const print = await fingerprintRemoteDem('https://h.example/big.tif', { fetcher });
    expect(log.gets).toBe(0);
    expect(print).toEqual({ kind: 'identity', size: 3 * 1024 ** 3, version: '"v1"', sha256: await identitySha256('https://h.example/big.tif', { size: 3 * 1024 ** 3, version: '"v1"' }) });
    // Another version of the file is another fingerprint.
    const other = await fingerprintRemoteDem('https://h.example/big.tif', { fetcher: host(new Uint8Array(10), { declared: 3 * 1024 ** 3, etag: '"v2"' }).fetcher });
    expect(other.sha256).not.toBe(print.sha256);
  });

  it('does not download a file of unknown size, and stops a download that outgrows what HEAD said', async () => {
    const unknown = host(new Uint8Array(1000), { declared: null });
    expect((await fingerprintRemoteDem('https://h.example/u.tif', { fetcher: unknown.fetcher })).kind).toBe('identity');
    expect(unknown.log.gets).toBe(0);
    const liar = host(new Uint8Array(1_000_000), { declared: 100 });
    const print = await fingerprintRemoteDem('https://h.example/l.tif', { fetcher: liar.fetcher, limit: 200_000 });
    expect(print.kind).toBe('identity');
    // The stream may have queued a chunk or two ahead of the reader; nothing like the 1 MB body.
    expect(liar.log.sent).toBeLessThanOrEqual(200_000 + 3 * 65536);
  });

  it('checks a link\'s dem.sha256 when the file is read whole, with a note naming the file and host on a mismatch', async () => {
    const bytes = new Uint8Array(5000).fill(3);
    const ok = await linkedRemoteDem('https://h.example/a.tif', sha(bytes), { name: 'a.tif', host: 'h.example' }, { fetcher: host(bytes).fetcher });
    expect(ok.note).toBeNull();
    expect(new Uint8Array(ok.bytes!)).toEqual(bytes);
    const bad = await linkedRemoteDem('https://h.example/a.tif', SHA, { name: 'a.tif', host: 'h.example' }, { fetcher: host(bytes).fetcher });
    expect(bad.bytes).toBeDefined();
    expect(bad.note).toMatch(/a\.tif on h\.example differs from the DEM this link was made with/);
    const big = await linkedRemoteDem('https://h.example/b.tif', SHA, { name: 'b.tif', host: 'h.example' }, { fetcher: host(bytes, { declared: 1e12 }).fetcher });
    expect(big.bytes).toBeUndefined();
    expect(big.note).toMatch(/could not be checked/);
  });
});
