/** The "Projects" dialog: the saved projects with thumbnail, name, date and DEM; open, rename, duplicate, delete.
 *  A damaged record is listed as damaged, with why, and can only be deleted. */
import { demUnavailableMessage, storedBytes, type ProjectSummary } from '../persistence/storage';
import { button, el, formatBytes } from './dom';
import { focusCommand } from '../menus';
import type { ProjectMeta, ProjectSession } from './session';

const TOAST_MS = 30_000;

export function buildProjectsDialog(openBtn: HTMLButtonElement, session: ProjectSession, alert: (m: string) => void): void {
  const storage = session.storage;
  const list = el('ul', { class: 'project-list', 'aria-label': 'Saved projects' });
  const usage = el('p', { class: 'muted', id: 'projects-usage' });
  const close = button('Close');
  const dialog = el('div', { class: 'dialog projects-dialog', role: 'dialog', 'aria-modal': 'true', 'aria-labelledby': 'projects-title' },
    el('h2', { id: 'projects-title', text: 'Projects' }), list, usage, close);
  const overlay = el('div', { class: 'overlay' }, dialog);
  overlay.hidden = true;
  document.body.append(overlay);
  const toast = el('div', { class: 'toast', role: 'status' });
  toast.hidden = true;
  document.body.append(toast);
  let toastTimer: ReturnType<typeof setTimeout> | null = null;
  const thumbUrls: string[] = [];

  const hide = () => { overlay.hidden = true; focusCommand(openBtn); };
  close.addEventListener('click', hide);
  overlay.addEventListener('keydown', (e) => { if (e.key === 'Escape') { e.stopPropagation(); hide(); } });

  const render = async () => {
    await session.saver.flush();
    const projects = await storage.listProjects();
    for (const u of thumbUrls.splice(0)) URL.revokeObjectURL(u);
    list.replaceChildren(...projects.map(row));
    if (projects.length === 0) list.append(el('li', { text: 'No saved projects yet: open a DEM and start editing.' }));
    const u = await storage.usage();
    usage.textContent = `Storage used: ${formatBytes(u.bytes)}${u.quota ? ` of ${formatBytes(u.quota)}` : ''}${storage.persistent ? '' : ' (in memory only: not saved in this browser)'}.`;
  };

  const row = (p: ProjectSummary): HTMLLIElement => {
    const li = el('li', { class: 'project-row', 'aria-label': p.name });
    const src = p.thumbnail instanceof Blob ? URL.createObjectURL(p.thumbnail) : p.thumbnail;
    if (p.thumbnail instanceof Blob && src) thumbUrls.push(src);
    const img = src ? el('img', { src, alt: `Thumbnail of ${p.name}`, width: '96' }) : el('div', { class: 'thumb-empty', text: 'no picture' });
    const isOpen = session.meta?.id === p.id;
    const name = el('strong', { class: 'project-name', text: p.name + (isOpen ? ' (open)' : '') + (p.damaged ? ' (damaged)' : '') });
    const date = p.updated > 0 ? new Date(p.updated).toLocaleString() : 'date unknown';
    const info = el('span', { class: 'muted', text: [date, p.demName].filter(Boolean).join(' · ') });
    const openB = button('Open', `Open ${p.name}`);
    const renameB = button('Rename', `Rename ${p.name}`);
    const dupB = button('Duplicate', `Make a copy of ${p.name}`);
    const delB = button('Delete', `Delete ${p.name}`);
    const actions = p.damaged ? el('div', { class: 'row' }, delB) : el('div', { class: 'row' }, openB, renameB, dupB, delB);
    const text = el('div', { class: 'project-text' }, name, info);
    if (p.damaged) text.append(el('span', { class: 'damaged', role: 'note', text: `${p.damaged}. It cannot be opened; delete it to tidy the list.` }));
    text.append(actions);
    li.append(img, text);

    openB.addEventListener('click', async () => {
      hide();
      try {
        const stored = await storage.getProject(p.id);
        if (!stored) { alert(`The project ${p.name} is no longer saved.`); return; }
        let bytes: ArrayBuffer | undefined;
        if (stored.project.dem.source === 'file') {
          const found = await storage.lookupDem(stored.demSha256);
          if (found.kind !== 'stored') { alert(demUnavailableMessage(stored.name, stored.project.dem.name, found)); return; }
          bytes = await storedBytes(found.dem);
        }
        const note = await session.open(stored.project, { id: stored.id, demBytes: bytes, history: stored.project.history ?? stored.history });
        await storage.setLastProjectId(stored.id);
        if (note) alert(note);
      } catch (e) {
        alert(e instanceof Error ? e.message : String(e));
      }
    });
    renameB.addEventListener('click', () => {
      const input = el('input', { type: 'text', 'aria-label': 'Project name', value: p.name, maxlength: '200' });
      const save = button('Save name');
      const cancel = button('Cancel');
      const form = el('form', { class: 'row' }, input, save, cancel);
      save.type = 'submit';
      actions.replaceWith(form);
      input.select();
      cancel.addEventListener('click', () => void render());
      form.addEventListener('submit', async (e) => {
        e.preventDefault();
        const clean = input.value.trim();
        if (session.meta?.id === p.id) { session.meta.name = clean || undefined; await session.saver.flush(); }
        await storage.renameProject(p.id, clean);
        await render();
      });
    });
    dupB.addEventListener('click', async () => { await storage.duplicateProject(p.id); await render(); });
    delB.addEventListener('click', () => {
      const yes = button('Delete project', `Delete ${p.name} (can be undone for a while)`);
      const no = button('Keep');
      const confirm = el('div', { class: 'row confirm', role: 'group', 'aria-label': 'Confirm delete' },
        el('span', { text: `Delete ${p.name}?` }), yes, no);
      actions.replaceWith(confirm);
      yes.focus();
      no.addEventListener('click', () => void render());
      yes.addEventListener('click', async () => {
        const openMeta = session.meta?.id === p.id ? session.meta : null;
        if (openMeta) await session.saver.flush();
        if (!(await storage.deleteProject(p.id))) { alert(`${p.name} could not be deleted: it is no longer saved under its name.`); await render(); return; }
        // The open project stays on screen; its next edit saves it as a new project rather than reviving this one.
        if (openMeta) openMeta.id = null;
        showUndo(p, openMeta);
        await render();
      });
    });
    return li;
  };

  const showUndo = (p: ProjectSummary, openMeta: ProjectMeta | null) => {
    const undo = button('Undo delete', `Restore ${p.name}`);
    toast.replaceChildren(el('span', { text: `Deleted ${p.name}. ` }), undo);
    toast.hidden = false;
    if (toastTimer) clearTimeout(toastTimer);
    toastTimer = setTimeout(() => { toast.hidden = true; }, TOAST_MS);
    undo.addEventListener('click', async () => {
      toast.hidden = true;
      if (!(await storage.undeleteProject(p.id))) { alert(`${p.name} can no longer be restored.`); return; }
      // Only if the same project is still open and not saved anew meanwhile (another DEM or project opened since
      // has a meta of its own, which must not take over the restored id).
      if (openMeta && session.meta === openMeta && openMeta.id === null) { openMeta.id = p.id; void session.lock.take(p.id); }
      if (!overlay.hidden) await render();
    });
  };

  openBtn.addEventListener('click', async () => {
    overlay.hidden = false;
    await render();
    close.focus();
  });
}
