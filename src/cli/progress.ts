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

export function createProgress(quiet: boolean, stream: NodeJS.WriteStream = process.stderr): Progress {
  if (quiet) return { stage() {}, fraction() {}, done() {} };
  const tty = stream.isTTY === true;
  let current = '';
  let lastPct = -1;
  let open = false;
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
      stream.write(tty ? `\r\x1b[K${current}` : current);
      open = true;
    },
    fraction(f) {
      if (!current) return;
      const pct = Math.floor(Math.min(1, Math.max(0, f)) * 100);
      if (tty) {
        if (pct === lastPct) return;
        lastPct = pct;
        stream.write(`\r\x1b[K${current} ${pct}%`);
      } else {
        // Quarters only, and not 0%: a log keeps a few marks rather than a hundred.
        const q = Math.floor(pct / 25) * 25;
        if (q === 0 || q <= lastPct) return;
        lastPct = q;
        stream.write(` ${q}%`);
      }
    },
    done() {
      end();
      current = '';
    },
  };
}
