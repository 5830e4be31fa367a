/** "Copy link": the open project in the URL's fragment, copied to the clipboard and shown in a field to copy by hand. */
import { LinkError, projectUrl } from '../../core/project/link';
import { button, el } from './dom';
import type { ProjectSession } from './session';

export function buildShare(group: HTMLElement, session: ProjectSession, alert: (m: string) => void): void {
  const copyBtn = button('Copy link', 'Copy a link that opens this project (terrain, handles, view) in another browser');
  const field = el('input', { type: 'text', readonly: '', 'aria-label': 'Share link', class: 'share-link', id: 'share-link' });
  field.hidden = true;
  group.append(copyBtn, field);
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
    field.hidden = false;
    field.select();
    // The clipboard may be refused (no permission, no focus); the field still shows the link.
    void navigator.clipboard?.writeText(url).catch(() => undefined);
  });
}
