/**
 * Undo/redo as a list of whole states (snapshots), not of inverse operations: a project's editable state (handles,
 * parameters, view) is small and immutable in the app, so a snapshot is a reference and undo can never drift from
 * what was really shown. A drag is one step: begin() … update() … commit(). The list serialises to a plain JSON
 * object, so it is saved with the project (the project's reserved `history` section) and in browser storage.
 *
 * States are kept by reference: never mutate a state after handing it over. A state is never `undefined`.
 */

export const HISTORY_FORMAT = 'berann-history';
export const HISTORY_VERSION = 1;
/** Steps kept by default; the oldest are dropped beyond this. */
export const DEFAULT_HISTORY_CAP = 200;
/** Default budget of toJSON: a project file stays well below the 16 Mi characters a project may have. */
export const DEFAULT_HISTORY_JSON_CHARS = 4 * 1024 * 1024;
const MAX_LABEL_LENGTH = 200;

export interface HistoryOptions<S> {
  /** Most undo steps kept (default 200). */
  cap?: number;
  /** Whether two states are the same edit-wise (default: deep equality of plain data). A gesture that ends where
   *  it started, or a push of an unchanged state, records no step. */
  equals?: (a: S, b: S) => boolean;
}

/** The serialised form: `states[index]` is the present; `labels[k]` names the step from `states[k-1]` to `states[k]`
 *  (`labels[0]` is unused and empty). */
export interface HistoryJSON<S = unknown> {
  format: typeof HISTORY_FORMAT;
  version: typeof HISTORY_VERSION;
  index: number;
  labels: string[];
  states: S[];
  [extra: string]: unknown;
}

/** Deep equality of JSON-like data (numbers compared with Object.is, so -0 and NaN behave predictably). */
export function plainEquals(a: unknown, b: unknown): boolean {
  if (Object.is(a, b)) return true;
  if (typeof a !== 'object' || typeof b !== 'object' || a === null || b === null) return false;
  if (Array.isArray(a) !== Array.isArray(b)) return false;
  if (Array.isArray(a)) {
    const bb = b as unknown[];
    if (a.length !== bb.length) return false;
    for (let i = 0; i < a.length; i++) if (!plainEquals(a[i], bb[i])) return false;
    return true;
  }
  const ka = Object.keys(a).filter((k) => (a as Record<string, unknown>)[k] !== undefined);
  const kb = Object.keys(b).filter((k) => (b as Record<string, unknown>)[k] !== undefined);
  if (ka.length !== kb.length) return false;
  for (const k of ka) if (!plainEquals((a as Record<string, unknown>)[k], (b as Record<string, unknown>)[k])) return false;
  return true;
}

export class History<S> {
  private states: S[];
  private labels: string[];
  private index = 0;
  private readonly cap: number;
  private readonly equals: (a: S, b: S) => boolean;
  private gesture: { label: string; draft: S | undefined } | null = null;

  constructor(initial: S, options: HistoryOptions<S> = {}) {
    this.cap = Math.max(1, Math.floor(options.cap ?? DEFAULT_HISTORY_CAP));
    this.equals = options.equals ?? plainEquals;
    this.states = [initial];
    this.labels = [''];
  }

  /** The current state, including the draft of a gesture in progress. */
  get present(): S {
    const d = this.gesture?.draft;
    return d !== undefined ? d : this.states[this.index];
  }
  get canUndo(): boolean {
    return this.index > 0 || this.gestureChanged();
  }
  get canRedo(): boolean {
    return this.index < this.states.length - 1 && !this.gestureChanged();
  }
  /** Label of the step undo() would revert ("Move handle"), for the menu; null when there is none. */
  get undoLabel(): string | null {
    if (this.gestureChanged()) return this.gesture!.label;
    return this.index > 0 ? this.labels[this.index] : null;
  }
  get redoLabel(): string | null {
    return this.canRedo ? this.labels[this.index + 1] : null;
  }
  /** Steps that can be undone / redone. */
  get undoCount(): number {
    return this.index;
  }
  get redoCount(): number {
    return this.states.length - 1 - this.index;
  }
  get inGesture(): boolean {
    return this.gesture !== null;
  }

  /** Records one edit that led to `state`. Clears the redo steps. Ends a gesture in progress first. */
  push(state: S, label: string): void {
    this.commit();
    this.record(state, label);
  }

  /** Starts a gesture (a drag, a slider being moved): the updates until commit() become one step. */
  begin(label: string): void {
    this.commit();
    this.gesture = { label: cleanLabel(label), draft: undefined };
  }

  /** The state during a gesture; starts one labelled "Edit" if none is in progress. */
  update(state: S): void {
    if (!this.gesture) this.begin('Edit');
    this.gesture!.draft = state;
  }

  /** Ends the gesture, recording one step unless it ended where it began. Returns whether a step was recorded. */
  commit(): boolean {
    const g = this.gesture;
    if (!g) return false;
    this.gesture = null;
    if (g.draft === undefined) return false;
    return this.record(g.draft, g.label);
  }

  /** Abandons the gesture (Escape during a drag) and returns the state it started from. */
  cancel(): S {
    this.gesture = null;
    return this.states[this.index];
  }

  /** Steps back; returns the state to show, or null when there is nothing to undo. A gesture in progress is
   *  committed first, so undo during a drag reverts the drag. */
  undo(): S | null {
    this.commit();
    if (this.index === 0) return null;
    this.index--;
    return this.states[this.index];
  }

  /** Steps forward again; null when there is nothing to redo. */
  redo(): S | null {
    this.commit();
    if (this.index >= this.states.length - 1) return null;
    this.index++;
    return this.states[this.index];
  }

  /** Forgets every step; `state` becomes the only one (another project or DEM was opened). */
  reset(state: S): void {
    this.gesture = null;
    this.states = [state];
    this.labels = [''];
    this.index = 0;
  }

  /**
   * A plain JSON object of the history (committed steps only; a gesture in progress is left out). When the JSON
   * would exceed `maxChars` (default 4 Mi), the furthest redo steps, then the oldest undo steps, are left out (undo
   * matters more than redo); the present is always kept.
   */
  toJSON(options: { maxChars?: number } = {}): HistoryJSON<S> {
    const budget = options.maxChars ?? DEFAULT_HISTORY_JSON_CHARS;
    const sizes = this.states.map((s, k) => jsonLength(s) + JSON.stringify(this.labels[k]).length + 2);
    let lo = 0;
    let hi = this.states.length - 1;
    let total = sizes.reduce((a, b) => a + b, 100);
    while (total > budget && (lo < this.index || hi > this.index)) {
      if (hi > this.index) total -= sizes[hi--];
      else total -= sizes[lo++];
    }
    const labels = this.labels.slice(lo, hi + 1);
    labels[0] = '';
    return { format: HISTORY_FORMAT, version: HISTORY_VERSION, index: this.index - lo, labels, states: this.states.slice(lo, hi + 1) };
  }

  /**
   * A history from its JSON (from a project file or storage, so untrusted). `parseState` validates one state and
   * throws on a bad one. Throws HistoryError with a plain sentence when the JSON is not a usable history; the caller
   * then starts a fresh History from the project's state. The caller should also check that `present` equals the
   * project's state and reset() otherwise.
   */
  static fromJSON<S>(json: unknown, parseState: (value: unknown) => S, options: HistoryOptions<S> = {}): History<S> {
    if (typeof json !== 'object' || json === null || Array.isArray(json)) throw damaged('expected an object');
    const j = json as Record<string, unknown>;
    if (j.format !== HISTORY_FORMAT) throw damaged(`"format" must be "${HISTORY_FORMAT}"`);
    if (typeof j.version === 'number' && j.version > HISTORY_VERSION) {
      throw new HistoryError(`The undo history was saved by a newer Berann (history version ${j.version}); it is not restored.`);
    }
    if (j.version !== HISTORY_VERSION) throw damaged(`"version" must be ${HISTORY_VERSION}`);
    const { states, labels, index } = j;
    if (!Array.isArray(states) || states.length === 0) throw damaged('"states" must be a non-empty array');
    if (!Array.isArray(labels) || labels.length !== states.length) throw damaged('"labels" must have one label per state');
    if (!labels.every((l) => typeof l === 'string' && l.length <= MAX_LABEL_LENGTH)) throw damaged(`every label must be a string of at most ${MAX_LABEL_LENGTH} characters`);
    if (typeof index !== 'number' || !Number.isInteger(index) || index < 0 || index >= states.length) throw damaged('"index" must point at one of the states');
    const parsed = states.map((s, k) => {
      try {
        return parseState(s);
      } catch (e) {
        throw damaged(`states[${k}]: ${e instanceof Error ? e.message : String(e)}`);
      }
    });
    const h = new History<S>(parsed[0], options);
    // A saved history longer than this cap loses its redo steps first, then its oldest undo steps (as toJSON).
    let lo = 0;
    let hi = parsed.length - 1;
    while (hi - lo > h.cap) {
      if (hi > index) hi--;
      else lo++;
    }
    h.states = parsed.slice(lo, hi + 1);
    h.labels = (labels as string[]).slice(lo, hi + 1);
    h.labels[0] = '';
    h.index = index - lo;
    return h;
  }

  private gestureChanged(): boolean {
    const d = this.gesture?.draft;
    return d !== undefined && !this.equals(d, this.states[this.index]);
  }

  private record(state: S, label: string): boolean {
    if (this.equals(state, this.states[this.index])) return false;
    this.states.length = this.index + 1;
    this.labels.length = this.index + 1;
    this.states.push(state);
    this.labels.push(cleanLabel(label));
    this.index++;
    const excess = this.states.length - 1 - this.cap;
    if (excess > 0) {
      this.states.splice(0, excess);
      this.labels.splice(0, excess);
      this.labels[0] = '';
      this.index -= excess;
    }
    return true;
  }
}

/** A saved history we cannot restore. The project itself is unaffected. */
export class HistoryError extends Error {
  constructor(message: string) {
    super(message);
    this.name = 'HistoryError';
  }
}

function damaged(why: string): HistoryError {
  return new HistoryError(`The saved undo history is damaged (${why}); it is not restored.`);
}

// Autosave calls toJSON about once a second during a drag; states are immutable, so their sizes are measured once.
const jsonLengths = new WeakMap<object, number>();

function jsonLength(state: unknown): number {
  if (typeof state !== 'object' || state === null) return JSON.stringify(state)?.length ?? 0;
  let n = jsonLengths.get(state);
  if (n === undefined) {
    n = JSON.stringify(state)?.length ?? 0;
    jsonLengths.set(state, n);
  }
  return n;
}

function cleanLabel(label: string): string {
  return String(label).slice(0, MAX_LABEL_LENGTH);
}
