/** Progress on stderr, so stdout stays clean for --json and pipes. On a terminal a stage's percentage updates in
 *  place; elsewhere each stage is one line. */

export interface Progress {
  /** Starts a stage: "reading fuji.tif…". */
  stage(text: string): void;
  /** The current stage's fraction done, 0…1. */
  fraction(f: number): void;
  /** Ends the progress display (before printing a result or an error). */
  done(): void;
}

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
      current = text;
      lastPct = -1;
      if (tty) { stream.write(`\r\x1b[K${text}`); open = true; }
      else stream.write(`${text}\n`);
    },
    fraction(f) {
      if (!tty || !current) return;
      const pct = Math.floor(Math.min(1, Math.max(0, f)) * 100);
      if (pct === lastPct) return;
      lastPct = pct;
      stream.write(`\r\x1b[K${current} ${pct}%`);
      open = true;
    },
    done() {
      end();
      current = '';
    },
  };
}
