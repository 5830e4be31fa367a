/** Building blocks for labelled controls with a tooltip and a visible ⓘ hint (a circled "i" drawn in CSS, since
 *  the machine's fonts may lack the ⓘ character). */

let counter = 0;
export const uid = (prefix: string) => `${prefix}-${++counter}`;

export function h<K extends keyof HTMLElementTagNameMap>(tag: K, attrs: Record<string, string> = {}, ...children: Array<Node | string>): HTMLElementTagNameMap[K] {
  const el = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) {
    if (k === 'class') el.className = v;
    else if (k === 'text') el.textContent = v;
    else el.setAttribute(k, v);
  }
  for (const c of children) el.append(c);
  return el;
}

/** A label, an ⓘ hint (hover or focus shows the explanation under it) and the control; the control gets the
 *  explanation as its title, so it is also its accessible description. */
export function field(label: string, hint: string, control: HTMLElement, ...after: Node[]): HTMLDivElement {
  const id = control.id || uid('f');
  control.id = id;
  control.title = hint;
  const descId = `${id}-hint`;
  describedBy(control, descId);
  return h('div', { class: 'field' },
    h('label', { for: id, text: label }),
    h('span', { class: 'hint', title: hint, 'aria-hidden': 'true', text: 'i' }),
    control,
    h('div', { class: 'hint-text', id: descId, text: hint }),
    ...after,
  );
}

/** Adds an element to a control's description, keeping those already there (the hint, a field's message). */
function describedBy(control: HTMLElement, id: string): void {
  const ids = (control.getAttribute('aria-describedby') ?? '').split(/\s+/).filter((x) => x !== '');
  if (!ids.includes(id)) control.setAttribute('aria-describedby', [id, ...ids].join(' '));
}

export function checkField(label: string, hint: string, input: HTMLInputElement): HTMLDivElement {
  const id = input.id || uid('c');
  input.id = id;
  input.type = 'checkbox';
  input.title = hint;
  const descId = `${id}-hint`;
  input.setAttribute('aria-describedby', descId);
  return h('div', { class: 'check' },
    input,
    h('label', { for: id, text: label, title: hint }),
    h('span', { class: 'hint', title: hint, 'aria-hidden': 'true', text: 'i' }),
    h('div', { class: 'hint-text', id: descId, text: hint }),
  );
}

export function numberInput(attrs: { min?: number; max?: number; step?: number | 'any'; value: number }): HTMLInputElement {
  const i = h('input', { type: 'number' });
  if (attrs.min !== undefined) i.min = String(attrs.min);
  if (attrs.max !== undefined) i.max = String(attrs.max);
  i.step = String(attrs.step ?? 'any');
  i.value = String(attrs.value);
  return i;
}

/** Reads a number input; null while the text is not a finite number within its bounds. */
export function readNumber(i: HTMLInputElement): number | null {
  if (i.value.trim() === '') return null;
  const v = Number(i.value);
  if (!Number.isFinite(v)) return null;
  if (i.min !== '' && v < Number(i.min)) return null;
  if (i.max !== '' && v > Number(i.max)) return null;
  return v;
}

/** Sets a control's value from the state unless the user is typing in it. */
export function syncValue(i: HTMLInputElement | HTMLSelectElement, value: string): void {
  if (document.activeElement === i) return;
  if (i.value !== value) i.value = value;
}

/** The values a number field accepts: inclusive ends unless marked open. Callers take them from the project schema
 *  (src/core/project/bounds.ts), so the panel cannot produce a project that the schema refuses. */
export interface NumberRange {
  min?: number;
  max?: number;
  minOpen?: boolean;
  maxOpen?: boolean;
  /** Appended to each number of the range in messages: ' m'. */
  unit?: string;
}

const fmt = (v: number) => v.toLocaleString('en-US', { maximumFractionDigits: 6 }).replace('-', '−');

/** "from 0.1 to 20", "more than 0.001 m and less than 100,000,000 m", "at least 1". */
export function describeRange(r: NumberRange): string {
  const u = r.unit ?? '';
  const lo = r.min === undefined ? '' : `${r.minOpen ? 'more than' : 'at least'} ${fmt(r.min)}${u}`;
  const hi = r.max === undefined ? '' : `${r.maxOpen ? 'less than' : 'at most'} ${fmt(r.max)}${u}`;
  if (lo && hi) return r.minOpen || r.maxOpen ? `${lo} and ${hi}` : `from ${fmt(r.min!)}${u} to ${fmt(r.max!)}${u}`;
  return lo || hi;
}

/** A field's text judged against its range: the number, or why it is refused (in the words of `label`). `badInput`
 *  is the browser's flag for text a number field cannot read ("1e", "--2"), whose value it reports as empty. */
export function judgeNumber(text: string, badInput: boolean, r: NumberRange, label: string): { value: number } | { problem: string } {
  const range = describeRange(r);
  if (badInput) return { problem: `${label}: that is not a number. Enter a number ${range}.` };
  if (text.trim() === '') return { problem: `${label} needs a value ${range}.` };
  const v = Number(text);
  if (!Number.isFinite(v)) return { problem: `${label}: that is not a number. Enter a number ${range}.` };
  const below = r.min !== undefined && (r.minOpen ? v <= r.min : v < r.min);
  const above = r.max !== undefined && (r.maxOpen ? v >= r.max : v > r.max);
  if (below || above) return { problem: `${label} must be ${range}.` };
  return { value: v };
}

export interface NumberFieldOptions {
  /** The field's name in messages, as the cartographer sees it. */
  label: string;
  range: NumberRange;
  /** The value in force, as the field shows it: what a refused or abandoned edit goes back to. */
  applied: () => string;
  apply: (v: number) => void;
  /** Where the refusal is explained; a panel row shares one among its fields. Created when absent. */
  message?: HTMLElement;
  /** What clearing the field means, for a value that may be absent (no horizon); without it, empty is refused. */
  empty?: () => void;
}

/**
 * Makes a number field say no. Each keystroke is judged at once (aria-invalid and a message, linked by
 * aria-describedby), but a value is applied only when it is committed — Enter, leaving the field, or a step of the
 * arrows — so typing "1e9" never applies its "1". A refused or emptied field goes back to the value in force when it
 * is left, or at Escape, and the message says what was kept.
 */
export function bindNumberField(input: HTMLInputElement, o: NumberFieldOptions): HTMLElement {
  const message = o.message ?? h('div', { class: 'field-error', 'aria-live': 'polite' });
  if (!message.id) message.id = uid('err');
  describedBy(input, message.id);
  const cleared = () => o.empty !== undefined && input.value.trim() === '' && !input.validity.badInput;
  const judge = () => cleared() ? null : judgeNumber(input.value, input.validity.badInput, o.range, o.label);
  const say = (text: string) => { message.textContent = text; message.dataset.for = text ? input.id || o.label : ''; };
  const unsay = () => { if (message.dataset.for === (input.id || o.label)) say(''); };
  const mark = (problem: string | null) => {
    if (problem === null) { input.removeAttribute('aria-invalid'); unsay(); }
    else { input.setAttribute('aria-invalid', 'true'); say(problem); }
  };
  const restore = (why: string | null) => {
    input.value = o.applied();
    input.removeAttribute('aria-invalid');
    if (why) say(`${why} It stays ${input.value}.`);
    else unsay();
  };
  input.addEventListener('input', () => { const j = judge(); mark(j && 'problem' in j ? j.problem : null); });
  input.addEventListener('change', () => {
    const j = judge();
    if (j && 'problem' in j) { mark(j.problem); return; }
    mark(null);
    if (j) o.apply(j.value);
    else o.empty?.();
  });
  input.addEventListener('blur', () => { const j = judge(); if (j && 'problem' in j) restore(j.problem); });
  input.addEventListener('keydown', (e) => {
    if (e.key !== 'Escape') return;
    const edited = input.value !== o.applied() || input.getAttribute('aria-invalid') === 'true' || input.validity.badInput;
    if (!edited) return;
    // Escape here abandons the edit only; it does not also reach the app's shortcut (clear the selection).
    e.stopPropagation();
    restore(null);
  });
  return message;
}
