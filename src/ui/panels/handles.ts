/**
 * The "Handles" panel: one row per handle with its original and target position as editable numbers (CRS
 * coordinates: degrees for a geographic DEM, else its map unit; elevations in metres), and radius and strength for
 * radial handles. Rows are kept by id and updated in place, so a drag does not rebuild the panel.
 */
import type { Handle, Vec3 } from '../../core/handle';
import { RADIAL_STRENGTH_LIMIT } from '../../core/deformation/constants';
import type { Store } from '../store';
import { MAX_COORDINATE, MAX_ELEVATION, MAX_LENGTH, MIN_LENGTH } from '../../core/project/bounds';
import { bindNumberField, h, type NumberRange } from './fields';
import { warnOfFarHandles } from '../far-handles';
import { hoveredHandle, onHoveredHandle, setHoveredHandle } from '../hover';

interface Row {
  el: HTMLLIElement;
  inputs: Map<string, HTMLInputElement>;
}

const AXES = ['x', 'y', 'z'] as const;

// The project schema's bounds (core/project/bounds.ts): a value typed here always makes a valid project.
const COORDINATE: NumberRange = { min: -MAX_COORDINATE, max: MAX_COORDINATE, minOpen: true, maxOpen: true };
const ELEVATION: NumberRange = { min: -MAX_ELEVATION, max: MAX_ELEVATION, unit: ' m' };
const RADIUS: NumberRange = { min: MIN_LENGTH, max: MAX_LENGTH, minOpen: true, maxOpen: true, unit: ' m' };
const STRENGTH: NumberRange = { min: -RADIAL_STRENGTH_LIMIT, max: RADIAL_STRENGTH_LIMIT };

function fmtCoord(v: number, axis: number, geographic: boolean): string {
  if (axis === 2) return v.toFixed(1);
  return geographic ? v.toFixed(6) : v.toFixed(1);
}

export function buildHandlesPanel(store: Store, root: HTMLElement): void {
  const list = h('ul', { class: 'handle-list', 'aria-label': 'Handle list' });
  const empty = h('p', { class: 'empty-note', text: 'No handles yet. Choose an add tool (A, V or R) and click the terrain.' });
  root.append(empty, list);
  const rows = new Map<string, Row>();

  /** A number of the row; `shown` gives the value in force as the row shows it, to go back to when a value is refused. */
  const numberCell = (label: string, range: NumberRange, shown: () => string, onValue: (v: number) => void, message: HTMLElement) => {
    const i = h('input', { type: 'number', step: 'any', 'aria-label': label });
    bindNumberField(i, { label, range, applied: shown, apply: onValue, message });
    return i;
  };
  const current = (id: string) => store.getState().handles.find((x) => x.id === id);
  const geographic = () => store.getState().dem?.georef.geographic ?? false;

  const makeRow = (hd: Handle): Row => {
    const inputs = new Map<string, HTMLInputElement>();
    const id = hd.id;
    const editVec = (which: 'from' | 'to', axis: number) => (v: number) => {
      const cur = store.getState().handles.find((x) => x.id === id);
      if (!cur) return;
      const vec = [...cur[which]] as Vec3;
      vec[axis] = v;
      store.dispatch({ type: 'editHandle', id, patch: { [which]: vec } });
    };
    const grid = h('div', { class: 'handle-grid' }, h('span'), ...AXES.map((a) => h('span', { text: a })));
    const message = h('p', { class: 'field-error', 'aria-live': 'polite' });
    for (const which of ['from', 'to'] as const) {
      grid.append(h('span', { text: which }));
      AXES.forEach((a, k) => {
        const shown = () => { const c = current(id); return c ? fmtCoord(c[which][k], k, geographic()) : ''; };
        const i = numberCell(`${id} ${which} ${a}`, k < 2 ? COORDINATE : ELEVATION, shown, editVec(which, k), message);
        // A vertical handle only moves up and down: its target stays above its origin.
        if (hd.kind === 'vertical' && which === 'to' && k < 2) { i.disabled = true; i.title = 'A vertical handle moves only up and down.'; }
        inputs.set(`${which}${k}`, i);
        grid.append(i);
      });
    }
    const el = h('li', { class: 'handle-row', 'data-handle': id });
    el.addEventListener('mouseenter', () => setHoveredHandle(id));
    el.addEventListener('mouseleave', () => { if (hoveredHandle() === id) setHoveredHandle(null); });
    const selectBtn = h('button', { type: 'button', 'aria-label': `Select ${id}`, text: 'select' });
    selectBtn.addEventListener('click', (e) => {
      const sel = store.getState().selection;
      store.dispatch({ type: 'select', ids: e.shiftKey ? [...sel, id] : [id] });
    });
    el.append(h('header', {}, h('strong', { text: `${id} · ${hd.kind}` }), selectBtn), grid);
    if (hd.kind === 'radial') {
      const r = numberCell(`${id} radius`, RADIUS, () => String(current(id)?.radius ?? ''), (v) => store.dispatch({ type: 'editHandle', id, patch: { radius: v } }), message);
      const st = numberCell(`${id} strength`, STRENGTH, () => String(current(id)?.strength ?? ''), (v) => store.dispatch({ type: 'editHandle', id, patch: { strength: v } }), message);
      st.step = '0.05';
      r.title = 'Radius of the radial handle\'s reach, in metres.';
      st.title = `Positive pushes the terrain outwards, negative pulls it in (−${RADIAL_STRENGTH_LIMIT} to ${RADIAL_STRENGTH_LIMIT}).`;
      inputs.set('radius', r);
      inputs.set('strength', st);
      el.append(h('div', { class: 'handle-grid' }, h('span', { text: 'radius (m)' }), r, h('span', { text: 'strength' }), st));
    }
    el.append(message);
    return { el, inputs };
  };

  const setVal = (i: HTMLInputElement | undefined, v: string) => {
    if (i && document.activeElement !== i && i.value !== v) i.value = v;
  };

  const render = () => {
    const s = store.getState();
    const geographic = s.dem?.georef.geographic ?? false;
    const seen = new Set<string>();
    const sel = new Set(s.selection);
    s.handles.forEach((hd, idx) => {
      seen.add(hd.id);
      let row = rows.get(hd.id);
      if (!row) { row = makeRow(hd); rows.set(hd.id, row); }
      if (list.children[idx] !== row.el) list.insertBefore(row.el, list.children[idx] ?? null);
      row.el.classList.toggle('selected', sel.has(hd.id));
      for (const which of ['from', 'to'] as const) {
        for (let k = 0; k < 3; k++) setVal(row.inputs.get(`${which}${k}`), fmtCoord(hd[which][k], k, geographic));
      }
      setVal(row.inputs.get('radius'), String(hd.radius ?? 0));
      setVal(row.inputs.get('strength'), String(hd.strength ?? 0));
    });
    for (const [id, row] of rows) if (!seen.has(id)) { row.el.remove(); rows.delete(id); }
    empty.hidden = s.handles.length > 0;
  };

  store.subscribe((s, prev) => {
    if (s.handles !== prev.handles || s.selection !== prev.selection || s.dem !== prev.dem) render();
  });
  // The row of the handle under the pointer on the terrain lights up too.
  onHoveredHandle((hovered) => { for (const [id, row] of rows) row.el.classList.toggle('hovered', id === hovered); });
  warnOfFarHandles(store);
  render();
}
