/**
 * "Rotate selection…" (Shift+R) and "Move selection…" (G): typed transforms of the selected handles' targets, as
 * Blender's R and G take typed values (the paper's Teton rotation becomes a typed 55°). The maths is the core's
 * (handle-transform.ts); this module asks for the numbers in a small dialog and dispatches one move, so one Undo
 * takes it back.
 */
import { moveTargets, rotateTargets, type Pivot } from '../core/handle-transform';
import { modelSpaceFor } from '../core/model-space';
import type { Vec3 } from '../core/handle';
import type { Store } from './store';

/** Largest value the dialogs take: a turn of ten full circles, a move of 1000 km. */
const MAX_DEGREES = 3600;
const MAX_METRES = 1e6;

interface Field { label: string; id: string; value: string; hint: string; max: number }

const el = <K extends keyof HTMLElementTagNameMap>(tag: K, props: Record<string, string> = {}, ...kids: (Node | string)[]) => {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(props)) {
    if (k === 'text') e.textContent = v; else e.setAttribute(k, v);
  }
  e.append(...kids);
  return e;
};

/**
 * A modal dialog with number fields (and optionally a choice); resolves with the values when the action button is
 * pressed (or Enter), null on Cancel or Escape. A field that is not a number within ±max is marked invalid and
 * nothing is applied.
 */
function askNumbers(title: string, action: string, fields: Field[], choice?: { label: string; id: string; options: Array<[string, string]> }): Promise<{ values: number[]; choice: string } | null> {
  return new Promise((resolve) => {
    const inputs = fields.map((f) => el('input', { id: f.id, type: 'text', inputmode: 'decimal', value: f.value, 'aria-describedby': `${f.id}-hint`, autocomplete: 'off' }) as HTMLInputElement);
    const select = choice ? el('select', { id: choice.id }, ...choice.options.map(([v, t]) => el('option', { value: v, text: t }))) as HTMLSelectElement : null;
    const error = el('p', { class: 'dialog-error', role: 'alert' });
    const ok = el('button', { type: 'submit', text: action });
    const cancel = el('button', { type: 'button', text: 'Cancel' });
    const form = el('form', { class: 'dialog', role: 'dialog', 'aria-modal': 'true', 'aria-labelledby': 'selection-dialog-title' },
      el('h2', { id: 'selection-dialog-title', text: title }),
      ...fields.map((f, i) => el('p', {}, el('label', { for: f.id, text: f.label }), ' ', inputs[i], ' ', el('small', { id: `${f.id}-hint`, text: f.hint }))),
      ...(choice && select ? [el('p', {}, el('label', { for: choice.id, text: choice.label }), ' ', select)] : []),
      error, el('p', {}, ok, ' ', cancel));
    const overlay = el('div', { class: 'overlay' }, form);
    const close = (v: { values: number[]; choice: string } | null) => { overlay.remove(); resolve(v); };
    form.addEventListener('submit', (e) => {
      e.preventDefault();
      const values = inputs.map((inp) => Number(inp.value.trim().replace(',', '.')));
      let bad = -1;
      values.forEach((v, i) => {
        const invalid = inputs[i].value.trim() === '' || !Number.isFinite(v) || Math.abs(v) > fields[i].max;
        inputs[i].setAttribute('aria-invalid', String(invalid));
        if (invalid && bad < 0) bad = i;
      });
      if (bad >= 0) {
        error.textContent = `${fields[bad].label.replace(/:$/, '')} must be a number from −${fields[bad].max.toLocaleString('en')} to ${fields[bad].max.toLocaleString('en')}.`;
        inputs[bad].focus();
        return;
      }
      close({ values, choice: select?.value ?? '' });
    });
    cancel.addEventListener('click', () => close(null));
    overlay.addEventListener('keydown', (e) => { if (e.key === 'Escape') { e.stopPropagation(); close(null); } });
    overlay.addEventListener('click', (e) => { if (e.target === overlay) close(null); });
    document.body.append(overlay);
    inputs[0].focus();
    inputs[0].select();
  });
}

const plural = (n: number, what: string) => `${n} ${what}${n === 1 ? '' : 's'}`;

export async function rotateSelection(store: Store): Promise<void> {
  const s = store.getState();
  if (!s.dem || s.selection.length === 0) { store.dispatch({ type: 'status', text: 'Select the handles to rotate first.' }); return; }
  const ids = new Set(s.selection);
  const turning = s.handles.filter((h) => ids.has(h.id) && h.kind !== 'vertical');
  if (turning.length === 0) { store.dispatch({ type: 'status', text: 'Vertical handles only move up and down: select point or radial handles to rotate.' }); return; }
  const answer = await askNumbers('Rotate selection', 'Rotate',
    [{ label: 'Angle (°):', id: 'rotate-angle', value: '0', hint: 'counter-clockwise seen from above; negative turns clockwise', max: MAX_DEGREES }],
    { label: 'Pivot:', id: 'rotate-pivot', options: [['centre', 'Centre of the selection'], ...turning.map((h): [string, string] => [h.id, `Handle ${h.id}`])] });
  if (!answer) return;
  const pivot: Pivot = answer.choice === 'centre' ? { kind: 'centre' } : { kind: 'handle', id: answer.choice };
  const now = store.getState();
  const moves = rotateTargets(now.handles, ids, answer.values[0], pivot, modelSpaceFor(now.dem!));
  if (moves.length) store.dispatch({ type: 'moveHandles', moves });
  const skipped = s.selection.length - turning.length;
  store.dispatch({
    type: 'status',
    text: `Rotated ${plural(moves.length, 'handle')} by ${answer.values[0]}° about ${pivot.kind === 'centre' ? 'the centre of the selection' : `handle ${pivot.id}`}.`
      + (skipped > 0 ? ` ${plural(skipped, 'vertical handle')} stayed (they only move up and down).` : ''),
  });
}

export async function moveSelection(store: Store): Promise<void> {
  const s = store.getState();
  if (!s.dem || s.selection.length === 0) { store.dispatch({ type: 'status', text: 'Select the handles to move first.' }); return; }
  const answer = await askNumbers('Move selection', 'Move', [
    { label: 'East (m):', id: 'move-east', value: '0', hint: 'negative: west', max: MAX_METRES },
    { label: 'North (m):', id: 'move-north', value: '0', hint: 'negative: south', max: MAX_METRES },
    { label: 'Up (m):', id: 'move-up', value: '0', hint: 'negative: down', max: MAX_METRES },
  ]);
  if (!answer) return;
  const now = store.getState();
  const moves = moveTargets(now.handles, new Set(s.selection), answer.values as Vec3, modelSpaceFor(now.dem!));
  if (moves.length) store.dispatch({ type: 'moveHandles', moves });
  const [e, n, u] = answer.values;
  store.dispatch({ type: 'status', text: `Moved ${plural(moves.length, 'handle')} by ${e} m east, ${n} m north, ${u} m up.` });
}

/** The Edit group's two buttons, enabled while handles are selected. */
export function connectSelectionCommands(store: Store, rotateBtn: HTMLButtonElement, moveBtn: HTMLButtonElement): void {
  rotateBtn.addEventListener('click', () => void rotateSelection(store));
  moveBtn.addEventListener('click', () => void moveSelection(store));
  const render = () => { const none = store.getState().selection.length === 0; rotateBtn.disabled = none; moveBtn.disabled = none; };
  store.subscribe((s, prev) => { if (s.selection !== prev.selection) render(); });
  render();
}
