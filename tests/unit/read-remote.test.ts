/**
 * A remote DEM is downloaded once (issue #12): a file of at most 64 MiB is fetched whole, each byte once, read from
 * memory and returned with its bytes, which the project then hashes instead of fetching it again; a bigger one is
 * read by range requests and returned without bytes. Served by a local HTTP server answering Range with 206.
 */
import './readers/worker-shim';
import { afterAll, beforeAll, beforeEach, describe, expect, it } from 'vitest';
import http from 'node:http';
import type { AddressInfo } from 'node:net';
import { readDem } from '../../src/core/readers';
import { readRemoteDem } from '../../src/ui/workers/read-remote';
import { bytesOf } from './readers/data';

const cog = bytesOf('samples/fuji_srtm1_cog.tif');
const page = new TextEncoder().encode('<!doctype html><html><head><title>Fuji DEM</title></head><body>Download</body></html>');
const notTiff = new Uint8Array(4096).fill(7);

/** Each answered GET: the range it held. */
let served: Array<{ path: string; start: number; end: number }> = [];
/** How many GETs /changing.tif has had: its second answer is another (longer) file. */
let changing = 0;

function answer(res: http.ServerResponse, range: string | undefined, path: string, bytes: Uint8Array, type = 'image/tiff'): void {
  const m = /bytes=(\d+)-(\d*)/.exec(range ?? '');
  if (!m) {
    served.push({ path, start: 0, end: bytes.length - 1 });
    res.writeHead(200, { 'content-type': type, 'content-length': bytes.length }).end(Buffer.from(bytes));
    return;
  }
  const start = Number(m[1]), end = Math.min(bytes.length - 1, m[2] ? Number(m[2]) : bytes.length - 1);
  served.push({ path, start, end });
  const body = bytes.subarray(start, end + 1);
  res.writeHead(206, { 'content-type': type, 'content-range': `bytes ${start}-${end}/${bytes.length}`, 'content-length': body.length });
  res.end(Buffer.from(body));
}

let server: http.Server;
let base = '';
beforeAll(async () => {
  server = http.createServer((req, res) => {
    const range = req.headers.range;
    switch (req.url) {
      case '/fuji.tif': return answer(res, range, req.url, cog);
      case '/changing.tif': {
        changing++;
        const grown = new Uint8Array(cog.length + 1000);
        grown.set(cog);
        return answer(res, range, req.url, changing === 2 ? grown : cog);
      }
      case '/page.tif': return answer(res, range, req.url, page, 'application/octet-stream');
      case '/noise.tif': return answer(res, range, req.url, notTiff);
      default: res.writeHead(404).end();
    }
  });
  // Node's fetch reuses idle connections; a slow test must not find one the server has just closed.
  server.keepAliveTimeout = 120_000;
  await new Promise<void>((ok) => server.listen(0, '127.0.0.1', ok));
  base = `http://127.0.0.1:${(server.address() as AddressInfo).port}`;
});
afterAll(() => new Promise<void>((ok) => server.close(() => ok())));
beforeEach(() => { served = []; changing = 0; });

/** Bytes sent for `path`, and whether any byte was sent twice. */
function transferred(path: string): { bytes: number; overlap: boolean } {
  const got = served.filter((s) => s.path === path).sort((a, b) => a.start - b.start);
  let bytes = 0, overlap = false;
  got.forEach((s, i) => { bytes += s.end - s.start + 1; if (i > 0 && s.start <= got[i - 1].end) overlap = true; });
  return { bytes, overlap };
}

describe('readRemoteDem', () => {
  it('fetches a file of at most 64 MiB whole, each byte once, and returns its bytes with the DEM', async () => {
    const fractions: number[] = [];
    const read = await readRemoteDem(`${base}/fuji.tif`, 'fuji.tif', (f) => fractions.push(f));
    expect(transferred('/fuji.tif')).toEqual({ bytes: cog.length, overlap: false });
    expect(served.filter((s) => s.path === '/fuji.tif')).toHaveLength(2); // the first block, then the rest
    expect(read.bytes).toBeInstanceOf(ArrayBuffer);
    expect(Buffer.from(read.bytes!).equals(Buffer.from(cog))).toBe(true);
    // The same DEM as read from the file's bytes.
    const local = await readDem(cog, { name: 'fuji.tif' });
    expect([read.dem.width, read.dem.height]).toEqual([local.width, local.height]);
    expect(read.dem.georef).toEqual(local.georef);
    expect(Buffer.from(read.dem.elevations.buffer).equals(Buffer.from(local.elevations.buffer))).toBe(true);
    // The download shows on the progress bar, then the decoding.
    expect(fractions.some((f) => f > 0 && f < 0.5)).toBe(true);
    expect(fractions.at(-1)).toBe(1);
  });

  it('reads a file over the limit by range requests, and returns no bytes', async () => {
    const read = await readRemoteDem(`${base}/fuji.tif`, 'fuji.tif', undefined, { wholeLimit: cog.length - 1 });
    expect(read.bytes).toBeUndefined();
    expect(read.dem.width).toBe((await readDem(cog, { name: 'fuji.tif' })).width);
    expect(served.every((s) => s.end - s.start + 1 <= 1024 * 1024)).toBe(true); // blocks, never the file whole
  });

  it('falls back to range requests when the file changes between its first block and the rest', async () => {
    const read = await readRemoteDem(`${base}/changing.tif`, 'changing.tif');
    expect(read.bytes).toBeUndefined();
    expect(read.dem.width).toBeGreaterThan(0);
  });

  it('keeps remote.ts\'s sentences: a web page, a file that is no TIFF, an address with a password', async () => {
    await expect(readRemoteDem(`${base}/page.tif`, 'page.tif')).rejects.toThrow(/^page\.tif: this address returned a web page, not a GeoTIFF/);
    await expect(readRemoteDem(`${base}/noise.tif`, 'noise.tif')).rejects.toThrow(/^noise\.tif could not be opened as a GeoTIFF over the network/);
    expect(transferred('/noise.tif').bytes).toBe(notTiff.length); // not fetched on past its first block
    await expect(readRemoteDem('https://me:secret@dem.example.org/a.tif', 'a.tif')).rejects.toThrow(/contains a user name or password; Berann does not send credentials/);
  });
});
