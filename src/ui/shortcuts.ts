/** Keyboard shortcuts and the help overlay that lists them. */
import type { Store, Tool } from './store';
import type { ViewMode } from '../render/contract';

export interface Shortcut { keys: string[]; label: string }

export const SHORTCUTS: Shortcut[] = [
  { keys: ['A'], label: 'Add point handle' },
  { keys: ['V'], label: 'Add vertical handle' },
  { keys: ['R'], label: 'Add radial handle' },
  { keys: ['S'], label: 'Select and move handles' },
  { keys: ['Delete', 'Backspace'], label: 'Delete the selected handles' },
  { keys: ['Esc'], label: 'Cancel the tool and clear the selection' },
  { keys: ['P'], label: 'Perspective' },
  { keys: ['M'], label: 'Map view' },
  { keys: ['B'], label: 'Side by side' },
  { keys: ['O'], label: 'Show original: the terrain before the deformation; hold O to flip back and forth' },
  { keys: ['F'], label: 'Go to fold: frame the next folded patch' },
  { keys: ['Shift', 'R'], label: 'Rotate selection… by a typed angle' },
  { keys: ['G'], label: 'Move selection… by typed offsets' },
  { keys: ['Ctrl', 'Z'], label: 'Undo' },
  { keys: ['Ctrl', 'Shift', 'Z'], label: 'Redo (also Ctrl+Y)' },
  { keys: ['drag'], label: 'Orbit the panorama (in map view: pan)' },
  { keys: ['Right', 'drag'], label: 'Pan' },
  { keys: ['wheel'], label: 'Zoom' },
  { keys: ['Shift', 'drag'], label: 'Move a handle vertically; Shift-click adds to the selection' },
  { keys: ['Alt', 'drag'], label: 'Box select handles; on a selected handle: turn the selection about its centre' },
  { keys: ['?'], label: 'Show this help' },
];

/** Key lists that are one combination (Ctrl + Z), not alternatives (Delete or Backspace). */
const JOINED = new Set(['Ctrl', 'Shift', 'Alt', 'Right']);
/** A press of O longer than this is a hold: releasing it flips back. */
export const HOLD_MS = 350;

const TOOL_KEYS: Record<string, Tool> = { a: 'point', v: 'vertical', r: 'radial', s: 'select' };
const MODE_KEYS: Record<string, ViewMode> = { p: 'perspective', m: 'map', b: 'split' };

function typingIn(target: EventTarget | null): boolean {
  const el = target as HTMLElement | null;
  if (!el || !el.tagName) return false;
  if (el.tagName === 'INPUT') {
    // Checkboxes and buttons take no typing; text, number and URL fields do.
    const type = (el as HTMLInputElement).type;
    return !['checkbox', 'radio', 'button', 'submit', 'reset', 'file', 'range', 'color'].includes(type);
  }
  return el.tagName === 'SELECT' || el.tagName === 'TEXTAREA' || el.isContentEditable;
}

/** The commands the keys run that live elsewhere. */
export interface ShortcutCommands {
  deleteSelected(): void;
  goToFold(): void;
  rotateSelection(): void;
  moveSelection(): void;
}

export function connectShortcuts(store: Store, commands: ShortcutCommands): void {
  // O toggles "Show original"; held down, it shows the other state only while held (press-and-hold to compare).
  let originalPressedAt: number | null = null;
  document.addEventListener('keyup', (e) => {
    if (e.key.toLowerCase() !== 'o' || originalPressedAt === null) return;
    if (performance.now() - originalPressedAt > HOLD_MS) {
      store.dispatch({ type: 'setShowOriginal', value: !store.getState().showOriginal });
    }
    originalPressedAt = null;
  });
  document.addEventListener('keydown', (e) => {
    if (e.ctrlKey || e.metaKey) return;
    const s = store.getState();
    if (e.key === 'Escape') {
      if (s.helpOpen) store.dispatch({ type: 'help', open: false });
      else {
        store.dispatch({ type: 'setTool', tool: 'navigate' });
        store.dispatch({ type: 'select', ids: [] });
      }
      return;
    }
    if (typingIn(e.target)) return;
    if (e.key === '?') { store.dispatch({ type: 'help', open: !s.helpOpen }); e.preventDefault(); return; }
    if (s.helpOpen) return;
    if (e.key === 'Delete' || e.key === 'Backspace') { commands.deleteSelected(); e.preventDefault(); return; }
    if (e.altKey) return;
    const k = e.key.toLowerCase();
    // Blender's keys for typed transforms: Shift+R rotates (R alone is the radial tool), G moves.
    if (k === 'r' && e.shiftKey) { commands.rotateSelection(); e.preventDefault(); return; }
    if (k === 'g') { commands.moveSelection(); e.preventDefault(); return; }
    const tool = TOOL_KEYS[k];
    if (tool) { store.dispatch({ type: 'setTool', tool: s.tool === tool ? 'navigate' : tool }); return; }
    if (k === 'f') { commands.goToFold(); return; }
    if (k === 'o') {
      if (!e.repeat) {
        originalPressedAt = performance.now();
        store.dispatch({ type: 'setShowOriginal', value: !s.showOriginal });
      }
      return;
    }
    const mode = MODE_KEYS[k];
    if (mode) store.dispatch({ type: 'setViewMode', mode });
  });
}

export function buildHelp(store: Store, overlay: HTMLElement, list: HTMLElement, closeBtn: HTMLElement, openBtn: HTMLElement): void {
  for (const s of SHORTCUTS) {
    const dt = document.createElement('dt');
    s.keys.forEach((k, i) => {
      if (i > 0) dt.append(JOINED.has(s.keys[0]) || k === 'drag' ? ' + ' : ' or ');
      const kbd = document.createElement('kbd');
      kbd.textContent = k;
      dt.append(kbd);
    });
    const dd = document.createElement('dd');
    dd.textContent = s.label;
    list.append(dt, dd);
  }
  openBtn.addEventListener('click', () => store.dispatch({ type: 'help', open: true }));
  closeBtn.addEventListener('click', () => store.dispatch({ type: 'help', open: false }));
  overlay.addEventListener('click', (e) => { if (e.target === overlay) store.dispatch({ type: 'help', open: false }); });
  store.subscribe((s, prev) => {
    if (s.helpOpen === prev.helpOpen) return;
    overlay.hidden = !s.helpOpen;
    if (s.helpOpen) closeBtn.focus(); else openBtn.focus();
  });
}
