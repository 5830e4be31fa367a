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
export function field(label: string, hint: string, control: HTMLElement): HTMLDivElement {
  const id = control.id || uid('f');
  control.id = id;
  control.title = hint;
  const descId = `${id}-hint`;
  control.setAttribute('aria-describedby', descId);
  return h('div', { class: 'field' },
    h('label', { for: id, text: label }),
    h('span', { class: 'hint', title: hint, 'aria-hidden': 'true', text: 'i' }),
    control,
    h('div', { class: 'hint-text', id: descId, text: hint }),
  );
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
