/**
 * Opening DEMs: from files (button or drop), from a URL (fetched whole when at most 64 MiB, else a COG read by range
 * requests; workers/read-remote.ts) and the built-in sample.
 * Reading happens in a worker; the page then picks the pyramid level that keeps the preview interactive, and fills
 * that level's voids as the "Fill voids at the edges too" choice says, with the function the exports use
 * (filledLevel), so the terrain shown is the terrain exported at that level.
 */
import { DemError, type Dem } from '../core/dem';
import { levelCount, levelForBudget } from '../core/pyramid';
import { filledLevel, type VoidFill } from '../core/voids';
import { track, type Store } from './store';
import type { DemOrigin, ReadRequest, WorkerReadRequest, WorkerReadResult } from './workers/protocol';
import { runWorker, WorkCancelled } from './workers/run';
import { describeDem } from './format';
import { fileNameOfUrl, hasCredentials } from '../core/project/remote-dem';

/** Vertices the interactive preview may have: SwiftShader (no GPU) stays usable at this size. */
export const PREVIEW_VERTEX_BUDGET = 400_000;
export const SAMPLE_URL = 'samples/fuji.tif';
export const SAMPLE_NAME = 'fuji.tif';
/** The sample as a project records its source (dem.source). */
export const SAMPLE_SOURCE = 'sample:fuji';

const voidFill = (all: boolean): VoidFill => (all ? 'all' : 'interior');

/** The level shown: pyramid level `level` of the DEM as read, voids filled as the choice says. */
export function shownLevel(full: Dem, level: number, fillAll: boolean): Dem {
  return filledLevel(full, level, voidFill(fillAll)).dem;
}

/** The DEM as read, and its origin: the request's, with the bytes of a remote file the worker fetched whole. */
async function readInWorker(req: ReadRequest, onProgress: (f: number) => void, signal: AbortSignal): Promise<{ full: Dem; origin?: DemOrigin }> {
  const worker = new Worker(new URL('./workers/read-dem.ts', import.meta.url), { type: 'module' });
  const { origin, ...msg } = req;
  // Bytes the origin keeps (to hash and store them for the project) are copied to the worker, not handed over.
  const transfer = msg.kind === 'bytes' && origin?.bytes !== msg.bytes ? [msg.bytes] : [];
  const read = await runWorker<WorkerReadResult>(worker, msg satisfies WorkerReadRequest, transfer, onProgress, signal);
  // So that the project on a small remote file is hashed from the one download that showed it.
  return { full: read.dem, origin: read.bytes && origin ? { ...origin, bytes: read.bytes } : origin };
}

/** A read the user stopped with Cancel; loadDem rejects with it, and the page shows no error for it. */
export class ReadCancelled extends DemError {}

/** The reads in flight: the progress bar's Cancel ends them (app.ts). */
const reads = new Set<AbortController>();

/** Whether a DEM is being read, so that the progress bar offers Cancel. */
export function isReading(): boolean {
  return reads.size > 0;
}

/** Stops every DEM read in flight by terminating its worker; the terrain and project shown stay as they are. */
export function cancelReading(): void {
  for (const r of reads) r.abort();
}

function errorMessage(e: unknown, name: string, req?: ReadRequest): string {
  // Offline, a remote read fails wherever it fails first (even the reading worker's own script may not load).
  if (req?.kind === 'url' && typeof navigator !== 'undefined' && navigator.onLine === false) {
    return `You are offline: ${name} on ${new URL(req.url).host} can be read once the connection is back.`;
  }
  if (e instanceof DemError) return e.message;
  return `${name} could not be opened: ${(e as Error)?.message ?? String(e)}`;
}

/** Reads a DEM and shows it; on failure the message goes to the page and the current terrain stays. */
export async function loadDem(store: Store, req: ReadRequest): Promise<void> {
  const label = `Reading ${req.name}`;
  const abort = new AbortController();
  await track(store, async () => {
    reads.add(abort); // before the progress bar shows, so that it shows with Cancel
    store.dispatch({ type: 'error', message: null });
    store.dispatch({ type: 'progress', progress: { label, fraction: 0 } });
    store.dispatch({ type: 'status', text: `${label}…` });
    try {
      const { full, origin } = await readInWorker(req, (fraction) => store.dispatch({ type: 'progress', progress: { label, fraction } }), abort.signal);
      const level = levelForBudget(full, PREVIEW_VERTEX_BUDGET);
      const dem = shownLevel(full, level, false); // a new DEM starts with the default: interior voids only
      store.dispatch({ type: 'demLoaded', fullDem: full, dem, level, levelCount: levelCount(full), origin });
      store.dispatch({ type: 'status', text: describeDem(full, dem, level) });
    } catch (e) {
      const cur = store.getState();
      const shown = cur.fullDem ? describeDem(cur.fullDem, cur.dem!, cur.level) : 'No terrain loaded.';
      if (e instanceof WorkCancelled) {
        const message = `Reading ${req.name} was cancelled.`;
        store.dispatch({ type: 'status', text: `${message} ${shown}` });
        throw new ReadCancelled(message);
      }
      const message = errorMessage(e, req.name, req);
      store.dispatch({ type: 'error', message });
      store.dispatch({ type: 'status', text: shown });
      throw new DemError(message);
    } finally {
      reads.delete(abort);
      store.dispatch({ type: 'progress', progress: null });
    }
  });
}

/** Shows another pyramid level of the loaded DEM; handles stay where they are (they are stored in CRS coordinates). */
export function changeLevel(store: Store, level: number): void {
  const s = store.getState();
  if (!s.fullDem || level === s.level) return;
  const n = levelCount(s.fullDem);
  const l = Math.max(0, Math.min(n - 1, Math.round(level)));
  const dem = shownLevel(s.fullDem, l, s.fillVoids);
  store.dispatch({ type: 'levelChanged', dem, level: l });
  store.dispatch({ type: 'status', text: describeDem(s.fullDem, dem, l) });
}

/** "Fill voids at the edges too" on or off: the level shown is prepared again from the DEM as read (handles, camera
 *  and everything else stay); the exports follow through the project's dem.fillVoids. */
export function setFillVoids(store: Store, all: boolean): void {
  const s = store.getState();
  if (!s.fullDem || all === s.fillVoids) return;
  const dem = shownLevel(s.fullDem, s.level, all);
  store.dispatch({ type: 'setFillVoids', value: all, dem });
  store.dispatch({ type: 'status', text: describeDem(s.fullDem, dem, s.level) });
}

/** Turns a set of chosen or dropped files into one read request: the DEM plus, for an ESRI grid, its .prj. */
export async function requestFromFiles(files: readonly File[]): Promise<ReadRequest> {
  const isPrj = (f: File) => /\.prj$/i.test(f.name);
  const dems = files.filter((f) => !isPrj(f));
  const prjFile = files.find(isPrj);
  if (dems.length === 0) {
    throw new DemError(`${prjFile?.name ?? 'The selection'} holds only a projection; choose the .asc grid together with its .prj.`);
  }
  if (dems.length > 1) {
    throw new DemError(`Choose one DEM at a time (you chose ${dems.map((f) => f.name).join(', ')}); an .asc may come with its .prj.`);
  }
  const dem = dems[0];
  const bytes = await dem.arrayBuffer(), prj = prjFile ? await prjFile.text() : undefined;
  return { kind: 'bytes', name: dem.name, bytes, prj, origin: { source: 'file', bytes, prj } };
}

export async function loadFiles(store: Store, files: readonly File[]): Promise<void> {
  let req: ReadRequest;
  try {
    req = await requestFromFiles(files);
  } catch (e) {
    store.dispatch({ type: 'error', message: errorMessage(e, 'The selection') });
    return;
  }
  await loadDem(store, req).catch(() => undefined);
}

export function urlRequest(url: string): ReadRequest {
  let u: URL;
  try {
    u = new URL(url, location.href);
  } catch {
    throw new DemError(`"${url}" is not a web address.`);
  }
  if (u.protocol !== 'https:' && u.protocol !== 'http:') throw new DemError(`${url} is not an http(s) address.`);
  if (hasCredentials(u)) throw new DemError(`The address on ${u.host} contains a user name or password; Berann does not send credentials written in an address.`);
  const name = fileNameOfUrl(u); // a malformed % escape is shown as written, not as "URI malformed"
  return { kind: 'url', name, url: u.href, origin: urlOrigin(u.href) };
}

/** A project records an https address itself; a plain-http file is kept in browser storage like a local file. */
export function urlOrigin(href: string): DemOrigin {
  return { source: href.startsWith('https:') ? href : 'file', url: href };
}

/** Bytes opened as a file of that name (window.berann.loadDemBytes): recorded as a local file, with its .prj. */
export function bytesRequest(bytes: ArrayBuffer | Uint8Array, name: string, prj?: string): ReadRequest {
  const buf = bytes instanceof Uint8Array ? bytes.slice().buffer : bytes.slice(0);
  return { kind: 'bytes', name, bytes: buf, prj, origin: { source: 'file', bytes: buf, prj } };
}

export async function loadSample(store: Store): Promise<void> {
  await track(store, async () => {
    store.dispatch({ type: 'progress', progress: { label: 'Fetching the Fuji sample', fraction: null } });
    try {
      const res = await fetch(SAMPLE_URL);
      if (!res.ok) throw new DemError(`The built-in sample ${SAMPLE_NAME} could not be fetched (HTTP ${res.status}).`);
      const bytes = await res.arrayBuffer();
      // The bytes go with the origin, so the project on the sample is hashed from them, not from a second fetch.
      await loadDem(store, { kind: 'bytes', name: SAMPLE_NAME, bytes, origin: { source: SAMPLE_SOURCE, bytes } });
    } catch (e) {
      store.dispatch({ type: 'progress', progress: null });
      if (e instanceof ReadCancelled) return; // the status line says so
      const message = e instanceof DemError ? e.message
        : `The built-in sample ${SAMPLE_NAME} could not be fetched (${(e as Error)?.message ?? String(e)}); open a DEM of your own.`;
      store.dispatch({ type: 'error', message });
    }
  });
}
