/**
 * The downloads of the open project — displacement GeoTIFF, deformed DEM, project JSON, PNG of the view — and
 * "Import project". Exports run in a Web Worker with the CLI's pipeline while the view keeps rendering; "Cancel"
 * terminates the worker.
 */
import { parseProject, serializeProject, type Project } from '../../core/project';
import type { ExportFormat } from '../../core/pipeline';
import { sha256Hex } from '../../core/sha256';
import type { BerannApi } from '../app';
import { encodedDrape } from '../drape';
import { triggerDownload } from './trigger';
import { runWorker } from '../workers/run';
import { button, el } from '../projects/dom';
import { menuEntries } from '../menus';
import { askForLinkedFile } from '../projects/link-file';
import { askToLoadRemoteDem } from '../projects/remote-consent';
import { linkedDemAddress } from '../../core/project/link';
import type { ProjectsApi } from '../projects';
import type { DownloadRequest } from './protocol';
import { captureView, type RgbaImage } from './png';
import { createPngOptions } from './png-options';
import type { PngJob } from './png-worker';
import { storedBytes } from '../persistence/storage';

const FORMATS: Record<ExportFormat, { suffix: string; type: string; what: string }> = {
  glb: { suffix: '.glb', type: 'model/gltf-binary', what: 'glTF' },
  displacement: { suffix: '-displacement.tif', type: 'image/tiff', what: 'displacement GeoTIFF' },
  dem: { suffix: '-deformed.tif', type: 'image/tiff', what: 'deformed DEM' },
};

export const baseName = (name: string) => name.replace(/\.[^.]+$/, '') || 'terrain';

export interface Downloads {
  /** Runs one export; resolves with the file's bytes, or null when cancelled. */
  exportFile(format: ExportFormat): Promise<Uint8Array | null>;
  cancel(): void;
}

declare global {
  interface Window { berannDownloads?: Downloads; berannPng?: { tileSide: number | undefined } }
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

  const label = el('span', { class: 'progress-label', id: 'downloads-label' });
  const bar = el('progress', { max: '1', 'aria-labelledby': 'downloads-label' });
  const cancelBtn = button('Cancel', 'Stop the export');
  const box = el('div', { class: 'downloads-progress', id: 'downloads-progress' }, label, bar, cancelBtn);
  box.hidden = true;
  (document.querySelector('footer.statusbar') ?? document.body).append(box);

  // The download in progress (one at a time); its cancel stops it where it can be stopped.
  let running: { cancel: () => void } | null = null;
  const setDisabled = () => {
    const s = store.getState();
    for (const b of [dispBtn, demBtn, projBtn, pngBtn]) b.disabled = !s.dem || running !== null;
  };
  store.subscribe(setDisabled);
  setDisabled();

  const exportFile = async (format: ExportFormat): Promise<Uint8Array | null> => {
    const s = store.getState();
    const session = projects.session;
    if (!s.fullDem || !session?.meta || running) return null;
    const level = s.exportResolution === 'full' ? 0 : s.level;
    const project = session.buildProject();
    const f = FORMATS[format];
    const fileName = baseName(s.fullDem.name) + f.suffix;
    const bytes = await session.demFileBytes();
    const req: DownloadRequest = {
      format, level, project, generator: 'Berann',
      source: bytes ? { bytes, name: s.fullDem.name } : { dem: { ...s.fullDem, elevations: s.fullDem.elevations.slice() } },
      texture: format === 'glb' && s.drape ? await encodedDrape(s.drape) : undefined,
    };
    const worker = new Worker(new URL('./export-worker.ts', import.meta.url), { type: 'module' });
    label.textContent = `Exporting ${fileName}`;
    bar.value = 0;
    box.hidden = false;
    try {
      const bytes = await new Promise<Uint8Array | null>((resolve, reject) => {
        running = { cancel: () => { worker.terminate(); resolve(null); } };
        setDisabled();
        runWorker<Uint8Array>(worker, req, 'dem' in req.source ? [req.source.dem.elevations.buffer as ArrayBuffer] : [req.source.bytes], (fraction, l) => {
          bar.value = fraction;
          if (l) label.textContent = `Exporting ${fileName}: ${l.toLowerCase()}`;
        }).then(resolve, reject);
      });
      if (bytes) {
        triggerDownload(bytes, fileName, f.type);
        store.dispatch({ type: 'status', text: `Exported ${fileName} (${(bytes.byteLength / 1e6).toFixed(1)} MB).` });
      } else {
        store.dispatch({ type: 'status', text: `Cancelled the ${f.what} export.` });
      }
      return bytes;
    } catch (e) {
      alert(`The ${f.what} export failed: ${(e as Error).message}`);
      return null;
    } finally {
      running = null;
      box.hidden = true;
      setDisabled();
    }
  };
  // "Download glTF" (the app's toolbar button) goes through the same worker, so its GLB is the CLI's.
  document.getElementById('download-gltf')!.addEventListener('click', () => void exportFile('glb'));
  const cancel = () => running?.cancel();
  cancelBtn.addEventListener('click', cancel);
  dispBtn.addEventListener('click', () => void exportFile('displacement'));
  demBtn.addEventListener('click', () => void exportFile('dem'));

  projBtn.addEventListener('click', () => {
    const s = store.getState();
    if (!s.fullDem || !projects.session?.meta) return;
    const text = serializeProject(projects.session.buildProject());
    triggerDownload(new TextEncoder().encode(text), `${baseName(projects.session.meta.name ?? s.fullDem.name)}.berann.json`, 'application/json');
  });

  pngBtn.addEventListener('click', async () => {
    const s = store.getState();
    const container = document.getElementById('viewport');
    if (!s.fullDem || !container || running) return;
    const choice = pngOptions.read();
    if ('problem' in choice) { alert(choice.problem); return; }
    const fileName = `${baseName(s.fullDem.name)}.png`;
    label.textContent = `Rendering ${fileName}`;
    bar.value = 0;
    cancelBtn.hidden = true; // tiles are quick and need the view; Cancel appears once the encoding runs in its worker
    box.hidden = false;
    running = { cancel: () => undefined };
    setDisabled();
    // The encoding (seconds at 4×) runs in a worker, so the page stays responsive and the export can be cancelled.
    const encodeInWorker = (img: RgbaImage, dpi: number) => new Promise<Uint8Array | null>((resolve, reject) => {
      const worker = new Worker(new URL('./png-worker.ts', import.meta.url), { type: 'module' });
      running = { cancel: () => { worker.terminate(); resolve(null); } };
      cancelBtn.hidden = false;
      const job: PngJob = { ...img, dpi };
      runWorker<Uint8Array>(worker, job, [img.data.buffer as ArrayBuffer]).then(resolve, reject);
    });
    try {
      const blob = await captureView(api.view, container, choice.size, choice.dpi, {
        tileSide: window.berannPng?.tileSide,
        includeHandles: choice.includeHandles,
        onProgress: (fraction, l) => { bar.value = fraction; label.textContent = `Rendering ${fileName}: ${l}`; },
      }, encodeInWorker);
      if (blob) triggerDownload(new Uint8Array(await blob.arrayBuffer()), fileName, 'image/png');
      else store.dispatch({ type: 'status', text: 'Cancelled the PNG.' });
    } catch (e) {
      alert((e as Error).message);
    } finally {
      running = null;
      box.hidden = true;
      cancelBtn.hidden = false;
      setDisabled();
    }
  });
  // Tests set a small tile side to force tiling at sizes the GPU could draw in one piece.
  window.berannPng = { tileSide: undefined };

  importBtn.addEventListener('click', () => importInput.click());
  importInput.addEventListener('change', async () => {
    const files = [...(importInput.files ?? [])];
    importInput.value = '';
    const json = files.find((f) => /\.json$/i.test(f.name));
    if (!json) { alert('Choose a project file (.json), with its DEM file if the project is on a local DEM.'); return; }
    let project: Project;
    try {
      project = parseProject(await json.text(), json.name);
    } catch (e) {
      alert((e as Error).message);
      return;
    }
    try {
      let bytes: ArrayBuffer | undefined;
      if (project.dem.source === 'file') {
        const demFile = files.find((f) => f !== json && !/\.prj$/i.test(f.name));
        if (demFile) {
          bytes = await demFile.arrayBuffer();
          if ((await sha256Hex(bytes)) !== project.dem.sha256) {
            alert(`${demFile.name} is not the DEM of ${json.name} (${project.dem.name}): its contents differ (SHA-256).`);
            return;
          }
        } else {
          const stored = await projects.storage.getDem(project.dem.sha256);
          if (stored) bytes = await storedBytes(stored);
          else bytes = (await askForLinkedFile(project.dem.name, project.dem.sha256)) ?? undefined;
          if (!bytes) return;
        }
        await projects.storage.putDem(project.dem.name, bytes);
      } else if (project.dem.source.startsWith('https://')) {
        // As for a link (docs/links.md): a file someone sent names the host, and nothing is fetched until Load.
        const address = linkedDemAddress(project.dem.source);
        if (!(await askToLoadRemoteDem(address))) {
          alert(`${json.name} was not opened: its DEM ${address.fileName} on ${address.host} was not loaded, and ${address.host} was not contacted.`);
          return;
        }
      }
      await projects.openProject(project, bytes);
    } catch (e) {
      alert((e as Error).message);
    }
  });

  window.berannDownloads = { exportFile, cancel };
  return window.berannDownloads;
}
