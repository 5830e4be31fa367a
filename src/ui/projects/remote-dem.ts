/**
 * A remote DEM's fingerprint for its project: the SHA-256 of its bytes when the file is small enough to keep in
 * memory, else a SHA-256 of its identity (address, size, version tag) so that a multi-gigabyte COG is never
 * downloaded whole just to be hashed; the reader still fetches only the blocks it needs (docs/links.md).
 */
import { matchesSha256, sha256Hex } from '../../core/sha256';

/** Largest remote DEM read whole (to hash it, or to open a link's DEM in one request). */
export const MAX_WHOLE_REMOTE_BYTES = 64 * 1024 * 1024;

/** What the server says about the file before it is read. */
export interface RemoteProbe {
  /** Content-Length of a HEAD, when the server sent one the page may read. */
  size?: number;
  /** ETag, else Last-Modified: changes when the file does. ETag is readable only where the host exposes it. */
  version?: string;
}

export type RemoteFingerprint =
  /** Read whole: `sha256` is that of the bytes, as for a local file. */
  | { kind: 'whole'; sha256: string; bytes: ArrayBuffer; size: number }
  /** Too large (or of unknown size): `sha256` is identitySha256(url, probe), not that of the bytes. */
  | { kind: 'identity'; sha256: string; size?: number; version?: string };

/** Requests for a DEM send no cookies and no referrer: the host learns only that someone reads the file. */
const QUIET: RequestInit = { credentials: 'omit', referrerPolicy: 'no-referrer' };

export async function probeRemoteDem(url: string, fetcher: typeof fetch = fetch): Promise<RemoteProbe> {
  try {
    const res = await fetcher(url, { ...QUIET, method: 'HEAD' });
    if (!res.ok) return {};
    const len = res.headers.get('content-length');
    const size = len !== null && /^\d+$/.test(len.trim()) ? Number(len) : undefined;
    const tag = res.headers.get('etag') ?? res.headers.get('last-modified') ?? undefined;
    // Kept only as the project may store it (dem.remote.version: printable, at most 256 characters).
    const version = tag !== undefined && /^[\x20-\x7e]{1,256}$/.test(tag) ? tag : undefined;
    return { size: size !== undefined && Number.isSafeInteger(size) ? size : undefined, version };
  } catch {
    return {}; // HEAD refused or blocked: read by ranges only, and identify the file by its address
  }
}

/** The identity of a remote file too large to hash: same address, size and version tag, same fingerprint. */
export function identitySha256(url: string, probe: RemoteProbe): Promise<string> {
  return sha256Hex(new TextEncoder().encode(`berann-remote-dem\n${url}\n${probe.size ?? ''}\n${probe.version ?? ''}`));
}

/**
 * The whole file, or null once more than `limit` bytes arrive (a server may send more than its Content-Length
 * said, or compress): the download is cancelled there, so at most `limit` bytes are ever held.
 */
export async function fetchWhole(url: string, limit: number, fetcher: typeof fetch = fetch): Promise<ArrayBuffer | null> {
  const res = await fetcher(url, QUIET);
  if (!res.ok) throw new Error(`HTTP ${res.status}`);
  if (!res.body) {
    const b = await res.arrayBuffer();
    return b.byteLength <= limit ? b : null;
  }
  const reader = res.body.getReader();
  const chunks: Uint8Array[] = [];
  let total = 0;
  for (;;) {
    const { done, value } = await reader.read();
    if (done) break;
    total += value.byteLength;
    if (total > limit) { await reader.cancel().catch(() => undefined); return null; }
    chunks.push(value);
  }
  const out = new Uint8Array(total);
  let o = 0;
  for (const c of chunks) { out.set(c, o); o += c.byteLength; }
  return out.buffer;
}

/** The fingerprint of a remote DEM, downloading it whole only when the HEAD says it is at most `limit` bytes. */
export async function fingerprintRemoteDem(url: string, opts: { limit?: number; fetcher?: typeof fetch } = {}): Promise<RemoteFingerprint> {
  const limit = opts.limit ?? MAX_WHOLE_REMOTE_BYTES;
  const fetcher = opts.fetcher ?? fetch;
  const probe = await probeRemoteDem(url, fetcher);
  if (probe.size !== undefined && probe.size <= limit) {
    const bytes = await fetchWhole(url, limit, fetcher).catch(() => null);
    if (bytes) return { kind: 'whole', sha256: await sha256Hex(bytes), bytes, size: bytes.byteLength };
  }
  return { kind: 'identity', sha256: await identitySha256(url, probe), ...probe };
}

/**
 * A link's remote DEM, after the user agreed to fetch it: read whole when small (one download, which then opens
 * from memory) and checked against the link's dem.sha256; a big one is left to the reader's range requests and
 * compared by identity. `note` is a sentence for the page when the file is not the one the link was made with.
 */
export async function linkedRemoteDem(
  url: string, expectedSha256: string, label: { name: string; host: string }, opts: { limit?: number; fetcher?: typeof fetch } = {},
): Promise<{ bytes?: ArrayBuffer; note: string | null }> {
  const print = await fingerprintRemoteDem(url, opts);
  if (print.kind === 'whole') {
    const same = await matchesSha256(print.bytes, expectedSha256);
    return {
      bytes: print.bytes,
      note: same ? null : `${label.name} on ${label.host} differs from the DEM this link was made with (its SHA-256 does not match): it may have changed since; handles may be misplaced.`,
    };
  }
  if (print.sha256 === expectedSha256) return { note: null };
  const mib = Math.round((opts.limit ?? MAX_WHOLE_REMOTE_BYTES) / 1024 ** 2);
  const why = print.size === undefined ? 'its host does not say its size, so it is not read whole to check it' : `it is too large to read whole to check it (over ${mib} MiB)`;
  return { note: `${label.name} on ${label.host} could not be checked against this link (${why}), and it is not known to be the same file: handles may be misplaced.` };
}
