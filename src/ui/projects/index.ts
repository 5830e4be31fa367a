/**
 * Projects in the browser: autosave and reopening (session.ts), the "Projects" dialog (dialog.ts), undo/redo
 * (edit-history.ts) and "Copy link" (share.ts). Everything is added to the page here, beside the app's own controls,
 * so the app's modules need not know about storage.
 */
import './projects.css';
import type { BerannApi } from '../app';
import { openStorage, storedBytes, type ProjectStorage } from '../persistence/storage';
import { chooseStartup } from '../persistence/startup';
import { connectEditHistory, type EditHistory } from './edit-history';
import { ProjectSession } from './session';
import { button, el, isTyping } from './dom';
import { menuEntries } from '../menus';
import { buildProjectsDialog } from './dialog';
import { buildShare } from './share';
import { askForLinkedFile } from './link-file';
import { askToLoadRemoteDem } from './remote-consent';
import { linkedRemoteDem } from './remote-dem';
import { linkedDemAddress } from '../../core/project/link';
import type { Project } from '../../core/project';

export interface ProjectsApi {
  storage: ProjectStorage;
  session: ProjectSession;
  edits: EditHistory;
  /** Opens a project (an imported file, a link); resolves when it is shown. */
  openProject(project: Project, demBytes?: ArrayBuffer): Promise<void>;
  /** Resolves once every change so far is stored. */
  flush(): Promise<void>;
  /** Resolves once start-up (reopening the last or linked project) is done. */
  started: Promise<void>;
  /** Shows a sentence in the warning line (role="alert"). */
  alert(message: string): void;
}

/** A warning (role="alert") for storage failures and refused links, shown over the top of the 3D view rather than
 *  above it: a line in the page's flow would push the view down and change its size (the camera's aspect, a PNG's
 *  pixels) for as long as it shows. */
function alertBanner(): { show(text: string): void } {
  const box = el('div', { class: 'projects-alert', role: 'alert', id: 'projects-alert' });
  box.hidden = true;
  const text = el('span');
  const close = button('Dismiss', 'Hide this message');
  close.addEventListener('click', () => { box.hidden = true; });
  box.append(text, close);
  (document.getElementById('viewport') ?? document.body).append(box);
  return {
    show(t) {
      text.textContent = text.textContent && !box.hidden && !text.textContent.includes(t) ? `${text.textContent} ${t}` : t;
      box.hidden = false;
    },
  };
}

declare global {
  interface Window { berannProjects?: ProjectsApi }
}

/** Adds projects, undo/redo and links to the app; also sets window.berannProjects (for tests). */
export function startProjects(api: BerannApi): ProjectsApi {
  const banner = alertBanner();
  const edits = connectEditHistory(api.store, api.view);

  const undoBtn = button('Undo', 'Undo the last edit (Ctrl+Z)');
  const redoBtn = button('Redo', 'Redo the edit undone last (Ctrl+Shift+Z or Ctrl+Y)');
  const projectsBtn = button('Projects', 'Saved projects: open, rename, duplicate, delete');
  menuEntries('file-projects', projectsBtn);
  menuEntries('edit-history', undoBtn, redoBtn);
  const renderUndo = () => {
    const h = edits.history;
    undoBtn.disabled = !h.canUndo;
    redoBtn.disabled = !h.canRedo;
    undoBtn.title = h.undoLabel ? `Undo: ${h.undoLabel} (Ctrl+Z)` : 'Nothing to undo';
    redoBtn.title = h.redoLabel ? `Redo: ${h.redoLabel} (Ctrl+Shift+Z or Ctrl+Y)` : 'Nothing to redo';
  };
  edits.onChange(renderUndo);
  renderUndo();
  undoBtn.addEventListener('click', () => edits.undo());
  redoBtn.addEventListener('click', () => edits.redo());
  document.addEventListener('keydown', (e) => {
    if (!(e.ctrlKey || e.metaKey) || e.altKey || isTyping(e.target)) return;
    const k = e.key.toLowerCase();
    if (k === 'z' && !e.shiftKey) { edits.undo(); e.preventDefault(); }
    else if ((k === 'z' && e.shiftKey) || k === 'y') { edits.redo(); e.preventDefault(); }
  });

  // Start-up counts as pending work until the reopened project is shown: the page reads "busy" and whenReady()
  // waits. No terrain is shown before (startApp loads none): the saved or linked project loads its own DEM, and the
  // built-in sample only comes when there is nothing else to show, so a reload never shows the sample first.
  api.store.dispatch({ type: 'workStarted' });
  let held = true;
  const release = () => { if (held) { held = false; api.store.dispatch({ type: 'workEnded' }); } };
  let resolveStarted!: () => void;
  const started = new Promise<void>((r) => { resolveStarted = r; });
  const ctl: Partial<ProjectsApi> = { edits, started, alert: banner.show };

  void (async () => {
    const storage = await openStorage({ onWarning: (m) => banner.show(m) });
    if (storage.warning) banner.show(storage.warning);
    const session = new ProjectSession(api, storage, edits);
    session.restoring = true;
    session.held = 1;
    ctl.storage = storage;
    ctl.session = session;
    ctl.flush = () => session.flush();
    ctl.openProject = async (project, demBytes) => {
      const note = await session.open(project, { id: null, demBytes });
      if (note) banner.show(note);
      session.schedule();
      await session.saver.flush();
    };
    buildShare(session, banner.show);
    buildProjectsDialog(projectsBtn, session, banner.show);
    // The sample, when start-up has nothing else to show (no project, a refused link, a DEM that cannot be read).
    // Loaded while restoring, so that the session does not adopt it before start-up has chosen.
    const sampleIfNothingShown = async () => {
      if (api.store.getState().fullDem) return;
      const restoring = session.restoring;
      session.restoring = true;
      try {
        await api.loadSample();
        await session.settled();
      } finally {
        session.restoring = restoring;
      }
    };
    try {
      const start = await chooseStartup(storage, location.hash);
      if (start.message) banner.show(start.message);
      const c = start.choice;
      if (c.kind === 'link') {
        history.replaceState(null, '', location.pathname + location.search);
        let bytes: ArrayBuffer | undefined;
        let consented = true;
        let remoteNote: string | null = null;
        if (c.dem.kind === 'https') {
          // Nothing is requested from the link's host before the user, told which host it is, chooses Load.
          const address = linkedDemAddress(c.dem.url);
          session.held = 0;
          release();
          consented = await askToLoadRemoteDem(address);
          if (consented) {
            const label = `Fetching ${c.dem.name} from ${address.host}`;
            api.store.dispatch({ type: 'progress', progress: { label, fraction: null } });
            const got = await linkedRemoteDem(c.dem.url, c.dem.sha256, { name: c.dem.name, host: address.host })
              .finally(() => api.store.dispatch({ type: 'progress', progress: null }));
            bytes = got.bytes;
            remoteNote = got.note;
          } else {
            banner.show(`The linked DEM ${address.fileName} was not loaded: ${address.host} was not contacted, and the terrain shown is unchanged. Open the link again to load it.`);
          }
        } else if (c.dem.kind === 'file') {
          if (c.storedDem) bytes = await storedBytes(c.storedDem);
          else {
            // The page is usable while it asks.
            session.held = 0;
            release();
            bytes = (await askForLinkedFile(c.dem.name, c.dem.sha256)) ?? undefined;
          }
          if (bytes) await storage.putDem(c.dem.name, bytes);
        }
        if (consented && (c.dem.kind !== 'file' || bytes)) {
          const note = await session.open(c.project, { id: null, demBytes: bytes });
          if (remoteNote) banner.show(remoteNote);
          if (note) banner.show(note);
          session.schedule();
        } else {
          await sampleIfNothingShown();
          session.restoring = false;
          await session.adoptShownDem();
        }
      } else if (c.kind === 'last') {
        const bytes = c.dem ? await storedBytes(c.dem) : undefined;
        const note = await session.open(c.stored.project, { id: c.stored.id, demBytes: bytes, history: c.stored.project.history ?? c.stored.history });
        if (note) banner.show(note);
      } else {
        await sampleIfNothingShown();
        session.restoring = false;
        await session.adoptShownDem();
      }
    } catch (e) {
      banner.show(e instanceof Error ? e.message : String(e));
      await sampleIfNothingShown().catch(() => undefined);
      session.restoring = false;
      if (!session.meta) await session.adoptShownDem();
    } finally {
      session.restoring = false;
      session.held = 0;
      release();
      renderUndo();
      document.body.dataset.projects = 'ready';
      resolveStarted();
    }
  })().catch((e) => {
    banner.show(`Projects could not start: ${e instanceof Error ? e.message : String(e)}`);
    if (!api.store.getState().fullDem) void api.loadSample();
    release();
    resolveStarted();
  });
  window.berannProjects = ctl as ProjectsApi;
  return ctl as ProjectsApi;
}
