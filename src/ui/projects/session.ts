/**
 * The open project: which DEM it is on, where that DEM came from, its id in browser storage. Every edit, parameter,
 * camera move or drape is autosaved (within a second, docs/storage.md); at start the linked or last project is
 * reopened exactly (handles, parameters, view, texture, undo history). It learns what happened from events that carry
 * their cause: the store's demLoaded action brings the DEM's origin (loading.ts), the view's camerachange the moves.
 */
import { newProject, withHandles, paramsOf, handlesOf, type DemReference, type Project, type SavedView, type ViewSection } from '../../core/project';
import { bendingOf, fillVoidsOf, withBending, withFillVoids } from '../../core/project';
import { isFlatBending } from '../../core/bending';
import { sha256Hex } from '../../core/sha256';
import { fingerprintRemoteDem } from './remote-dem';
import type { BerannApi } from '../app';
import { changeLevel, loadDem, setFillVoids, SAMPLE_NAME, SAMPLE_SOURCE, SAMPLE_URL } from '../loading';
import type { DemOrigin } from '../workers/protocol';
import { encodedDrape } from '../drape';
import type { AppState } from '../store';
import { Autosaver, flushOnHide } from '../persistence/autosave';
import { storedBytes, type ProjectStorage } from '../persistence/storage';
import type { EditHistory } from './edit-history';
import { ProjectLock } from './lock';

export { SAMPLE_SOURCE } from '../loading';
const THUMB_EVERY_MS = 4000;
/** At most this often is a moving camera saved (an orbit emits a camerachange per pointer move). */
const CAMERA_SAVE_MS = 250;

export interface TextureRef { name: string; sha256: string; mimeType: 'image/png' | 'image/jpeg' }

/** What is known about the open project besides the store's state. */
export interface ProjectMeta {
  /** Storage id; null until first saved. */
  id: string | null;
  name?: string;
  dem: DemReference;
  texture?: TextureRef;
  /** The stored .prj of an ESRI grid (by SHA-256), saved in the project's view section. */
  prjSha256?: string;
}


export class ProjectSession {
  meta: ProjectMeta | null = null;
  /** Set while a project is being put on screen: its own actions are not edits and not a new DEM. */
  restoring = false;
  readonly saver: Autosaver<{ meta: ProjectMeta; project: Project }>;
  /** The DEM shown and where it came from (its demLoaded action), until a project is made on it or opened. Kept
   *  while restoring too: start-up shows the sample that way and adopts it afterwards. */
  private shownOrigin: { dem: NonNullable<AppState['fullDem']>; origin?: DemOrigin } | null = null;
  /** A camera move not yet scheduled for saving (CAMERA_SAVE_MS). */
  private cameraTimer: ReturnType<typeof setTimeout> | null = null;
  private thumbAt = 0;
  private readonly savedListeners: Array<() => void> = [];

  constructor(readonly api: BerannApi, readonly storage: ProjectStorage, readonly edits: EditHistory) {
    this.saver = new Autosaver((snap) => this.write(snap.meta, snap.project), {
      onError: (e) => storage.warn(`Saving the project failed (${e instanceof Error ? e.message : String(e)}).`, false),
    });
    flushOnHide(this.saver);
    api.store.subscribe((s, prev, a) => {
      if (a.type === 'demLoaded') {
        this.shownSha = null;
        this.shownOrigin = { dem: a.fullDem, origin: a.origin };
        if (this.restoring) return;
        // From here on the state on screen is the new DEM's, so no project is open until adoptShownDem makes one
        // (schedule() refuses saves meanwhile: listeners called before this one may already have asked). A save
        // already scheduled still holds the old project's own state and is written by adoptShownDem's flush.
        this.meta = null;
        this.adopting = this.adoptShownDem(s).catch(() => undefined);
        return;
      }
      if (this.restoring || !this.meta) return;
      if (a.type === 'setDrape') void this.drapeChanged(s);
      if (s.handles !== prev.handles || s.params !== prev.params || s.exaggeration !== prev.exaggeration || s.fov !== prev.fov
        || s.viewMode !== prev.viewMode || s.level !== prev.level || s.bending !== prev.bending || s.fillVoids !== prev.fillVoids
        || s.views !== prev.views || s.overlays !== prev.overlays) this.schedule();
    });
    // Orbit, pan and zoom, saved views, Go to fold: the view says when its camera moves. A project being put on
    // screen sets its own camera, which is not a change to save.
    api.view.on('camerachange', () => {
      if (this.restoring || !this.meta || this.cameraTimer !== null) return;
      this.cameraTimer = setTimeout(() => this.saveCamera(), CAMERA_SAVE_MS);
    });
    // The gesture's last position at once, rather than at the next tick of the throttle.
    api.view.on('gestureend', () => { if (this.cameraTimer !== null) this.saveCamera(); });
    edits.onChange(() => { if (!this.restoring && this.meta) this.schedule(); });
  }

  private saveCamera(): void {
    if (this.cameraTimer !== null) clearTimeout(this.cameraTimer);
    this.cameraTimer = null;
    if (!this.restoring && this.meta) this.schedule();
  }

  onSaved(l: () => void): void { this.savedListeners.push(l); }

  /** A newly opened DEM being stored and made a project (hashing a big file takes a moment). */
  adopting: Promise<void> = Promise.resolve();

  /** Resolves once every change so far is stored, including a project for a DEM just opened. */
  async flush(): Promise<void> {
    if (this.cameraTimer !== null) this.saveCamera();
    await this.adopting;
    await this.saver.flush();
  }

  /** The open project as a project file would hold it (view, texture and undo history included). */
  buildProject(meta: ProjectMeta = this.meta!): Project {
    const s = this.api.store.getState();
    const base = newProject(meta.dem, meta.name);
    const p: Project = withFillVoids(withHandles({ ...base, deformation: { ...s.params } }, s.handles), s.fillVoids ? 'all' : 'interior');
    const view: ViewSection = {
      camera: this.api.view.getCamera(), exaggeration: s.exaggeration, fov: s.fov, viewMode: s.viewMode, level: s.level,
      overlays: { vectors: s.overlays.vectors, foldOver: s.overlays.foldOver, originalContours: s.overlays.originalContours },
    };
    if (meta.prjSha256) view.demPrjSha256 = meta.prjSha256;
    p.view = JSON.parse(JSON.stringify(view)) as ViewSection;
    // Written only when there are some, so a project without saved views keeps the bytes it had before they existed.
    if (s.views.length) p.views = JSON.parse(JSON.stringify(s.views)) as Project['views'];
    if (meta.texture) p.texture = { ...meta.texture };
    p.history = this.edits.toJSON() as unknown as Record<string, unknown>;
    return isFlatBending(s.bending) ? p : withBending(p, s.bending);
  }

  schedule(): void {
    // Only while the terrain on screen is the open project's: between another DEM's arrival and its adoption as a
    // new project, listeners that react to the arrival (the undo history starting over, a camera move) would
    // otherwise save the new terrain's empty work over the old project.
    if (!this.meta || this.api.store.getState().fullDem !== this.metaDem) return;
    this.saver.schedule({ meta: this.meta, project: this.buildProject() });
  }

  /** The DEM (the store's fullDem) that `meta` describes. */
  private metaDem: AppState['fullDem'] = null;
  /** The lock on the open project, so that no other tab saves over it (lock.ts). */
  readonly lock = new ProjectLock();

  private async write(meta: ProjectMeta, project: Project): Promise<void> {
    let thumbnail: string | undefined;
    if (Date.now() - this.thumbAt > THUMB_EVERY_MS || meta.id === null) {
      thumbnail = await this.thumbnail();
      this.thumbAt = Date.now();
    }
    const first = meta.id === null;
    const summary = await this.storage.saveProject({ id: meta.id ?? undefined, project, history: null, thumbnail });
    meta.id = summary.id;
    if (first && this.meta === meta) {
      // A new id, so normally free; should another tab have opened it in the instant since, the next save here
      // makes a project of its own rather than share it.
      if (!(await this.lock.take(summary.id))) { meta.id = null; return; }
      await this.storage.setLastProjectId(summary.id);
    }
    for (const l of this.savedListeners) l();
  }

  /** A small snapshot of the terrain view, as a JPEG data URL. */
  async thumbnail(): Promise<string | undefined> {
    const canvas = document.querySelector<HTMLCanvasElement>('#viewport canvas');
    if (!canvas || !canvas.width) return undefined;
    try {
      await this.api.view.renderNow();
      const w = 160, h = Math.max(1, Math.round((160 * canvas.height) / canvas.width));
      const c = document.createElement('canvas');
      c.width = w; c.height = h;
      c.getContext('2d')!.drawImage(canvas, 0, 0, w, h);
      return c.toDataURL('image/jpeg', 0.7);
    } catch {
      return undefined;
    }
  }

  /** A copy of the open project's DEM file, when the page can get it (the sample, a stored local file), else null. */
  async demFileBytes(): Promise<ArrayBuffer | null> {
    const dem = this.meta?.dem;
    if (!dem) return null;
    try {
      if (dem.source.startsWith('sample:')) return await fetch(SAMPLE_URL).then((r) => r.arrayBuffer());
      const stored = await this.storage.getDem(dem.sha256);
      if (!stored) return null;
      return await storedBytes(stored);
    } catch {
      return null;
    }
  }

  /** A DEM the user opened: a new project on it, recorded by the origin its demLoaded action brought. Local files
   *  are stored (once, by SHA-256) so it can reopen. */
  async adoptShownDem(s: AppState = this.api.store.getState()): Promise<void> {
    if (!s.fullDem) return;
    if (this.cameraTimer !== null) this.saveCamera();
    await this.saver.flush();
    const name = s.fullDem!.name;
    const origin = this.shownOrigin?.dem === s.fullDem ? this.shownOrigin.origin : undefined;
    if (this.shownOrigin?.dem === s.fullDem) this.shownOrigin = null; // its bytes are not held longer than needed
    this.meta = null;
    let dem: DemReference;
    let prjSha256: string | undefined;
    if (origin?.url && !origin.bytes) {
      // Read by range requests, so the page does not hold the file: over 64 MiB, or its size unknown to the reader
      // (a small one came with its bytes: below). A big COG is identified, not downloaded (remote-dem.ts); one whose
      // HEAD says it is small after all (a host that hides Content-Range) is fetched whole to be hashed.
      const print = await fingerprintRemoteDem(origin.url);
      // A plain-http file can only reopen from storage, which needs its bytes; a big one is named but not stored.
      const sha256 = print.kind === 'whole' && origin.source === 'file' ? await this.storage.putDem(name, print.bytes) : print.sha256;
      dem = { name, sha256, source: origin.source };
      // A file too large to hash is recorded by what identified it, so the CLI can recognise it by its size.
      if (print.kind === 'identity' && origin.source.startsWith('https://')) {
        dem.remote = { ...(print.size !== undefined ? { size: print.size } : {}), ...(print.version !== undefined ? { version: print.version } : {}) };
      }
    } else if (origin?.bytes) {
      // The bytes the read was given or fetched (a local file, the sample, a remote file of at most 64 MiB), not read
      // again.
      const bytes = origin.bytes;
      const sha256 = origin.source === 'file' ? await this.storage.putDem(name, bytes) : await sha256Hex(bytes);
      dem = { name, sha256, source: origin.source };
      // An ESRI grid's projection comes in its own .prj file: store it too, so the grid reopens with its CRS.
      const prj = origin.prj;
      if (prj) prjSha256 = await this.storage.putDem(`${name}.prj`, new TextEncoder().encode(prj).buffer as ArrayBuffer);
    } else {
      return; // A DEM of unknown origin cannot be reopened; leave it unsaved.
    }
    if (this.api.store.getState().fullDem !== s.fullDem) return;
    this.shownSha = dem.sha256;
    this.meta = { id: null, dem, prjSha256 };
    this.metaDem = s.fullDem;
    this.lock.release();
    this.edits.reset();
    this.schedule();
  }

  private async drapeChanged(s: AppState): Promise<void> {
    const meta = this.meta;
    if (!meta) return;
    if (!s.drape) { meta.texture = undefined; this.schedule(); return; }
    try {
      const enc = await encodedDrape(s.drape);
      const sha256 = await this.storage.putDem(`texture ${s.drape.name}`, enc.bytes.slice().buffer);
      meta.texture = { name: s.drape.name, sha256, mimeType: enc.mimeType };
      this.schedule();
    } catch { /* the drape stays shown; it is just not saved */ }
  }

  /** Pieces of the store's pending work that are start-up itself (the page reads "busy" until the project that
   *  reopens is shown, so nobody edits the sample meanwhile). */
  held = 0;

  /** Waits until nothing else loads or deforms, and a frame is drawn when a terrain is shown. At start-up nothing
   *  is shown yet (the project that opens loads its own DEM, startProjects), so it does not wait for a terrain. */
  async settled(): Promise<void> {
    for (;;) {
      const st = this.api.store.getState();
      if (st.pending - this.held <= 0) break;
      await new Promise((r) => setTimeout(r, 50));
    }
    if (this.api.store.getState().dem) await this.api.view.renderNow();
  }

  /**
   * Shows a project: loads its DEM when another one is shown (`demBytes` for a local file), then its parameters,
   * handles, view, texture and history. Returns a sentence about anything that could not be restored, or null.
   */
  async open(project: Project, opts: { id: string | null; demBytes?: ArrayBuffer; history?: unknown }): Promise<string | null> {
    if (this.cameraTimer !== null) this.saveCamera();
    await this.saver.flush();
    const notes: string[] = [];
    const before = { meta: this.meta, dem: this.metaDem };
    let demBefore: AppState['fullDem'] = null; // the DEM on screen when this began
    let shown = false; // whether anything of the project has been put on screen
    this.restoring = true;
    this.meta = null;
    try {
      await this.settled();
      const st = this.api.store.getState();
      demBefore = st.fullDem;
      const src = project.dem.source;
      if (this.shownSha !== project.dem.sha256 || !st.fullDem) {
        if (opts.demBytes) await this.api.loadDemBytes(opts.demBytes, project.dem.name, await this.storedPrj(project));
        else if (src.startsWith('sample:')) {
          const bytes = await fetch(SAMPLE_URL).then((r) => r.arrayBuffer());
          if ((await sha256Hex(bytes)) !== project.dem.sha256) notes.push(`The built-in sample differs from the one this project was made on; handles may be misplaced.`);
          await loadDem(this.api.store, { kind: 'bytes', name: SAMPLE_NAME, bytes, origin: { source: SAMPLE_SOURCE, bytes } });
        } else if (src.startsWith('https://')) {
          // By range requests; the project's own name for the file, so an odd escape in the address cannot fail here.
          await loadDem(this.api.store, { kind: 'url', name: project.dem.name, url: src, origin: { source: src, url: src } });
        } else {
          throw new Error(`${project.dem.name} is not stored in this browser; open it with "Open DEM" first.`);
        }
        await this.settled();
      }
      this.shownSha = project.dem.sha256;
      const view = project.view ?? {};
      const store = this.api.store;
      shown = true;
      this.edits.quietly(() => {
        store.dispatch({ type: 'setParams', params: paramsOf(project) });
        store.dispatch({ type: 'setHandles', handles: handlesOf(project) });
        store.dispatch({ type: 'setBending', bending: bendingOf(project) });
        store.dispatch({ type: 'setViews', views: JSON.parse(JSON.stringify(project.views ?? [])) as SavedView[] });
        store.dispatch({ type: 'select', ids: [] });
        // A toggle the project does not mention is off, as in a new project.
        const o = view.overlays ?? {};
        store.dispatch({ type: 'setOverlays', overlays: { vectors: o.vectors === true, foldOver: o.foldOver === true, originalContours: o.originalContours === true } });
        // Before the level, so that changeLevel prepares the project's level with the project's void filling.
        setFillVoids(store, fillVoidsOf(project) === 'all');
        if (typeof view.exaggeration === 'number') store.dispatch({ type: 'setExaggeration', value: view.exaggeration });
        if (typeof view.fov === 'number') store.dispatch({ type: 'setFov', value: view.fov });
        if (view.viewMode === 'perspective' || view.viewMode === 'map' || view.viewMode === 'split') store.dispatch({ type: 'setViewMode', mode: view.viewMode });
        if (typeof view.level === 'number') changeLevel(store, view.level);
      });
      await this.settled();
      if (view.camera && typeof view.camera === 'object') this.api.view.setCamera(view.camera);
      const texture = await this.restoreTexture(project);
      if (texture) notes.push(texture);
      const reason = this.edits.restore(opts.history ?? project.history ?? null);
      if (reason && (opts.history ?? project.history)) notes.push(reason);
      await this.settled();
      // The project's own DEM: its origin is the project's dem reference, not needed any more.
      this.shownOrigin = null;
      const tex = project.texture as TextureRef | undefined;
      const prjSha = project.view?.demPrjSha256;
      let id = opts.id, name = project.name;
      if (id === null) this.lock.release();
      else if (!(await this.lock.take(id))) {
        // Open in another tab: saving here would overwrite that tab's work (and it ours). Work on a copy instead.
        name = `${project.name ?? project.dem.name} (copy)`;
        notes.push(`This project is open in another tab; here you work on a copy, saved as "${name}".`);
        id = null;
        this.lock.release();
      }
      this.meta = {
        id, name, dem: { ...project.dem }, texture: tex && this.textureShown ? { ...tex } : undefined,
        prjSha256: typeof prjSha === 'string' ? prjSha : undefined,
      };
      this.metaDem = this.api.store.getState().fullDem;
      if (id === null && opts.id !== null) this.schedule(); // the copy exists at once, not only after an edit
    } catch (e) {
      const fullDem = this.api.store.getState().fullDem;
      if (!shown && fullDem === before.dem) {
        // The project could not be shown (its DEM is missing or unreadable): the one on screen stays open and saved.
        if (before.meta) { this.meta = before.meta; this.metaDem = before.dem; }
      } else if (fullDem && (shown || fullDem !== demBefore)) {
        // Part of it is on screen: keep that as a new project, so that it overwrites neither this one nor the last.
        this.meta = { id: null, name: project.name, dem: { ...project.dem } };
        this.metaDem = fullDem;
        this.lock.release();
      }
      throw e;
    } finally {
      this.restoring = false;
    }
    return notes.length ? notes.join(' ') : null;
  }

  /** The SHA-256 of the DEM shown, when known (so reopening a project on the same DEM does not read it again). */
  private shownSha: string | null = null;
  private textureShown = false;

  private async storedPrj(project: Project): Promise<string | undefined> {
    const sha = project.view?.demPrjSha256;
    if (typeof sha !== 'string') return undefined;
    const stored = await this.storage.getDem(sha);
    if (!stored) return undefined;
    return new TextDecoder().decode(await storedBytes(stored));
  }

  private async restoreTexture(project: Project): Promise<string | null> {
    this.textureShown = false;
    const t = project.texture as Partial<TextureRef> | undefined;
    const store = this.api.store;
    if (!t || typeof t.sha256 !== 'string') { this.edits.quietly(() => store.dispatch({ type: 'setDrape', drape: null })); return null; }
    const stored = await this.storage.getDem(t.sha256);
    if (!stored) { this.edits.quietly(() => store.dispatch({ type: 'setDrape', drape: null })); return `The draped image ${t.name ?? ''} is not stored in this browser; drape it again.`; }
    const bytes = new Uint8Array(await storedBytes(stored));
    const mimeType = t.mimeType === 'image/jpeg' ? 'image/jpeg' : 'image/png';
    const image = await createImageBitmap(new Blob([bytes], { type: mimeType }));
    this.edits.quietly(() => store.dispatch({ type: 'setDrape', drape: { name: String(t.name ?? 'image'), image, encoded: { bytes, mimeType } } }));
    this.textureShown = true;
    return null;
  }
}
