/**
 * The app's composition root: the store, the view, and the page's controls wired to them. The page's markup is in
 * index.html; the panels that depend on the state are built by src/ui/panels.
 */
import type { Handle } from '../core/handle';
import type { TerrainView, ViewMode } from '../render/contract';
import { createStore, type AppState, type Store, type Tool } from './store';
import { connectView } from './view-sync';
import { connectInteraction } from './interaction';
import { bytesRequest, cancelReading, isReading, loadDem, loadFiles, loadSample, urlRequest } from './loading';
import { buildParamsPanel } from './panels/params';
import { buildHandlesPanel } from './panels/handles';
import { buildTerrainPanel } from './panels/terrain';
import { buildViewsPanel } from './panels/views';
import { buildHelp, connectShortcuts } from './shortcuts';
import { goToFold } from './go-to-fold';
import { connectSelectionCommands, moveSelection, rotateSelection } from './selection-commands';
import { drapeFile } from './drape';
import { connectMenus, popover } from './menus';
import { modelSpaceFor, type ModelSpace } from '../core/model-space';

export interface BerannApi {
  store: Store;
  view: TerrainView;
  /** Opens a DEM from bytes as if it were a file of that name; rejects with the message shown in the page. */
  loadDemBytes(bytes: ArrayBuffer | Uint8Array, name: string, prj?: string): Promise<void>;
  /** Replaces all handles (CRS coordinates); resolves once the deformation is shown. */
  setHandles(handles: Handle[]): Promise<void>;
  getHandles(): Handle[];
  /** Resolves when a terrain is shown and no load, deformation or export is pending, after a rendered frame. */
  whenReady(): Promise<void>;
  /** The model space of the terrain shown, for converting handle coordinates in tests. */
  modelSpace(): ModelSpace | null;
  /** Shows the built-in sample. Start-up calls it only when no saved or linked project opens (src/ui/projects). */
  loadSample(): Promise<void>;
}

const $ = <T extends HTMLElement = HTMLElement>(id: string) => document.getElementById(id) as T;

export function startApp(createView: (container: HTMLElement) => TerrainView): BerannApi {
  const store = createStore();
  const viewport = $('viewport');
  const view = createView(viewport);
  const sync = connectView(store, view);

  // The page's busy/ready flag, the status line, the progress bar and the error line follow the state.
  const progressBox = $('progress'), progressBar = $('progress-bar'), progressLabel = $('progress-label');
  const fill = progressBar.firstElementChild as HTMLElement;
  // Cancel beside the bar while a DEM is read: terminates the reading worker (loading.ts), the terrain shown stays.
  const readCancel = Object.assign(document.createElement('button'), { type: 'button', id: 'progress-cancel', textContent: 'Cancel', title: 'Stop reading this DEM; the terrain shown stays', hidden: true });
  readCancel.addEventListener('click', cancelReading);
  progressBox.append(readCancel);
  const statusEl = $('status'), errorEl = $('error');
  const ready = (s: AppState) => s.dem !== null && s.pending === 0;
  errorEl.title = 'Click to dismiss';
  errorEl.addEventListener('click', () => store.dispatch({ type: 'error', message: null }));
  store.subscribe((s, prev) => {
    document.body.dataset.state = ready(s) ? 'ready' : 'busy';
    if (s.status !== prev.status) statusEl.textContent = s.status;
    if (s.error !== prev.error) errorEl.textContent = s.error ?? '';
    if (s.progress !== prev.progress) {
      progressBox.hidden = !s.progress;
      readCancel.hidden = !s.progress || !isReading();
      progressLabel.textContent = s.progress?.label ?? '';
      const f = s.progress?.fraction ?? null;
      progressBar.classList.toggle('indeterminate', f === null);
      if (f === null) progressBar.removeAttribute('aria-valuenow');
      else progressBar.setAttribute('aria-valuenow', String(Math.round(f * 100)));
      fill.style.width = f === null ? '' : `${Math.round(f * 100)}%`;
    }
  });

  // Opening DEMs: the button, drag and drop, a URL.
  const openInput = $<HTMLInputElement>('open-dem-input');
  $('open-dem').addEventListener('click', () => openInput.click());
  openInput.addEventListener('change', () => {
    const files = [...(openInput.files ?? [])];
    openInput.value = '';
    if (files.length) void loadFiles(store, files);
  });
  const dropHint = $('drop-hint');
  let dragDepth = 0;
  document.addEventListener('dragenter', (e) => { if (e.dataTransfer?.types.includes('Files')) { dragDepth++; dropHint.hidden = false; } });
  document.addEventListener('dragleave', () => { dragDepth = Math.max(0, dragDepth - 1); if (dragDepth === 0) dropHint.hidden = true; });
  document.addEventListener('dragover', (e) => e.preventDefault());
  document.addEventListener('drop', (e) => {
    e.preventDefault();
    dragDepth = 0;
    dropHint.hidden = true;
    const files = [...(e.dataTransfer?.files ?? [])];
    if (files.length) void loadFiles(store, files);
  });
  // The menus first: Open URL's form is a popover beside the File menu, over the terrain view.
  connectMenus();
  const urlForm = $<HTMLFormElement>('url-form'), urlInput = $<HTMLInputElement>('url-input'), urlBtn = $('open-url');
  const urlPopover = popover(urlForm, { onHide: () => urlBtn.setAttribute('aria-expanded', 'false') });
  const showUrlForm = (show: boolean, refocus = false) => {
    if (show) { urlPopover.show(); urlBtn.setAttribute('aria-expanded', 'true'); urlInput.focus(); }
    else urlPopover.hide(refocus);
  };
  urlBtn.addEventListener('click', () => showUrlForm(!urlPopover.open));
  $('url-cancel').addEventListener('click', () => showUrlForm(false, true));
  urlForm.addEventListener('submit', (e) => {
    e.preventDefault();
    try {
      const req = urlRequest(urlInput.value.trim());
      showUrlForm(false);
      void loadDem(store, req).catch(() => undefined);
    } catch (err) {
      store.dispatch({ type: 'error', message: (err as Error).message });
    }
  });

  // Tools, editing, view modes.
  const toolButtons = [...document.querySelectorAll<HTMLButtonElement>('button.tool')];
  for (const b of toolButtons) {
    b.addEventListener('click', () => {
      const t = b.dataset.tool as Tool;
      store.dispatch({ type: 'setTool', tool: store.getState().tool === t && t !== 'navigate' ? 'navigate' : t });
    });
  }
  const deleteSelected = () => {
    const sel = store.getState().selection;
    if (sel.length) {
      store.dispatch({ type: 'deleteHandles', ids: sel });
      store.dispatch({ type: 'status', text: `Deleted ${sel.length === 1 ? `handle ${sel[0]}` : `${sel.length} handles`}.` });
    }
  };
  const deleteBtn = $<HTMLButtonElement>('delete-handle'), resetBtn = $<HTMLButtonElement>('reset-handle');
  deleteBtn.addEventListener('click', deleteSelected);
  resetBtn.addEventListener('click', () => {
    const sel = store.getState().selection;
    if (sel.length) store.dispatch({ type: 'resetHandles', ids: sel });
  });
  const modeButtons = [...document.querySelectorAll<HTMLButtonElement>('button.mode')];
  for (const b of modeButtons) b.addEventListener('click', () => store.dispatch({ type: 'setViewMode', mode: b.dataset.mode as ViewMode }));
  const foldBtn = $<HTMLButtonElement>('go-to-fold');
  foldBtn.addEventListener('click', () => goToFold(store, view));
  const paneSel = $<HTMLSelectElement>('second-pane');
  paneSel.addEventListener('change', () => {
    store.dispatch({ type: 'setSecondPane', pane: paneSel.value === 'original' ? 'original' : 'map' });
    store.dispatch({ type: 'setViewMode', mode: 'split' }); // choosing what the right half shows means showing it
  });
  const originalBtn = $('show-original');
  originalBtn.addEventListener('click', () => store.dispatch({ type: 'setShowOriginal', value: !store.getState().showOriginal }));

  // Drape and export.
  const drapeInput = $<HTMLInputElement>('drape-input');
  const drapeBtn = $<HTMLButtonElement>('drape-image'), removeBtn = $<HTMLButtonElement>('remove-image');
  drapeBtn.addEventListener('click', () => drapeInput.click());
  drapeInput.addEventListener('change', () => {
    const f = drapeInput.files?.[0];
    drapeInput.value = '';
    if (f) void drapeFile(store, f);
  });
  removeBtn.addEventListener('click', () => store.dispatch({ type: 'setDrape', drape: null }));
  const exportSel = $<HTMLSelectElement>('export-resolution');
  exportSel.addEventListener('change', () => store.dispatch({ type: 'setExportResolution', value: exportSel.value as 'level' | 'full' }));
  // Its click runs the downloads' export worker (src/ui/downloads); here it is only enabled once a terrain is shown.
  const downloadBtn = $<HTMLButtonElement>('download-gltf');

  const renderControls = (s: AppState) => {
    for (const b of toolButtons) b.setAttribute('aria-pressed', String(b.dataset.tool === s.tool));
    for (const b of modeButtons) b.setAttribute('aria-pressed', String(b.dataset.mode === s.viewMode));
    originalBtn.setAttribute('aria-pressed', String(s.showOriginal));
    paneSel.value = s.secondPane;
    foldBtn.disabled = !(s.foldOver && s.foldOver.area > 0);
    deleteBtn.disabled = s.selection.length === 0;
    resetBtn.disabled = s.selection.length === 0;
    removeBtn.disabled = s.drape === null;
    drapeBtn.disabled = s.dem === null;
    downloadBtn.disabled = s.dem === null;
    exportSel.value = s.exportResolution;
  };
  store.subscribe((s) => renderControls(s));
  renderControls(store.getState());

  buildTerrainPanel(store, $('terrain-options'));
  buildParamsPanel(store, $('params'), $('overlays'), $('folded-area'));
  buildHandlesPanel(store, $('handles'));
  // Its own section, made here rather than in index.html, before the Handles section.
  const handlesSection = $('handles').closest('section');
  buildViewsPanel(store, view, handlesSection?.parentElement ?? $('handles').parentElement!, handlesSection);
  buildHelp(store, $('help-overlay'), $('shortcut-list'), $('help-close'), $('help'));
  connectSelectionCommands(store, $<HTMLButtonElement>('rotate-selection'), $<HTMLButtonElement>('move-selection'));
  connectShortcuts(store, {
    deleteSelected, goToFold: () => goToFold(store, view),
    rotateSelection: () => void rotateSelection(store), moveSelection: () => void moveSelection(store),
  });
  connectInteraction(store, view, viewport, $('box-select'));

  const whenReady = async (): Promise<void> => {
    for (;;) {
      const s = store.getState();
      if (ready(s)) {
        await sync.settled();
        await view.renderNow();
        if (ready(store.getState())) return;
      }
      await new Promise((r) => setTimeout(r, 50));
    }
  };

  const api: BerannApi = {
    store,
    view,
    loadDemBytes: (bytes, name, prj) => loadDem(store, bytesRequest(bytes, name, prj)),
    setHandles: (handles) => {
      store.dispatch({ type: 'setHandles', handles: handles.map((h) => ({ ...h, from: [...h.from], to: [...h.to] })) });
      return whenReady();
    },
    getHandles: () => store.getState().handles.map((h) => ({ ...h, from: [...h.from], to: [...h.to] })),
    whenReady,
    modelSpace: () => { const d = store.getState().dem; return d ? modelSpaceFor(d) : null; },
    loadSample: () => loadSample(store),
  };

  // No terrain yet: start-up (src/ui/projects) shows the saved or linked project directly, else the sample, so a
  // reload never flashes the sample before the project.
  return api;
}
