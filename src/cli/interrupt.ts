/**
 * SIGINT, SIGTERM and SIGHUP stop an export at once and leave no temporary file.
 *
 * A JavaScript signal handler runs only when the event loop is free, and reading, deforming, bending and encoding a
 * DEM are long synchronous stretches: with a handler installed for the whole run, a signal would wait for the
 * stage to end (minutes for a big decode). So no handler is installed while there is nothing to clean up: the
 * signal's default action ends the process at once, in any stage. Handlers exist only while a temporary output
 * file does or is being created (AtomicOutput in files.ts), and that stretch is written in chunks that yield to the event loop, so the
 * handler runs promptly, removes the files synchronously and exits with 128 + the signal's number.
 */
import { rmSync } from 'node:fs';
import { constants } from 'node:os';

export const STOP_SIGNALS = ['SIGINT', 'SIGTERM', 'SIGHUP'] as const;

const temporaries = new Set<string>();

function removeAll(): void {
  for (const p of temporaries) {
    try { rmSync(p, { force: true }); } catch { /* already gone, or the folder went away */ }
  }
  temporaries.clear();
}

function onSignal(sig: NodeJS.Signals): void {
  removeAll();
  process.exit(128 + (constants.signals[sig] ?? 1));
}

// Any other way out (an uncaught error, process.exit) removes them too; 'exit' listeners must be synchronous.
process.on('exit', removeAll);

/** Open holds (holdSignals): the handlers stay while a temporary file is being created, before it is registered. */
let holds = 0;
let installed = false;

function update(): void {
  const want = holds > 0 || temporaries.size > 0;
  if (want === installed) return;
  for (const s of STOP_SIGNALS) { if (want) process.on(s, onSignal); else process.removeListener(s, onSignal); }
  installed = want;
}

/**
 * The handlers on while a temporary file is being created: between its creation and its registration
 * (guardTemporary) a signal's default action would end the process and leave the file. A signal in that moment
 * exits with 128 + its number and removes what is registered (nothing yet, or the file once registered).
 * Returns the release.
 */
export function holdSignals(): () => void {
  holds++;
  update();
  let done = false;
  return () => { if (!done) { done = true; holds--; update(); } };
}

/** Registers a temporary file that now exists; the first one installs the signal handlers. */
export function guardTemporary(path: string): void {
  temporaries.add(path);
  update();
}

/** Forgets a temporary file (renamed into place or removed); the last one restores the signals' default action. */
export function releaseTemporary(path: string): void {
  if (!temporaries.delete(path)) return;
  update();
}
