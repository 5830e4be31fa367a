/**
 * "Copy link": the open project in the URL's fragment, copied to the clipboard and shown in a field to copy by hand.
 * The field is a popover under the File menu, over the terrain view, so showing it never resizes the view.
 */
import { LinkError, projectUrl } from '../../core/project/link';
import { button, el } from './dom';
import { menuEntries, menuOf, popover } from '../menus';
import type { ProjectSession } from './session';

export function buildShare(session: ProjectSession, alert: (m: string) => void): void {
  const copyBtn = button('Copy link', 'Copy a link that opens this project (terrain, handles, view) in another browser');
  const field = el('input', { type: 'text', readonly: '', 'aria-label': 'Share link', class: 'share-link', id: 'share-link' });
  const note = el('span', { class: 'muted', 'aria-live': 'polite' });
  // Not "Close": the dialogs' Close buttons keep that name to themselves while this box stays open beside them.
  const hideBtn = button('×', 'Hide the link (Escape)', { 'aria-label': 'Hide share link', class: 'popover-close' });
  const box = el('div', { class: 'share-popover', role: 'group', 'aria-label': 'Share link box' }, field, note, hideBtn);
  box.hidden = true;
  const pop = popover(box, { outside: true });
  menuEntries('file-share', copyBtn);
  menuOf('File').append(box);
  hideBtn.addEventListener('click', () => pop.hide(true));
  copyBtn.addEventListener('click', () => {
    if (!session.meta) { alert('Open a DEM first: there is no project to link to.'); return; }
    let url: string;
    try {
      const base = location.href.replace(/#.*$/, '');
      url = projectUrl(base, session.buildProject());
    } catch (e) {
      alert(e instanceof LinkError ? e.message : `The link could not be made: ${(e as Error).message}`);
      return;
    }
    field.value = url;
    note.textContent = '';
    pop.show();
    field.focus();
    field.select();
    // The clipboard may be refused (no permission, no focus); the field still shows the link.
    void navigator.clipboard?.writeText(url).then(() => { note.textContent = 'Copied'; }, () => { note.textContent = 'Copy it from the field'; });
  });
}
