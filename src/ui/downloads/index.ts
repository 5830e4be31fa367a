/**
 * The downloads of the open project — glTF, displacement GeoTIFF, deformed DEM, project JSON, PNG of the view — and
 * "Import project": the menu entries and the progress line, bound to the work that lives in its own modules
 * (run-export.ts, png-download.ts, import-project.ts). Exports run in a Web Worker with the CLI's pipeline while the
 * view keeps rendering; "Cancel" terminates the worker.
 */
import { serializeProject } from '../../core/project';
import type { ExportFormat } from '../../core/pipeline';
import type { BerannApi } from '../app';
import { encodedDrape } from '../drape';
import { triggerDownload } from './trigger';
import { button, el } from '../projects/dom';
import { menuEntries } from '../menus';
import type { ProjectsApi } from '../projects';
import type { DownloadRequest } from './protocol';
import { createPngOptions } from './png-options';
import { baseName, DownloadSlot, FORMATS, runExport, type ExportDeps, type ProgressLine } from './run-export';
import { runPngDownload } from './png-download';
import { importProjectFiles } from './import-project';

export { baseName } from './run-export';

export interface Downloads {
  /** Runs one export; resolves with the file's bytes, or null when cancelled. */
  exportFile(format: ExportFormat): Promise<Uint8Array | null>;
  cancel(): void;
  /** Takes the menu entries and the progress line off the page and lets go of every listener. */
  dispose(): void;
}

declare global {
  interface Window { berannDownloads?: Downloads; berannPng?: { tileSide: number | undefined } }
}

/** The progress line in the status bar, with its Cancel button. */
function progressLine(onCancel: () => void): ProgressLine & { element: HTMLElement; dispose(): void } {
  const label = el('span', { class: 'progress-label', id: 'downloads-label' });
  const bar = el('progress', { max: '1', 'aria-labelledby': 'downloads-label' });
  const cancelBtn = button('Cancel', 'Stop the export');
  const box = el('div', { class: 'downloads-progress', id: 'downloads-progress' }, label, bar, cancelBtn);
  box.hidden = true;
  cancelBtn.addEventListener('click', onCancel);
  return {
    element: box,
    start(text, cancellable = true) { label.textContent = text; bar.value = 0; cancelBtn.hidden = !cancellable; box.hidden = false; },
    update(fraction, text) { bar.value = fraction; if (text) label.textContent = text; },
    cancellable(on) { cancelBtn.hidden = !on; },
    end() { box.hidden = true; cancelBtn.hidden = false; },
    dispose() { cancelBtn.removeEventListener('click', onCancel); box.remove(); },
  };
}

export function startDownloads(api: BerannApi, projects: ProjectsApi): Downloads {
  const alert = projects.alert;
  const store = api.store;
  const dispBtn = button('Download displacement GeoTIFF', 'The displacement (dx, dy, dz in metres per grid point) as a 3-band float GeoTIFF, at the export resolution');
  const demBtn = button('Download deformed DEM', 'The deformed terrain as a GeoTIFF DEM on the original grid, at the export resolution');
  const projBtn = button('Download project', 'The project file (JSON): handles, parameters, view and undo history; open it with "Import project" or the CLI');
  const pngBtn = button('Download PNG', 'The terrain view as a PNG image, at the size and DPI chosen below; without the handles unless "Include handles" is on');
  const pngOptions = createPngOptions(document.getElementById('viewport')!);
  const importBtn = button('Import project', 'Open a project file (.json); for a project on a local DEM, choose its DEM file together with it');
  const importInput = el('input', { type: 'file', multiple: '', accept: '.json,.tif,.tiff,.hgt,.asc,.prj,.png', 'aria-label': 'Project file', hidden: '' });
  // File: Import project, Download project; Export: the files made from the terrain, and the PNG's size.
  menuEntries('file-import', importBtn, importInput);
  menuEntries('file-project-download', projBtn);
  menuEntries('export-downloads', dispBtn, demBtn, pngBtn);
  menuEntries('export-settings', pngOptions.element);

  // One download at a time; the buttons wait while one runs.
  const setDisabled = () => {
    const s = store.getState();
    for (const b of [dispBtn, demBtn, projBtn, pngBtn]) b.disabled = !s.dem || slot.busy;
  };
  const slot = new DownloadSlot(setDisabled);
  const progress = progressLine(() => slot.cancel());
  (document.querySelector('footer.statusbar') ?? document.body).append(progress.element);
  const unsubscribe = store.subscribe(setDisabled);
  setDisabled();

  const status = (text: string) => store.dispatch({ type: 'status', text });
  const exportDeps: ExportDeps = {
    slot, progress, status, alert, deliver: triggerDownload,
    startWorker: () => new Worker(new URL('./export-worker.ts', import.meta.url), { type: 'module' }),
    async prepare(format) {
      const s = store.getState();
      const session = projects.session;
      if (!s.fullDem || !session?.meta) return null;
      const bytes = await session.demFileBytes();
      const request: DownloadRequest = {
        format, level: s.exportResolution === 'full' ? 0 : s.level, project: session.buildProject(), generator: 'Berann',
        source: bytes ? { bytes, name: s.fullDem.name } : { dem: { ...s.fullDem, elevations: s.fullDem.elevations.slice() } },
        texture: format === 'glb' && s.drape ? await encodedDrape(s.drape) : undefined,
      };
      return { request, fileName: baseName(s.fullDem.name) + FORMATS[format].suffix };
    },
  };
  const exportFile = (format: ExportFormat) => runExport(format, exportDeps);

  const downloadProject = () => {
    const s = store.getState();
    if (!s.fullDem || !projects.session?.meta) return;
    const text = serializeProject(projects.session.buildProject());
    triggerDownload(new TextEncoder().encode(text), `${baseName(projects.session.meta.name ?? s.fullDem.name)}.berann.json`, 'application/json');
  };
  const downloadPng = () => {
    const s = store.getState();
    const container = document.getElementById('viewport');
    if (!s.fullDem || !container) return;
    void runPngDownload({
      slot, progress, status, alert, deliver: triggerDownload, view: api.view, container, options: pngOptions,
      fileName: `${baseName(s.fullDem.name)}.png`, tileSide: window.berannPng?.tileSide,
    });
  };
  const importFiles = () => {
    const files = [...(importInput.files ?? [])];
    importInput.value = '';
    void importProjectFiles(files, { projects });
  };

  // "Download glTF" (the app's toolbar button) goes through the same worker, so its GLB is the CLI's.
  const gltfBtn = document.getElementById('download-gltf')!;
  const bindings: Array<[EventTarget, string, () => void]> = [
    [gltfBtn, 'click', () => void exportFile('glb')],
    [dispBtn, 'click', () => void exportFile('displacement')],
    [demBtn, 'click', () => void exportFile('dem')],
    [projBtn, 'click', downloadProject],
    [pngBtn, 'click', downloadPng],
    [importBtn, 'click', () => importInput.click()],
    [importInput, 'change', importFiles],
  ];
  for (const [target, type, listener] of bindings) target.addEventListener(type, listener);
  // Tests set a small tile side to force tiling at sizes the GPU could draw in one piece.
  window.berannPng = { tileSide: undefined };

  const downloads: Downloads = {
    exportFile,
    cancel: () => slot.cancel(),
    dispose() {
      for (const [target, type, listener] of bindings) target.removeEventListener(type, listener);
      unsubscribe();
      progress.dispose();
      pngOptions.dispose();
      for (const e of [dispBtn, demBtn, projBtn, pngBtn, importBtn, importInput, pngOptions.element]) e.remove();
      if (window.berannDownloads === downloads) delete window.berannDownloads;
      delete window.berannPng;
    },
  };
  window.berannDownloads = downloads;
  return downloads;
}
