/**
 * The HTTP side of reading a remote GeoTIFF: a geotiff.js client that bounds what a server can make us download, and
 * turns what servers answer (errors, web pages, ignored Range headers) into one sentence for the user.
 * geotiff.js's own client trusts the server: it keeps whatever body comes back, however long, and reports an HTML page
 * as "Invalid byte order value.".
 */
import { BaseClient, BaseResponse } from 'geotiff';
import { DemError } from '../dem';
import { fmtCount } from './common';
import { looksLikeHtml } from './html';

/** Most bytes read from one remote DEM, headers and blocks together: 1 GiB. */
export const MAX_REMOTE_BYTES = 2 ** 30;
/** A multipart answer to several ranges adds its part headers to the bytes asked for. */
const RESPONSE_SLACK = 64 * 1024;

/** Refuses an address Berann will not fetch: not http(s), or carrying a user name or password. */
export function checkRemoteAddress(url: string, name: string): URL {
  let u: URL;
  try {
    u = new URL(url);
  } catch {
    throw new DemError(`"${url}" is not a web address.`);
  }
  if (u.protocol !== 'https:' && u.protocol !== 'http:') throw new DemError(`${url} is not an http(s) address.`);
  if (u.username !== '' || u.password !== '') {
    // A link's author could otherwise make the reader's browser log in somewhere, or leak the password in the project.
    throw new DemError(`${name}: the address on ${u.host} contains a user name or password; Berann does not send credentials. Use an address without them.`);
  }
  return u;
}

/** The bytes a Range header asks for (a sum over its ranges), or null without one. */
function requestedBytes(headers: HeadersInit | undefined): number | null {
  const range = headers ? new Headers(headers).get('range') : null;
  if (!range) return null;
  let n = 0;
  for (const m of range.matchAll(/(\d+)-(\d+)/g)) n += Number(m[2]) - Number(m[1]) + 1;
  return n;
}

class BoundedResponse extends BaseResponse {
  constructor(private readonly client: BoundedClient, private readonly res: Response, private readonly limit: number) {
    super();
  }

  override get status(): number {
    return this.res.status;
  }

  override getHeader(name: string): string | undefined {
    return this.res.headers.get(name) ?? undefined;
  }

  /** The body, read chunk by chunk so that an over-long answer is cut off rather than kept. */
  override async getData(): Promise<ArrayBuffer> {
    const reader = this.res.body?.getReader();
    if (!reader) return new ArrayBuffer(0);
    const parts: Uint8Array[] = [];
    let n = 0;
    for (;;) {
      const { done, value } = await reader.read();
      if (done) break;
      n += value.byteLength;
      if (n > this.limit) {
        void reader.cancel().catch(() => undefined);
        throw new DemError(`${this.client.name}: the server at ${this.client.host} sent more data than was asked for; Berann stopped reading it.`);
      }
      this.client.count(value.byteLength, reader);
      parts.push(value);
    }
    const out = new Uint8Array(n);
    let at = 0;
    for (const p of parts) { out.set(p, at); at += p.byteLength; }
    if (this.client.firstBytes === null && /^bytes 0-/.test(this.res.headers.get('content-range') ?? '')) {
      this.client.firstBytes = out.subarray(0, 512);
      if (looksLikeHtml(out)) throw this.client.webPage();
    }
    return out.buffer;
  }
}

/** A fetch client for geotiff.js that never sends credentials and counts every byte against MAX_REMOTE_BYTES. */
export class BoundedClient extends BaseClient {
  readonly host: string;
  /** The file's size, from the servers' Content-Range; null until known. */
  fileSize: number | null = null;
  /** The first bytes of the file, once fetched (a web page is told by them). */
  firstBytes: Uint8Array | null = null;
  private received = 0;

  constructor(url: URL, readonly name: string, readonly maxBytes = MAX_REMOTE_BYTES) {
    super(url.href);
    this.host = url.host;
  }

  webPage(): DemError {
    return new DemError(`${this.name}: this address returned a web page, not a GeoTIFF (${this.url}); link to the .tif file itself, not to a page about it.`);
  }

  count(bytes: number, reader: ReadableStreamDefaultReader<Uint8Array>): void {
    this.received += bytes;
    if (this.received > this.maxBytes) {
      void reader.cancel().catch(() => undefined);
      throw this.tooMuch();
    }
  }

  /**
   * Why a fetch failed, in one sentence each: offline; a host that answers but does not let other sites read the file
   * (CORS: a fetch in no-cors mode then gets an opaque answer, which it cannot when the host is unreachable); or no
   * answer at all. Fetch reports all three as the same TypeError.
   */
  private async unreachable(e: unknown): Promise<DemError> {
    const nav = (globalThis as { navigator?: { onLine?: boolean } }).navigator;
    if (nav?.onLine === false) {
      return new DemError(`You are offline: ${this.name} on ${this.host} can be read once the connection is back.`);
    }
    if (typeof (globalThis as { document?: unknown; WorkerGlobalScope?: unknown }).document !== 'undefined'
      || typeof (globalThis as { WorkerGlobalScope?: unknown }).WorkerGlobalScope !== 'undefined') {
      try {
        await fetch(this.url, { mode: 'no-cors', method: 'HEAD', credentials: 'omit', referrerPolicy: 'no-referrer' });
        return new DemError(`${this.host} answered, but does not let other web sites read ${this.name} (it sends no CORS header): download the file and open it with Open DEM, or ask the host to allow cross-origin reading.`);
      } catch { /* no answer at all: below */ }
    }
    const why = e instanceof Error && e.message && !/^(failed to fetch|fetch failed|load failed|networkerror)/i.test(e.message) ? ` (${e.message})` : '';
    return new DemError(`${this.name} could not be fetched: ${this.host} did not answer${why}. Check the address and your connection.`);
  }

  tooMuch(): DemError {
    return new DemError(`${this.name} needs more than ${fmtBytes(this.maxBytes)} downloaded from ${this.host}, Berann's limit for a remote DEM; download the file, or make a Cloud-Optimized GeoTIFF with overviews (gdal_translate -of COG).`);
  }

  override async request({ headers, signal }: RequestInit = {}): Promise<BaseResponse> {
    let res: Response;
    try {
      res = await fetch(this.url, { headers, signal, credentials: 'omit', referrerPolicy: 'no-referrer' });
    } catch (e) {
      if (signal?.aborted) throw e;
      throw await this.unreachable(e);
    }
    const type = res.headers.get('content-type') ?? '';
    if (!res.ok) {
      void res.body?.cancel().catch(() => undefined);
      throw new DemError(`${this.name} could not be fetched: the server at ${this.host} answered HTTP ${res.status}${res.statusText ? ` (${res.statusText})` : ''}.`);
    }
    if (/^\s*text\/html\b/i.test(type)) {
      void res.body?.cancel().catch(() => undefined);
      throw this.webPage();
    }
    const asked = requestedBytes(headers);
    if (res.status !== 206 && asked !== null) {
      // The whole file instead of the part asked for: geotiff.js would refuse it anyway, after downloading it all.
      const head = await firstChunk(res);
      if (head && looksLikeHtml(head)) throw this.webPage();
      throw new DemError(`${this.name}: the server at ${this.host} does not answer range requests, so Berann cannot read only the parts it needs; download the file and open it with "Open DEM".`);
    }
    const total = /\/(\d+)\s*$/.exec(res.headers.get('content-range') ?? '')?.[1];
    if (total !== undefined) this.fileSize = Number(total);
    return new BoundedResponse(this, res, (asked ?? this.maxBytes) + RESPONSE_SLACK);
  }
}

function fmtBytes(n: number): string {
  return n >= 2 ** 20 ? `${fmtCount(n / 2 ** 20)} MiB` : `${fmtCount(n)} bytes`;
}

async function firstChunk(res: Response): Promise<Uint8Array | null> {
  const reader = res.body?.getReader();
  if (!reader) return null;
  try {
    const { value } = await reader.read();
    return value ?? null;
  } catch {
    return null;
  } finally {
    void reader.cancel().catch(() => undefined);
  }
}
