/** File access for the CLI: reads with plain-sentence errors, and outputs that appear only when complete. */
import { readFileSync, statSync, writeFileSync, renameSync, rmSync, existsSync } from 'node:fs';
import { createHash } from 'node:crypto';
import { basename, dirname, extname, join } from 'node:path';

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

/** The path of the .prj beside an ESRI ASCII grid (x.asc → x.prj or x.PRJ) when there is one. */
export function siblingPrjPath(demPath: string): string | undefined {
  if (extname(demPath).toLowerCase() !== '.asc') return undefined;
  const stem = demPath.slice(0, -extname(demPath).length);
  return [`${stem}.prj`, `${stem}.PRJ`].find((p) => existsSync(p));
}

/** The .prj beside an ESRI ASCII grid (x.asc → x.prj or x.PRJ), or null. */
export function siblingPrj(demPath: string): string | null {
  const p = siblingPrjPath(demPath);
  return p === undefined ? null : readText(p);
}

/**
 * Writes `out` via `<out>.tmp-<pid>` in the same directory and a rename, so a failed or interrupted export never
 * leaves a partial file behind. The temporary file is removed on failure and on SIGINT/SIGTERM.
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

  commit(bytes: Uint8Array): void {
    try {
      writeFileSync(this.tmp, bytes);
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
