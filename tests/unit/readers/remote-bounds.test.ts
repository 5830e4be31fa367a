/** What a server can make the remote GeoTIFF reader do: no credentials sent, bounded downloads, plain sentences. */
import './worker-shim';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import http from 'node:http';
import type { AddressInfo } from 'node:net';
import { deflateSync } from 'node:zlib';
import { readGeoTiffUrl } from '../../../src/core/readers';
import { DemError } from '../../../src/core/dem';
import { bytesOf } from './data';
import { tiledTiff } from './tiff-builder';

const cog = bytesOf('samples/fuji_srtm1_cog.tif');
const html = new TextEncoder().encode('<!doctype html><html><head><title>Fuji DEM</title></head><body><a href="fuji.tif">Download</a></body></html>');
const bomb = tiledTiff({
  width: 20_000, height: 20_000, tileWidth: 4000, tileHeight: 4000, bitsPerSample: 16, compression: 8,
  blobs: [deflateSync(new Uint8Array(4000 * 4000 * 2), { level: 9 })], tiles: new Array(25).fill(0),
});
// 25 distinct tiles of 4000² int16 (32 MB raw each) declaring 60 MB each: 1.5 GB to download, in a file of 1.6 GB.
const GREEDY_SIZE = 1_600_000_000;
function greedyTable(): Uint8Array {
  // The builder's table for 25 tiles, pointed at far-apart 60 MB ranges of the (virtual, zero-filled) file.
  const t = tiledTiff({
    width: 20_000, height: 20_000, tileWidth: 4000, tileHeight: 4000, bitsPerSample: 16, compression: 8,
    blobs: [new Uint8Array(1)], tiles: new Array(25).fill(0),
  });
  const dv = new DataView(t.buffer);
  const offsetsAt = 8 + 2 + 12 * 12 + 4, countsAt = offsetsAt + 100;
  for (let i = 0; i < 25; i++) {
    dv.setUint32(offsetsAt + 4 * i, 1_000_000 + i * 60_000_000, true);
    dv.setUint32(countsAt + 4 * i, 60_000_000, true);
  }
  return t;
}
const greedy = greedyTable();
// One 4 × 4 tile (32 bytes of cells) declaring 50 MB, in a (virtual) file of 100 MB.
const fat = tiledTiff({ width: 4, height: 4, tileWidth: 4, tileHeight: 4, bitsPerSample: 16, compression: 8, blobs: [new Uint8Array(8)], tiles: [0], declaredCounts: { 0: 50_000_000 } });

/** Serves `bytes` as a file of `size` bytes (zeros beyond), answering Range requests with 206. */
function serveRanges(res: http.ServerResponse, range: string | undefined, bytes: Uint8Array, size = bytes.length, type = 'image/tiff'): void {
  const m = /bytes=(\d+)-(\d*)/.exec(range ?? '');
  if (!m) { res.writeHead(200, { 'content-type': type, 'content-length': bytes.length }).end(Buffer.from(bytes)); return; }
  const start = Number(m[1]), end = Math.min(size - 1, m[2] ? Number(m[2]) : size - 1);
  const body = new Uint8Array(end - start + 1);
  if (start < bytes.length) body.set(bytes.subarray(start, Math.min(bytes.length, end + 1)));
  res.writeHead(206, { 'content-type': type, 'content-range': `bytes ${start}-${end}/${size}`, 'content-length': body.length });
  res.end(Buffer.from(body));
}

describe('readGeoTiffUrl: bounds and plain answers', () => {
  let server: http.Server;
  let base = '';
  let hostPort = '';
  const requests: string[] = [];
  let served = 0;
  beforeAll(async () => {
    server = http.createServer((req, res) => {
      requests.push(`${req.url} ${req.headers.authorization ?? ''} ${req.headers.cookie ?? ''}`.trim());
      const range = req.headers.range;
      res.on('finish', () => { served += Number(res.getHeader('content-length') ?? 0); });
      switch (req.url) {
        case '/fuji.tif': return serveRanges(res, range, cog);
        case '/page.tif': res.writeHead(200, { 'content-type': 'text/html; charset=utf-8' }).end(Buffer.from(html)); return;
        case '/renamed.tif': return serveRanges(res, range, html, html.length, 'application/octet-stream');
        case '/bomb.tif': return serveRanges(res, range, bomb);
        case '/greedy.tif': return serveRanges(res, range, greedy, GREEDY_SIZE);
        case '/fat.tif': return serveRanges(res, range, fat, 100_000_000);
        case '/flood.tif': {
          // Answers every range with 206 but sends the whole file and 4 MB more.
          const m = /bytes=(\d+)-(\d+)/.exec(range ?? '');
          const start = Number(m?.[1] ?? 0);
          const body = new Uint8Array(cog.length - start + 4_000_000);
          body.set(cog.subarray(start));
          res.writeHead(206, { 'content-type': 'image/tiff', 'content-range': `bytes ${start}-${m?.[2]}/${cog.length}` });
          res.end(Buffer.from(body));
          return;
        }
        default: res.writeHead(404).end();
      }
    });
    await new Promise<void>((ok) => server.listen(0, '127.0.0.1', ok));
    hostPort = `127.0.0.1:${(server.address() as AddressInfo).port}`;
    base = `http://${hostPort}`;
  });
  afterAll(() => new Promise<void>((ok) => server.close(() => ok())));

  async function refusal(url: string, opts: { name?: string; maxBytes?: number } = {}): Promise<string> {
    const err = await readGeoTiffUrl(url, opts).then(() => null, (e: unknown) => e);
    expect(err, `${url} should be refused`).toBeInstanceOf(DemError);
    return (err as DemError).message;
  }

  it('refuses an address with a user name or password before any request', async () => {
    requests.length = 0;
    const msg = await refusal(`http://carto:secret@${hostPort}/fuji.tif`);
    expect(msg).toBe(`fuji.tif: the address on ${hostPort} contains a user name or password; Berann does not send credentials. Use an address without them.`);
    expect(requests).toEqual([]);
  });

  it('says that an address returned a web page, not a GeoTIFF (text/html, or HTML bytes under another type)', async () => {
    expect(await refusal(`${base}/page.tif`)).toMatch(/^page\.tif: this address returned a web page, not a GeoTIFF/);
    const msg = await refusal(`${base}/renamed.tif`);
    expect(msg).toMatch(/^renamed\.tif: this address returned a web page, not a GeoTIFF/);
    expect(msg).not.toMatch(/byte order/);
  });

  it('names the HTTP status of a missing file', async () => {
    expect(await refusal(`${base}/gone.tif`)).toBe(`gone.tif could not be fetched: the server at ${hostPort} answered HTTP 404 (Not Found).`);
  });

  it('refuses a remote tile bomb after reading only its header', async () => {
    served = 0;
    expect(await refusal(`${base}/bomb.tif`)).toMatch(/^bomb\.tif is corrupt or deliberately malformed: its data blocks 1 and 2 point at the same bytes/);
    expect(served).toBeLessThan(10_000);
  });

  it('refuses a block larger than its cells can need, without downloading it', async () => {
    served = 0;
    expect(await refusal(`${base}/fat.tif`)).toMatch(/^fat\.tif is corrupt: data block 1 declares 50,000,000 bytes, where a block of its size needs at most 65,600/);
    expect(served).toBeLessThan(10_000);
  });

  it('refuses a DEM whose blocks add up to more than 1 GiB, before downloading them', async () => {
    served = 0;
    expect(await refusal(`${base}/greedy.tif`)).toMatch(/^greedy\.tif needs more than 1,024 MiB downloaded from 127\.0\.0\.1:\d+, Berann's limit for a remote DEM/);
    expect(served).toBeLessThan(10_000);
  });

  it('stops counting at maxBytes: the Fuji COG in full needs more than 100 kB, and reads within the default bound', async () => {
    expect(await refusal(`${base}/fuji.tif`, { maxBytes: 100_000 })).toMatch(/^fuji\.tif needs more than 100,000 bytes downloaded/);
    requests.length = 0;
    const dem = await readGeoTiffUrl(`${base}/fuji.tif`, { maxCells: 200_000 });
    expect([dem.width, dem.height]).toEqual([428, 356]);
    expect(requests.length).toBeGreaterThan(0);
  });

  it('cuts off a server that sends more than was asked for', async () => {
    served = 0;
    expect(await refusal(`${base}/flood.tif`)).toMatch(/^flood\.tif: the server at 127\.0\.0\.1:\d+ sent more data than was asked for/);
  });
});
