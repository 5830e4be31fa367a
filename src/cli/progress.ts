/** Progress on stderr, so stdout stays clean for --json and pipes. On a terminal a stage's percentage updates in
 *  place; elsewhere (a log file, a pipe) each stage is one line, with a mark at every quarter the stage reports. */

export interface Progress {
  /** Starts a stage: "reading fuji.tif…". */
  stage(text: string): void;
  /** The current stage's fraction done, 0…1. */
  fraction(f: number): void;
  /** Ends the progress display (before printing a result or an error). */
  done(): void;
}

import { printable } from './terminal';

/** A stage running longer than this (ms) shows how long it has left, estimated from its pace so far. */
export const ETA_AFTER_MS = 3000;

/** "about 40 s left", "about 3 min 20 s left", "about 1 h 05 min left". */
export function etaText(ms: number): string {
  const s = Math.max(1, Math.round(ms / 1000));
  if (s < 60) return `about ${s} s left`;
  if (s < 3600) return `about ${Math.floor(s / 60)} min ${String(s % 60).padStart(2, '0')} s left`;
  return `about ${Math.floor(s / 3600)} h ${String(Math.floor((s % 3600) / 60)).padStart(2, '0')} min left`;
}

export function createProgress(quiet: boolean, stream: Pick<NodeJS.WriteStream, 'write' | 'isTTY'> = process.stderr,
  now: () => number = () => performance.now()): Progress {
  if (quiet) return { stage() {}, fraction() {}, done() {} };
  const tty = stream.isTTY === true;
  let current = '';
  let lastPct = -1;
  let open = false;
  let started = 0;
  // The time left at fraction f, once the stage has run ETA_AFTER_MS: its pace so far, extrapolated.
  const eta = (f: number) => {
    const elapsed = now() - started;
    return elapsed >= ETA_AFTER_MS && f >= 0.01 && f < 1 ? ` (${etaText((elapsed * (1 - f)) / f)})` : '';
  };
  const end = () => {
    if (open) stream.write('\n');
    open = false;
  };
  return {
    stage(text) {
      end();
      // File names reach the stage lines; the only control characters written are the display's own.
      current = printable(text);
      lastPct = -1;
      started = now();
      stream.write(tty ? `\r\x1b[K${current}` : current);
      open = true;
    },
    fraction(f) {
      if (!current) return;
      const pct = Math.floor(Math.min(1, Math.max(0, f)) * 100);
      if (tty) {
        if (pct === lastPct) return;
        lastPct = pct;
        stream.write(`\r\x1b[K${current} ${pct}%${eta(f)}`);
      } else {
        // Quarters only, and not 0%: a log keeps a few marks rather than a hundred.
        const q = Math.floor(pct / 25) * 25;
        if (q === 0 || q <= lastPct) return;
        lastPct = q;
        stream.write(` ${q}%${eta(f)}`);
      }
    },
    done() {
      end();
      current = '';
    },
  };
}
