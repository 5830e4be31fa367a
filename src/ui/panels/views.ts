/**
 * The "Views" panel: saved views, named camera bookmarks of the perspective view (the project's `views` section,
 * docs/project-format.md). **Save view** asks a name and keeps the camera as it is; each row has **Go**, **Rename**,
 * **Delete** and its numbers (position, target, field of view) to type. Every change is a `setViews` action, so it is
 * an edit: undone and redone with the handles, saved with the project and carried by links.
 */
import './views.css';
import { MAX_CAMERA_COORDINATE, MAX_FOV, MAX_VIEWS, MIN_FOV } from '../../core/project/bounds';
import type { SavedView } from '../../core/project';
import type { TerrainView } from '../../render/contract';
import type { Store } from '../store';
import { h } from './fields';

type Vec3 = [number, number, number];
const AXES = ['x', 'y', 'z'] as const;

const copy = (v: SavedView): SavedView => ({ name: v.name, position: [...v.position], target: [...v.target], fov: v.fov });
/** Model-space metres to the centimetre and degrees to a hundredth: finer than anyone places a camera by hand. */
const shown = (n: number) => String(Math.round(n * 100) / 100);

/** Why a name cannot be a view's, or null. `except` is the view being renamed. */
export function viewNameProblem(name: string, views: readonly SavedView[], except?: string): string | null {
  if (!name) return 'Give the view a name.';
  if (name.length > 200) return 'A view name has at most 200 characters.';
  if (/[\u0000-\u001f\u007f-\u009f]/.test(name)) return 'A view name cannot contain tabs, line breaks or other control characters.';
  if (name !== except && views.some((v) => v.name === name)) return `There is already a view called "${name}"; choose another name.`;
  return null;
}

/** The first "View n" not taken, offered as the name of a new view. */
function freeName(views: readonly SavedView[]): string {
  for (let i = views.length + 1; ; i++) if (!views.some((v) => v.name === `View ${i}`)) return `View ${i}`;
}

/** Shows a saved view: the perspective camera goes there, and the Parameters panel's field of view follows. */
export function goToView(store: Store, view: TerrainView, v: SavedView): void {
  const s = store.getState();
  if (s.viewMode === 'map') store.dispatch({ type: 'setViewMode', mode: 'perspective' });
  if (s.fov !== v.fov) store.dispatch({ type: 'setFov', value: v.fov });
  view.setCamera({ position: [...v.position], target: [...v.target], fov: v.fov });
  store.dispatch({ type: 'status', text: `Showing the view "${v.name}".` });
}

/** A name form: a text box with Save and Cancel; refuses a taken or empty name in place (aria-invalid). */
function nameForm(label: string, initial: string, saveText: string, problem: (name: string) => string | null,
  onSave: (name: string) => void, onCancel: () => void): HTMLFormElement {
  const input = h('input', { type: 'text', 'aria-label': label, maxlength: '200', autocomplete: 'off' });
  input.value = initial;
  const message = h('p', { class: 'views-problem', role: 'alert' });
  message.id = `views-problem-${Math.random().toString(36).slice(2)}`;
  input.setAttribute('aria-describedby', message.id);
  const cancel = h('button', { type: 'button', text: 'Cancel' });
  const form = h('form', { class: 'views-name-form' }, input, h('button', { type: 'submit', text: saveText }), cancel, message);
  const check = () => {
    const why = problem(input.value.trim());
    input.setAttribute('aria-invalid', String(why !== null));
    message.textContent = why ?? '';
    return why;
  };
  input.addEventListener('input', () => { if (input.getAttribute('aria-invalid') === 'true') check(); });
  form.addEventListener('submit', (e) => {
    e.preventDefault();
    if (check() === null) onSave(input.value.trim());
    else input.focus();
  });
  cancel.addEventListener('click', onCancel);
  form.addEventListener('keydown', (e) => { if (e.key === 'Escape') { e.preventDefault(); onCancel(); } });
  queueMicrotask(() => { input.focus(); input.select(); });
  return form;
}

interface Row {
  li: HTMLLIElement;
  inputs: Map<string, HTMLInputElement>;
}

/** Builds the panel in its own section of the side panel, before the Handles section. */
export function buildViewsPanel(store: Store, view: TerrainView, sidePanel: HTMLElement, before: Element | null = null): HTMLElement {
  const heading = h('h2', { id: 'views-heading', text: 'Views' });
  const saveBtn = h('button', { type: 'button', text: 'Save view', title: 'Keep the perspective camera as it is now, under a name' });
  const formSlot = h('div');
  const empty = h('p', { class: 'empty-note', text: 'No saved views. Place the camera, then Save view.' });
  const list = h('ul', { class: 'views-list', 'aria-label': 'Saved views' });
  const section = h('section', { 'aria-labelledby': 'views-heading', class: 'views-panel' }, heading, saveBtn, formSlot, empty, list);
  sidePanel.insertBefore(section, before && before.parentElement === sidePanel ? before : null);

  const views = () => store.getState().views;
  const setViews = (next: SavedView[]) => store.dispatch({ type: 'setViews', views: next });
  const replace = (name: string, f: (v: SavedView) => SavedView) => setViews(views().map((v) => (v.name === name ? f(copy(v)) : copy(v))));

  const closeForm = () => { formSlot.replaceChildren(); saveBtn.setAttribute('aria-expanded', 'false'); };
  saveBtn.setAttribute('aria-expanded', 'false');
  saveBtn.addEventListener('click', () => {
    if (formSlot.firstChild) { closeForm(); return; }
    saveBtn.setAttribute('aria-expanded', 'true');
    formSlot.append(nameForm('View name', freeName(views()), 'Save', (n) => viewNameProblem(n, views()), (name) => {
      const c = view.getCamera();
      const fov = Math.min(MAX_FOV, Math.max(MIN_FOV, c.fov));
      setViews([...views().map(copy), { name, position: [...c.position], target: [...c.target], fov }]);
      store.dispatch({ type: 'status', text: `Saved the view "${name}".` });
      closeForm();
      saveBtn.focus();
    }, () => { closeForm(); saveBtn.focus(); }));
  });

  /** A number field of a view: applied (and shown) only when valid, else marked and restored when left. */
  const numberField = (name: string, label: string, key: string, read: (v: SavedView) => number,
    write: (v: SavedView, n: number) => void, lo: number, hi: number, what: string) => {
    const input = h('input', { type: 'number', step: 'any', 'aria-label': `${name} ${label}`, min: String(lo), max: String(hi) });
    const current = () => views().find((v) => v.name === name);
    const problem = (): string | null => {
      const n = input.valueAsNumber;
      if (input.value.trim() === '' || !Number.isFinite(n)) return `${label}: type a number.`;
      if (n < lo || n > hi) return `${label}: ${what} from ${lo.toLocaleString('en-US')} to ${hi.toLocaleString('en-US')}.`;
      const v = current();
      if (v && key !== 'fov') {
        const probe = copy(v);
        write(probe, n);
        if (probe.position.every((p, i) => p === probe.target[i])) return `${label}: the camera cannot stand on the point it looks at.`;
      }
      return null;
    };
    input.addEventListener('change', () => {
      const why = problem();
      input.setAttribute('aria-invalid', String(why !== null));
      input.title = why ?? '';
      if (why !== null) { store.dispatch({ type: 'status', text: why }); return; }
      const v = current();
      if (!v || read(v) === input.valueAsNumber) return;
      replace(name, (x) => { write(x, input.valueAsNumber); return x; });
      // What was typed is shown at once, as the numbers of a camera are in a 3D program.
      const now = current();
      if (now) goToView(store, view, now);
    });
    input.addEventListener('blur', () => {
      const v = current();
      if (v && input.getAttribute('aria-invalid') === 'true') {
        input.value = shown(read(v));
        input.setAttribute('aria-invalid', 'false');
        input.title = '';
      }
    });
    input.addEventListener('keydown', (e) => { if (e.key === 'Enter') input.dispatchEvent(new Event('change')); });
    return input;
  };

  const makeRow = (v: SavedView): Row => {
    const name = v.name;
    const inputs = new Map<string, HTMLInputElement>();
    const title = h('span', { class: 'views-name', text: name });
    const go = h('button', { type: 'button', text: 'Go', title: `Show the view "${name}"` });
    const rename = h('button', { type: 'button', text: 'Rename', title: `Rename the view "${name}"` });
    const del = h('button', { type: 'button', text: 'Delete', title: `Delete the view "${name}" (Undo brings it back)` });
    const header = h('header', {}, title, h('span', { class: 'views-actions' }, go, rename, del));
    const grid = h('div', { class: 'views-grid' }, h('span'), ...AXES.map((a) => h('span', { text: a })));
    const limit = MAX_CAMERA_COORDINATE * 0.999;
    for (const which of ['position', 'target'] as const) {
      grid.append(h('span', { text: which }));
      AXES.forEach((a, k) => {
        const input = numberField(name, `${which} ${a}`, `${which}${k}`, (x) => x[which][k],
          (x, n) => { (x[which] as Vec3)[k] = n; }, -limit, limit, 'a model-space coordinate in metres');
        inputs.set(`${which}${k}`, input);
        grid.append(input);
      });
    }
    const fov = numberField(name, 'field of view', 'fov', (x) => x.fov, (x, n) => { x.fov = n; }, MIN_FOV, MAX_FOV, 'an angle in degrees');
    inputs.set('fov', fov);
    grid.append(h('span', { text: 'fov °' }), fov);
    const li = h('li', { class: 'views-row', 'aria-label': name }, header, grid);
    go.addEventListener('click', () => { const now = views().find((x) => x.name === name); if (now) goToView(store, view, now); });
    del.addEventListener('click', () => {
      setViews(views().filter((x) => x.name !== name).map(copy));
      store.dispatch({ type: 'status', text: `Deleted the view "${name}".` });
    });
    rename.addEventListener('click', () => {
      const form = nameForm('View name', name, 'Save name', (n) => viewNameProblem(n, views(), name), (next) => {
        if (next !== name) replace(name, (x) => ({ ...x, name: next }));
        else header.replaceChildren(title, h('span', { class: 'views-actions' }, go, rename, del));
      }, () => { header.replaceChildren(title, h('span', { class: 'views-actions' }, go, rename, del)); rename.focus(); });
      header.replaceChildren(form);
    });
    return { li, inputs };
  };

  const rows = new Map<string, Row>();
  const render = () => {
    const vs = views();
    empty.hidden = vs.length > 0;
    list.hidden = vs.length === 0;
    saveBtn.disabled = store.getState().dem === null || vs.length >= MAX_VIEWS;
    saveBtn.title = vs.length >= MAX_VIEWS ? `A project keeps at most ${MAX_VIEWS} views; delete one first.` : 'Keep the perspective camera as it is now, under a name';
    const names = new Set(vs.map((v) => v.name));
    for (const [n, r] of rows) if (!names.has(n)) { r.li.remove(); rows.delete(n); }
    vs.forEach((v, i) => {
      let r = rows.get(v.name);
      if (!r) { r = makeRow(v); rows.set(v.name, r); }
      if (list.children[i] !== r.li) list.insertBefore(r.li, list.children[i] ?? null);
      for (const [key, input] of r.inputs) {
        if (input === document.activeElement && input.getAttribute('aria-invalid') === 'true') continue;
        const n = key === 'fov' ? v.fov : v[key.startsWith('position') ? 'position' : 'target'][Number(key.slice(-1))];
        input.value = shown(n);
      }
    });
  };
  store.subscribe((s, prev) => { if (s.views !== prev.views || (s.dem === null) !== (prev.dem === null)) render(); });
  render();
  return section;
}
