/** File access for the CLI: reads with plain-sentence errors, and outputs that appear only when complete. */
import {
  closeSync, constants, existsSync, fchmodSync, fchownSync, fstatSync, fsyncSync, lstatSync, openSync, readSync, readlinkSync,
  realpathSync, renameSync, rmSync, statSync, writeSync, type Stats,
} from 'node:fs';
import { createHash, randomBytes } from 'node:crypto';
import { basename, dirname, extname, join, resolve } from 'node:path';
import { MAX_PROJECT_CHARS } from '../core/project';
import { UsageError } from './args';
import { guardTemporary, holdSignals, releaseTemporary } from './interrupt';

/** An error whose message is already the line to print after "berann: ". */
export class CliError extends Error {
  constructor(message: string) {
    super(message);
    this.name = 'CliError';
  }
}

/** Largest input file read at all (a DEM, project or texture); beyond this it is not something we can use. */
export const MAX_INPUT_BYTES = 2 * 1024 * 1024 * 1024 - 1;
/** Largest project file read: a text of MAX_PROJECT_CHARS UTF-16 units is at most 3 bytes a unit in UTF-8, so this
 *  never refuses a project parseProject would take; parseProject then checks the characters. */
export const MAX_PROJECT_BYTES = 3 * MAX_PROJECT_CHARS;
/** Largest .prj read: a WKT is a few kB. */
export const MAX_PRJ_BYTES = 1024 * 1024;

function fsProblem(e: unknown): string {
  const code = (e as NodeJS.ErrnoException).code;
  switch (code) {
    case 'ENOENT': return 'no such file';
    case 'EACCES': case 'EPERM': return 'permission denied';
    case 'EISDIR': return 'is a directory, not a file';
    case 'ENOSPC': return 'no space left on the device';
    case 'EROFS': return 'the file system is read-only';
    case 'ENOTDIR': return 'a folder in the path is not a folder';
    case 'ENXIO': return 'not a regular file (a socket or a device); give the file itself';
    case 'ELOOP': return 'too many levels of symbolic links';
    default: return (e as Error).message ?? String(e);
  }
}

function kindOf(st: Stats): string {
  if (st.isDirectory()) return 'a directory';
  if (st.isFIFO()) return 'a pipe (FIFO)';
  if (st.isCharacterDevice() || st.isBlockDevice()) return 'a device';
  if (st.isSocket()) return 'a socket';
  return 'not a regular file';
}

/**
 * Reads a regular file of at most `limit` bytes. Opened without blocking (a FIFO would wait for a writer), checked
 * with fstat before anything is read (/dev/zero, a pipe or a device never end), and read in bounded steps, since
 * the size fstat gives can be 0 (files in /proc) or grow while being read.
 */
function readRegular(path: string, limit: number, what: string): Uint8Array {
  let fd: number;
  try {
    fd = openSync(path, constants.O_RDONLY | (constants.O_NONBLOCK ?? 0) | (constants.O_NOCTTY ?? 0));
  } catch (e) {
    throw new CliError(`${path}: ${fsProblem(e)}`);
  }
  try {
    const st = fstatSync(fd);
    if (st.isDirectory()) throw new CliError(`${path}: is a directory, not a file`);
    if (!st.isFile()) throw new CliError(`${path}: is ${kindOf(st)}, not a regular file; a ${what} must be a file`);
    const tooLarge = (size: number, more = '') => new CliError(`${path}: too large for a ${what} (${size.toLocaleString('en-US')} bytes${more}; at most ${limit.toLocaleString('en-US')})`);
    if (st.size > limit) throw tooLarge(st.size);
    // The size fstat gives, exactly (readers may use the whole ArrayBuffer), then whatever follows in bounded steps.
    const buf = new Uint8Array(st.size);
    let n = 0;
    while (n < buf.length) {
      const got = readSync(fd, buf, n, buf.length - n, null);
      if (got === 0) break;
      n += got;
    }
    if (n < buf.length) return buf.slice(0, n);
    const more: Uint8Array[] = [];
    for (let total = n; ;) {
      const chunk = new Uint8Array(65536);
      const got = readSync(fd, chunk, 0, chunk.length, null);
      if (got === 0) break;
      total += got;
      if (total > limit) throw tooLarge(total, ' or more');
      more.push(chunk.subarray(0, got));
    }
    if (more.length === 0) return buf;
    const all = new Uint8Array(n + more.reduce((sum, c) => sum + c.length, 0));
    all.set(buf);
    let at = n;
    for (const c of more) { all.set(c, at); at += c.length; }
    return all;
  } catch (e) {
    if (e instanceof CliError) throw e;
    throw new CliError(`${path}: ${fsProblem(e)}`);
  } finally {
    closeSync(fd);
  }
}

/** A DEM or texture: a regular file of at most MAX_INPUT_BYTES. */
export function readInput(path: string, what = 'DEM or image'): Uint8Array {
  return readRegular(path, MAX_INPUT_BYTES, what);
}

/** A text file (a .prj) of at most `limit` bytes, as UTF-8. */
export function readText(path: string, limit = MAX_PRJ_BYTES, what = '.prj file'): string {
  return new TextDecoder('utf-8').decode(readRegular(path, limit, what));
}

/** A project file's text, its size checked while reading and before decoding (MAX_PROJECT_BYTES). */
export function readProjectText(path: string): string {
  return readText(path, MAX_PROJECT_BYTES, 'project file');
}

export function sha256Hex(bytes: Uint8Array): string {
  return createHash('sha256').update(bytes).digest('hex');
}

/** The names a .prj beside an ESRI ASCII grid can have (x.asc → x.prj, x.PRJ), whether or not they exist; none for
 *  another format. */
export function siblingPrjNames(demPath: string): string[] {
  if (extname(demPath).toLowerCase() !== '.asc') return [];
  const stem = demPath.slice(0, -extname(demPath).length);
  return [`${stem}.prj`, `${stem}.PRJ`];
}

/** The path of the .prj beside an ESRI ASCII grid (x.asc → x.prj or x.PRJ) when there is one. */
export function siblingPrjPath(demPath: string): string | undefined {
  return siblingPrjNames(demPath).find((p) => existsSync(p));
}

/** Where a path leads: the real path of a file that exists; for one that does not (yet), the real path of its folder
 *  and its name, so `link/x` and `real/x` are the same place when `link` is a symlink to `real`. A dangling symlink
 *  leads where it points: writing to it would create that file. */
function canonicalPath(p: string): string {
  let cur = resolve(p);
  // 40 hops, as the kernel's own limit on a chain of links.
  for (let hop = 0; hop < 40; hop++) {
    try { return realpathSync(cur); } catch { /* does not exist, or a dangling link */ }
    let target: string;
    try { target = readlinkSync(cur); } catch { break; }
    cur = resolve(dirname(cur), target);
  }
  try { return join(realpathSync(dirname(cur)), basename(cur)); } catch { return cur; }
}

/** Whether a and b are the same file: by device and inode when both exist (so a hard link or a symlink is caught),
 *  else by where their paths lead (canonicalPath). */
export function sameFile(a: string, b: string): boolean {
  if (existsSync(a) && existsSync(b)) {
    try {
      const sa = statSync(a), sb = statSync(b);
      return sa.dev === sb.dev && sa.ino === sb.ino;
    } catch { /* fall back to the paths */ }
  }
  return canonicalPath(a) === canonicalPath(b);
}

/** The files an export reads, by role, for the checks that no output is written over one of them. */
export type NamedPaths = readonly { role: string; path: string | undefined }[];

function checkNotInput(option: string, path: string, what: string, inputs: NamedPaths): void {
  for (const { role, path: other } of inputs) {
    if (other !== undefined && sameFile(path, other)) {
      throw new UsageError(`export: ${option} ${path} is the ${role}; the ${what} is never written over it`);
    }
  }
  if (existsSync(path) && statSync(path).isDirectory()) throw new UsageError(`export: ${option} ${path} is a directory, not a file`);
}

/**
 * Refuses an extra output path (`--report`) that would overwrite an input or another output (sameFile against each
 * of `others`; an undefined path is skipped), or that is a directory. Called before any work is done.
 */
export function checkReportPath(report: string, others: NamedPaths): void {
  checkNotInput('--report', report, 'report', others);
}

/**
 * Refuses an `--out` that is one of the inputs (the DEM, the project, the texture, a .prj beside the DEM): the same
 * file by device and inode, through any symlink, hard link or `./`, or a dangling symlink to where one would be.
 * Called before any work is done; an unrelated existing file is replaced (AtomicOutput).
 */
export function checkOutputPath(out: string, inputs: NamedPaths): void {
  checkNotInput('--out', out, 'export', inputs);
}

/** The .prj beside an ESRI ASCII grid (x.asc → x.prj or x.PRJ), or null. */
export function siblingPrj(demPath: string): string | null {
  const p = siblingPrjPath(demPath);
  return p === undefined ? null : readText(p);
}

/** Bytes written between two yields to the event loop, so a signal is handled within milliseconds. */
const WRITE_CHUNK = 4 * 1024 * 1024;
const yieldToSignals = () => new Promise<void>((resolve) => setImmediate(resolve));

/**
 * Creates `path` exclusively (O_CREAT | O_EXCL | O_NOFOLLOW): fails with EEXIST when anything is there, a planted
 * symlink included, so nothing is ever written through a link or over a file someone else made.
 */
export function openExclusive(path: string, mode: number): number {
  return openSync(path, constants.O_WRONLY | constants.O_CREAT | constants.O_EXCL | (constants.O_NOFOLLOW ?? 0), mode);
}

/**
 * Writes `out` via a temporary file in the same folder and a rename, so a failed or interrupted export never leaves
 * a partial file, and an existing `out` is replaced atomically: it holds either its old bytes or the new ones, and
 * keeps its permissions (and its owner where allowed). If `out` is a symlink, the link itself is replaced by the
 * new file; the file it pointed to is not touched.
 *
 * The temporary file has a random name (`<out>.tmp-<12 hex digits>`), is created exclusively (openExclusive) and
 * removed on failure, on exit and on SIGINT/SIGTERM/SIGHUP (interrupt.ts). `write` and `commit()` are the two
 * halves of `commit(bytes)`, so that several outputs can all be written before any of them replaces its file.
 */
export class AtomicOutput {
  private tmpPath: string | null = null;
  private fd: number | null = null;
  /** The existing file's permissions and owner, applied to the new one. */
  private readonly keep: { mode: number; uid: number; gid: number } | null;
  private written = false;

  constructor(readonly out: string) {
    let st: Stats | null = null;
    try { st = statSync(out); } catch { /* a new file (or a dangling link, replaced like any link) */ }
    if (st?.isDirectory()) throw new CliError(`${out}: is a directory, not a file`);
    if (st && !st.isFile()) throw new CliError(`${out}: is ${kindOf(st)}; the export is written to regular files only`);
    if (!existsSync(dirname(out) || '.')) throw new CliError(`${out}: the folder ${dirname(out)} does not exist`);
    // The kept mode is that of the file --out names; a symlink's own mode means nothing.
    this.keep = st && !lstatSync(out).isSymbolicLink() ? { mode: st.mode & 0o777, uid: st.uid, gid: st.gid } : null;
  }

  /** The temporary file's path once it exists, else null. */
  get tmp(): string | null { return this.tmpPath; }

  /** Creates the temporary file: a fresh random name until one is free (a name taken by anything is skipped). */
  open(): void {
    if (this.fd !== null) return;
    // The signal handlers are on before the file exists (interrupt.ts holdSignals), so that no signal between its
    // creation and its registration leaves it behind.
    const release = holdSignals();
    try { this.create(); } finally { release(); }
  }

  private create(): void {
    for (let attempt = 0; ; attempt++) {
      const candidate = join(dirname(this.out), `${basename(this.out)}.tmp-${randomBytes(6).toString('hex')}`);
      try {
        // Private while being written; given the final permissions in finish().
        this.fd = openExclusive(candidate, this.keep ? 0o600 : 0o666);
      } catch (e) {
        if ((e as NodeJS.ErrnoException).code === 'EEXIST' && attempt < 16) continue;
        throw new CliError(`${this.out}: ${fsProblem(e)}`);
      }
      this.tmpPath = candidate;
      // Registered only once it exists and is ours: cleaning up must never remove a file someone else made.
      guardTemporary(candidate);
      return;
    }
  }

  /** Appends to the temporary file. */
  append(bytes: Uint8Array): void {
    if (this.fd === null) this.open();
    try {
      for (let off = 0; off < bytes.length;) off += writeSync(this.fd!, bytes, off, bytes.length - off);
    } catch (e) {
      this.discard();
      throw new CliError(`${this.out}: ${fsProblem(e)}`);
    }
  }

  /** Gives the temporary file the kept permissions, flushes it to the disk and closes it. */
  finish(): void {
    if (this.fd === null) this.open();
    const fd = this.fd!;
    try {
      if (this.keep) {
        try { fchownSync(fd, this.keep.uid, this.keep.gid); } catch { /* not allowed: ours, then */ }
        fchmodSync(fd, this.keep.mode);
      }
      fsyncSync(fd);
      closeSync(fd);
      this.fd = null;
    } catch (e) {
      this.discard();
      throw new CliError(`${this.out}: ${fsProblem(e)}`);
    }
    this.written = true;
  }

  /** Writes the temporary file in chunks, yielding between them so that a signal stops the export promptly; `out`
   *  is not touched yet. */
  async write(bytes: Uint8Array): Promise<void> {
    this.open();
    for (let off = 0; off < bytes.length; off += WRITE_CHUNK) {
      this.append(bytes.subarray(off, Math.min(bytes.length, off + WRITE_CHUNK)));
      await yieldToSignals();
    }
    this.finish();
  }

  /** Renames the temporary file to `out`. */
  commit(): void {
    if (!this.written || this.tmpPath === null) throw new Error(`AtomicOutput: nothing written for ${this.out}`);
    try {
      renameSync(this.tmpPath, this.out);
    } catch (e) {
      this.discard();
      throw new CliError(`${this.out}: ${fsProblem(e)}`);
    }
    releaseTemporary(this.tmpPath);
    this.tmpPath = null;
  }

  /** Removes the temporary file, if any. */
  discard(): void {
    if (this.fd !== null) {
      try { closeSync(this.fd); } catch { /* already closed */ }
      this.fd = null;
    }
    if (this.tmpPath === null) return;
    try { rmSync(this.tmpPath, { force: true }); } catch { /* nothing to clean up */ }
    releaseTemporary(this.tmpPath);
    this.tmpPath = null;
  }
}
