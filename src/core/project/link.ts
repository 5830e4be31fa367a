/**
 * Shareable project links (docs/links.md): a project without its history, as compact JSON, raw-deflated, followed by
 * a CRC-32 of the JSON and written in base64url behind a versioned prefix, so it fits in a URL fragment
 * (`#p=b1.…`). A fragment never reaches a server, so a link shares a project without uploading anything.
 *
 * A link is untrusted input. Decoding never evaluates anything: it caps the text, caps the inflated size while
 * inflating (a zip bomb stops after a few hundred kilobytes of output), checks the checksum, then validates the
 * JSON against the project schema. Every refusal is a LinkError with a sentence the page can show as text.
 */
import { Inflate, deflateSync } from 'fflate';
import { PROJECT_FORMAT, PROJECT_VERSION, ProjectError, parseProject, serializeProject, type Project } from './index';
import { remoteDemAddress, type RemoteDemAddress } from './remote-dem';
// CRC-32 because raw deflate has no checksum of its own and a flipped character can still inflate.
import { crc32 } from '../crc32';

/** Version of the link encoding (not of the project format, which the JSON carries itself). */
export const LINK_VERSION = 1;
export const LINK_PREFIX = `b${LINK_VERSION}.`;
/** The fragment key: `#p=<payload>`. */
export const LINK_PARAM = 'p';
/** Longest fragment accepted or produced; below the ~2 MB URL limit of browsers and far below what messengers
 *  mangle less often. A 1024-handle project takes about 60 000 characters. */
export const MAX_LINK_CHARS = 100_000;
/** Most bytes a link may inflate to; a v1 project of 1024 handles is ~200 kB of JSON. */
export const MAX_LINK_INFLATED_BYTES = 2 * 1024 * 1024;

/** Input fed to the inflater per step. Deflate expands at most ~1032:1, so one step yields at most ~1 MiB before
 *  the size check runs again. */
const INFLATE_STEP = 1024;

/** `unsafe`: the link is readable but asks for something Berann does not do for a link (credentials in its DEM
 *  address). */
export type LinkProblem = 'damaged' | 'too-large' | 'foreign' | 'newer' | 'unsafe';

/** A link we refuse. `message` is a plain sentence for the user; `problem` lets the page choose how to react. */
export class LinkError extends Error {
  readonly problem: LinkProblem;
  constructor(problem: LinkProblem, message: string) {
    super(message);
    this.name = 'LinkError';
    this.problem = problem;
  }
}

const damaged = (why: string) => new LinkError('damaged', `This link is damaged (${why}). Ask for the link again, or copy all of it.`);
const tooLarge = () => new LinkError('too-large', 'This link is too large to be a Berann project link.');
const foreign = () => new LinkError('foreign', 'This link is not a Berann project link.');
const newer = (v: number) => new LinkError('newer', `This link was made by a newer Berann (link version ${v}); this version reads version ${LINK_VERSION}. Update Berann to open it.`);

// ---- base64url without padding (RFC 4648 §5): safe in a fragment without percent-encoding.
const B64 = 'ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789-_';
const B64_INDEX = (() => {
  const t = new Int16Array(128).fill(-1);
  for (let i = 0; i < B64.length; i++) t[B64.charCodeAt(i)] = i;
  return t;
})();

function toBase64url(bytes: Uint8Array): string {
  let s = '';
  let i = 0;
  for (; i + 2 < bytes.length; i += 3) {
    const n = (bytes[i] << 16) | (bytes[i + 1] << 8) | bytes[i + 2];
    s += B64[n >> 18] + B64[(n >> 12) & 63] + B64[(n >> 6) & 63] + B64[n & 63];
  }
  const rest = bytes.length - i;
  if (rest === 1) {
    const n = bytes[i] << 16;
    s += B64[n >> 18] + B64[(n >> 12) & 63];
  } else if (rest === 2) {
    const n = (bytes[i] << 16) | (bytes[i + 1] << 8);
    s += B64[n >> 18] + B64[(n >> 12) & 63] + B64[(n >> 6) & 63];
  }
  return s;
}

function fromBase64url(s: string): Uint8Array {
  if (s.length % 4 === 1) throw damaged('it is cut short');
  const out = new Uint8Array(Math.floor((s.length * 3) / 4));
  let o = 0;
  let acc = 0;
  let bits = 0;
  for (let i = 0; i < s.length; i++) {
    const c = s.charCodeAt(i);
    const v = c < 128 ? B64_INDEX[c] : -1;
    if (v < 0) throw damaged(`unexpected character at position ${i + 1}`);
    acc = ((acc << 6) | v) & 0xffffff;
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out[o++] = (acc >> bits) & 0xff;
    }
  }
  return out.subarray(0, o);
}

// ---- bounded inflation
class InflatedTooLarge extends Error {}

function inflateCapped(data: Uint8Array, cap: number): Uint8Array {
  const chunks: Uint8Array[] = [];
  let total = 0;
  let ended = false;
  const inflater = new Inflate((chunk, final) => {
    total += chunk.length;
    if (total > cap) throw new InflatedTooLarge();
    // fflate reuses its window buffer, so keep a copy.
    chunks.push(chunk.slice());
    if (final) ended = true;
  });
  try {
    for (let i = 0; i < data.length; i += INFLATE_STEP) {
      const end = Math.min(i + INFLATE_STEP, data.length);
      inflater.push(data.subarray(i, end), end === data.length);
    }
    if (data.length === 0) inflater.push(new Uint8Array(0), true);
  } catch (e) {
    if (e instanceof InflatedTooLarge) throw tooLarge();
    const msg = e instanceof Error ? e.message : '';
    throw damaged(/EOF/i.test(msg) ? 'it is cut short' : 'its compressed data is corrupt');
  }
  if (!ended) throw damaged('it is cut short');
  const out = new Uint8Array(total);
  let o = 0;
  for (const c of chunks) { out.set(c, o); o += c.length; }
  return out;
}

/** The state a link carries: the project without its undo history (links share a result, not how it was made,
 *  and the history would make most links too long). */
function linkState(p: Project): Project {
  const { history: _history, ...rest } = p;
  return rest;
}

/**
 * The fragment payload for a project, `b1.<base64url>`, without `#` or `p=` (see projectUrl). The project is
 * validated first. Throws LinkError('too-large') when the result would exceed MAX_LINK_CHARS, so a link that is
 * produced can always be opened; the page should then offer the project file instead.
 */
export function encodeProjectLink(p: Project): string {
  // serializeProject validates and fixes the key order; re-stringifying drops its indentation.
  const json = JSON.stringify(JSON.parse(serializeProject(linkState(p))));
  const raw = new TextEncoder().encode(json);
  if (raw.length > MAX_LINK_INFLATED_BYTES) throw new LinkError('too-large', 'This project is too large for a link; download the project file to share it.');
  const deflated = deflateSync(raw, { level: 9, mem: 8 });
  const payload = new Uint8Array(deflated.length + 4);
  payload.set(deflated);
  new DataView(payload.buffer).setUint32(deflated.length, crc32(raw));
  const text = LINK_PREFIX + toBase64url(payload);
  if (text.length + LINK_PARAM.length + 2 > MAX_LINK_CHARS) {
    throw new LinkError('too-large', `This project is too large for a link (${text.length} characters; at most ${MAX_LINK_CHARS}); download the project file to share it.`);
  }
  return text;
}

/** The payload inside whatever the user has: a whole URL, `#p=…`, `p=…` or the bare payload. */
function payloadOf(input: string): string {
  let s = input.trim();
  const hash = s.indexOf('#');
  if (hash >= 0) s = s.slice(hash + 1);
  if (/^[A-Za-z][A-Za-z0-9_]*=/.test(s)) {
    // Other keys may sit beside ours (`#p=…&x=…`); base64url has no `&`, `=`, `+` or `%`, so this split is exact.
    const entry = s.split('&').find((kv) => kv.startsWith(`${LINK_PARAM}=`));
    if (entry === undefined) throw foreign();
    s = entry.slice(LINK_PARAM.length + 1);
  }
  return s;
}

/**
 * The project a link carries. Accepts the fragment with or without `#` and `p=`, or a whole URL. Throws LinkError:
 * "This link is damaged (…)", "… too large …", "… not a Berann project link", "… made by a newer Berann …". Never
 * touches storage, so a bad link cannot harm saved projects.
 */
export function decodeProjectLink(fragment: string): Project {
  if (typeof fragment !== 'string') throw foreign();
  // Checked before any other work, so an enormous paste costs nothing.
  if (fragment.length > MAX_LINK_CHARS + 4096) throw tooLarge();
  const s = payloadOf(fragment);
  if (s.length > MAX_LINK_CHARS) throw tooLarge();
  const m = /^b(\d{1,6})\./.exec(s);
  if (!m) throw foreign();
  const version = Number(m[1]);
  if (version > LINK_VERSION) throw newer(version);
  if (version !== LINK_VERSION) throw damaged(`unknown link version ${version}`);
  const bytes = fromBase64url(s.slice(m[0].length));
  if (bytes.length < 5) throw damaged('it is cut short');
  const raw = inflateCapped(bytes.subarray(0, bytes.length - 4), MAX_LINK_INFLATED_BYTES);
  const stored = new DataView(bytes.buffer, bytes.byteOffset + bytes.length - 4, 4).getUint32(0);
  if (crc32(raw) !== stored) throw damaged('its checksum does not match');
  let value: unknown;
  try {
    value = JSON.parse(new TextDecoder('utf-8', { fatal: true }).decode(raw));
  } catch {
    throw damaged('its content is not valid JSON');
  }
  if (typeof value !== 'object' || value === null || Array.isArray(value)) throw foreign();
  const v = value as Record<string, unknown>;
  if (v.format !== PROJECT_FORMAT) throw foreign();
  if (typeof v.version === 'number' && Number.isInteger(v.version) && v.version > PROJECT_VERSION) {
    throw new LinkError('newer', `This link was made by a newer Berann (project format version ${v.version}); this version reads version ${PROJECT_VERSION}. Update Berann to open it.`);
  }
  delete v.history;
  try {
    return parseProject(v);
  } catch (e) {
    if (e instanceof ProjectError) throw damaged(e.message);
    throw e;
  }
}

/** Where the page gets the DEM of an opened link. Whatever the kind, the bytes it gets whole are checked with
 *  matchesSha256(bytes, sha256) (src/core/sha256.ts) before the handles are shown on them. */
export type LinkedDem =
  | { kind: 'sample'; id: string; name: string; sha256: string }
  /** A remote file: nothing is fetched before the user, told its host (remoteDemAddress), agrees (docs/links.md). */
  | { kind: 'https'; url: string; name: string; sha256: string }
  /** A local file: look it up in browser storage by sha256, else ask the user for the file called `name`. */
  | { kind: 'file'; name: string; sha256: string };

/** Where a link's DEM comes from. Throws LinkError('unsafe') for an address with a user name or password, which the
 *  schema's https check lets through. */
export function linkedDem(p: Project): LinkedDem {
  const { name, sha256, source } = p.dem;
  if (source.startsWith('sample:')) return { kind: 'sample', id: source.slice('sample:'.length), name, sha256 };
  if (source.startsWith('https://')) {
    linkedDemAddress(source);
    return { kind: 'https', url: source, name, sha256 };
  }
  return { kind: 'file', name, sha256 };
}

/** What the page tells the user before a link's remote DEM is fetched; LinkError('unsafe') for credentials. */
export function linkedDemAddress(url: string): RemoteDemAddress {
  return remoteDemAddress(url, (sentence) => new LinkError('unsafe', `This link cannot be opened: ${sentence.charAt(0).toLowerCase()}${sentence.slice(1)}`));
}

/** `base` with its fragment replaced by the project's link (`…#p=b1.…`). */
export function projectUrl(base: string, p: Project): string {
  const u = new URL(base);
  u.hash = `${LINK_PARAM}=${encodeProjectLink(p)}`;
  return u.toString();
}
