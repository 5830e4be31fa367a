/**
 * The toolbar's menus (File, Edit, Export): a button that shows a popup of ordinary buttons, each command keeping
 * its name and role ("Download glTF" stays a button), and popovers (Open URL's form, Copy link's box) that float
 * over the terrain view instead of pushing it down.
 *
 * The popup is a disclosure (aria-expanded and aria-controls on the opener, role="group" on the popup) rather than
 * an ARIA menu, because its entries include form controls (Export resolution) and must stay buttons; the keys are a
 * menu's all the same: Enter, Space or ArrowDown open it on the first command, ArrowUp on the last, the arrows,
 * Home and End move, Escape closes it and gives focus back to its button, a click outside closes it.
 */
import './menus.css';

export type MenuName = 'File' | 'Edit' | 'Export';

/**
 * Where a module that builds its controls at start-up puts them: a named place in a menu's popup (index.html,
 * `data-slot`), so the order in the menu does not depend on which module starts first.
 */
export type MenuSlot = 'file-import' | 'file-projects' | 'file-project-download' | 'file-share' | 'edit-history'
  | 'export-downloads' | 'export-settings';

const menus = new Map<HTMLElement, { opener: HTMLButtonElement; popup: HTMLElement }>();

const commandsIn = (popup: HTMLElement) =>
  [...popup.querySelectorAll<HTMLButtonElement>('button')].filter((b) => !b.disabled && b.getClientRects().length > 0);

function setOpen(menu: HTMLElement, open: boolean, focus?: 'first' | 'last' | 'opener'): void {
  const m = menus.get(menu);
  if (!m) return;
  if (open) for (const other of menus.keys()) if (other !== menu) setOpen(other, false);
  m.popup.hidden = !open;
  m.opener.setAttribute('aria-expanded', String(open));
  if (focus === 'opener') m.opener.focus();
  else if (focus && open) {
    const cmds = commandsIn(m.popup);
    (focus === 'first' ? cmds[0] : cmds[cmds.length - 1])?.focus();
  }
}

/** Wires every `.menu` of the page (index.html): its button, its popup, the keys and the click outside. */
export function connectMenus(root: ParentNode = document): void {
  for (const menu of root.querySelectorAll<HTMLElement>('.menu')) {
    const opener = menu.querySelector<HTMLButtonElement>(':scope > .menu-button');
    const popup = menu.querySelector<HTMLElement>(':scope > .menu-popup');
    if (!opener || !popup || menus.has(menu)) continue;
    menus.set(menu, { opener, popup });
    // Enter and Space reach the opener as a click without a pointer (detail 0): the focus then goes to the first
    // command, as in a menu; a mouse click leaves it on the button.
    opener.addEventListener('click', (e) => {
      const open = popup.hidden;
      setOpen(menu, open, open && e.detail === 0 ? 'first' : undefined);
    });
    opener.addEventListener('keydown', (e) => {
      if (e.key === 'ArrowDown' || e.key === 'ArrowUp') {
        e.preventDefault();
        setOpen(menu, true, e.key === 'ArrowDown' ? 'first' : 'last');
      }
    });
    menu.addEventListener('keydown', (e) => {
      if (e.key !== 'Escape' || popup.hidden) return;
      // The page's own Escape (cancel the tool, clear the selection) is not what the user meant here.
      e.stopPropagation();
      e.preventDefault();
      setOpen(menu, false, 'opener');
    });
    popup.addEventListener('keydown', (e) => {
      const target = e.target as HTMLElement;
      // A select or a field inside the popup keeps its arrows.
      if (target.tagName !== 'BUTTON') return;
      const cmds = commandsIn(popup);
      const i = cmds.indexOf(target as HTMLButtonElement);
      let next: HTMLButtonElement | undefined;
      if (e.key === 'ArrowDown') next = cmds[(i + 1) % cmds.length];
      else if (e.key === 'ArrowUp') next = cmds[(i - 1 + cmds.length) % cmds.length];
      else if (e.key === 'Home') next = cmds[0];
      else if (e.key === 'End') next = cmds[cmds.length - 1];
      if (next) { e.preventDefault(); next.focus(); }
    });
    // A command closes its menu once it has run. The focus goes back to the menu's button unless the command
    // moved it (a dialog, Open URL's field): the popup it was in is gone.
    popup.addEventListener('click', (e) => {
      const b = (e.target as HTMLElement).closest('button');
      if (!b || !popup.contains(b)) return;
      const focusWasHere = popup.contains(document.activeElement);
      setOpen(menu, false, focusWasHere ? 'opener' : undefined);
    });
    // Tabbing out of an open menu closes it.
    menu.addEventListener('focusout', (e) => {
      const to = e.relatedTarget as Node | null;
      if (to && !menu.contains(to) && !popup.hidden) setOpen(menu, false);
    });
  }
  document.addEventListener('pointerdown', (e) => {
    for (const menu of menus.keys()) if (!menu.contains(e.target as Node)) setOpen(menu, false);
  }, true);
}

function slot(name: MenuSlot): HTMLElement {
  const s = document.querySelector<HTMLElement>(`[data-slot="${name}"]`);
  if (!s) throw new Error(`The page has no menu place "${name}" (index.html).`);
  return s;
}

/** Puts controls built at start-up into their place in a menu. */
export function menuEntries(name: MenuSlot, ...children: Node[]): HTMLElement {
  const s = slot(name);
  s.append(...children);
  return s;
}

/** The menu (button and popup) that a popover belongs beside, so it opens under that menu's button. */
export function menuOf(name: MenuName): HTMLElement {
  const m = document.querySelector<HTMLElement>(`.menu[data-menu="${name}"]`);
  if (!m) throw new Error(`The page has no ${name} menu (index.html).`);
  return m;
}

/**
 * Gives the focus back after a dialog that a command opened: to the command when it is on screen, else to the
 * button of the (closed) menu it is in.
 */
export function focusCommand(b: HTMLElement): void {
  if (b.getClientRects().length > 0) { b.focus(); return; }
  b.closest('.menu')?.querySelector<HTMLButtonElement>(':scope > .menu-button')?.focus();
}

/**
 * A box that floats under its menu's button, over the terrain view (which never moves for it): Open URL's form,
 * Copy link's field. Escape closes it; `outside` also closes it on a click elsewhere.
 */
export interface Popover { show(): void; hide(refocus?: boolean): void; readonly open: boolean }

export function popover(box: HTMLElement, opts: { outside?: boolean; onHide?: () => void; returnFocus?: () => HTMLElement | null } = {}): Popover {
  box.classList.add('popover');
  const hide = (refocus = false) => {
    if (box.hidden) return;
    box.hidden = true;
    opts.onHide?.();
    if (refocus) {
      const back = opts.returnFocus?.() ?? box.closest('.menu')?.querySelector<HTMLButtonElement>(':scope > .menu-button');
      back?.focus();
    }
  };
  box.addEventListener('keydown', (e) => {
    if (e.key !== 'Escape') return;
    e.stopPropagation();
    e.preventDefault();
    hide(true);
  });
  if (opts.outside) {
    document.addEventListener('pointerdown', (e) => { if (!box.contains(e.target as Node)) hide(); }, true);
  }
  return {
    show() { box.hidden = false; },
    hide,
    get open() { return !box.hidden; },
  };
}
