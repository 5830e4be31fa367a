/** File access for the CLI: reads with plain-sentence errors, and outputs that appear only when complete. */
import { readFileSync, realpathSync, statSync, writeFileSync, renameSync, rmSync, existsSync } from 'node:fs';
import { createHash } from 'node:crypto';
import { basename, dirname, extname, join, resolve } from 'node:path';
import { UsageError } from './args';

/** An error whose message is already the line to print after "berann: ". */
export class CliError extends Error {
  constructor(message: string) {
    super(message);
    this.name = 'CliError';
  }
}

/** Largest input file read at all (a DEM, project or texture); beyond this it is not something we can use. */
export const MAX_INPUT_BYTES = 2 * 1024 * 1024 * 1024 - 1;

function fsProblem(e: unknown): string {
  const code = (e as NodeJS.ErrnoException).code;
  switch (code) {
    case 'ENOENT': return 'no such file';
    case 'EACCES': case 'EPERM': return 'permission denied';
    case 'EISDIR': return 'is a directory, not a file';
    case 'ENOSPC': return 'no space left on the device';
    case 'EROFS': return 'the file system is read-only';
    case 'ENOTDIR': return 'a folder in the path is not a folder';
    default: return (e as Error).message ?? String(e);
  }
}

export function readInput(path: string): Uint8Array {
  try {
    const st = statSync(path);
    if (st.isDirectory()) throw new CliError(`${path}: is a directory, not a file`);
    if (st.size > MAX_INPUT_BYTES) throw new CliError(`${path}: too large (${st.size} bytes)`);
    const b = readFileSync(path);
    return new Uint8Array(b.buffer, b.byteOffset, b.byteLength);
  } catch (e) {
    if (e instanceof CliError) throw e;
    throw new CliError(`${path}: ${fsProblem(e)}`);
  }
}

export function readText(path: string): string {
  return new TextDecoder('utf-8').decode(readInput(path));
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
 *  and its name, so `link/x` and `real/x` are the same place when `link` is a symlink to `real`. */
function canonicalPath(p: string): string {
  try { return realpathSync(p); } catch { /* does not exist (or a dangling link): its folder, then */ }
  try { return join(realpathSync(dirname(resolve(p))), basename(p)); } catch { return resolve(p); }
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

/**
 * Refuses an extra output path (`--report`) that would overwrite an input or another output (sameFile against each
 * of `others`; an undefined path is skipped), or that is a directory. Called before any work is done.
 */
export function checkReportPath(report: string, others: readonly { role: string; path: string | undefined }[]): void {
  for (const { role, path } of others) {
    if (path !== undefined && sameFile(report, path)) {
      throw new UsageError(`export: --report ${report} is the ${role}; the report is never written over it`);
    }
  }
  if (existsSync(report) && statSync(report).isDirectory()) throw new UsageError(`export: --report ${report} is a directory, not a file`);
}

/** The .prj beside an ESRI ASCII grid (x.asc → x.prj or x.PRJ), or null. */
export function siblingPrj(demPath: string): string | null {
  const p = siblingPrjPath(demPath);
  return p === undefined ? null : readText(p);
}

/**
 * Writes `out` via `<out>.tmp-<pid>` in the same directory and a rename, so a failed or interrupted export never
 * leaves a partial file behind. The temporary file is removed on failure and on SIGINT/SIGTERM. `write` and
 * `commit()` are the two halves of `commit(bytes)`, so that several outputs can all be written before any of them
 * replaces its file.
 */
export class AtomicOutput {
  readonly tmp: string;
  private readonly onSignal: (sig: NodeJS.Signals) => void;

  constructor(readonly out: string) {
    this.tmp = join(dirname(out), `${basename(out)}.tmp-${process.pid}`);
    if (existsSync(out) && statSync(out).isDirectory()) throw new CliError(`${out}: is a directory, not a file`);
    if (!existsSync(dirname(out) || '.')) throw new CliError(`${out}: the folder ${dirname(out)} does not exist`);
    this.onSignal = (sig) => {
      this.discard();
      process.exit(sig === 'SIGINT' ? 130 : 143);
    };
    process.once('SIGINT', this.onSignal);
    process.once('SIGTERM', this.onSignal);
  }

  private written = false;

  /** Writes the temporary file; `out` is not touched yet. */
  write(bytes: Uint8Array): void {
    try {
      writeFileSync(this.tmp, bytes);
    } catch (e) {
      this.discard();
      throw new CliError(`${this.out}: ${fsProblem(e)}`);
    }
    this.written = true;
  }

  /** Writes `bytes` (when given) and renames the temporary file to `out`. */
  commit(bytes?: Uint8Array): void {
    if (bytes !== undefined) this.write(bytes);
    if (!this.written) throw new Error(`AtomicOutput: nothing written for ${this.out}`);
    try {
      renameSync(this.tmp, this.out);
    } catch (e) {
      this.discard();
      throw new CliError(`${this.out}: ${fsProblem(e)}`);
    }
    this.release();
  }

  discard(): void {
    try { rmSync(this.tmp, { force: true }); } catch { /* nothing to clean up */ }
    this.release();
  }

  private release(): void {
    process.removeListener('SIGINT', this.onSignal);
    process.removeListener('SIGTERM', this.onSignal);
  }
}
