/**
 * What the page opens when it starts: the project in the URL's link if there is one, else the project open last
 * (a reload, a crash, a closed tab), else nothing. A bad link or a damaged saved project gives a message and falls
 * through to the next choice; nothing here writes to storage, so neither can harm the saved projects.
 */
import { LINK_PARAM, LinkError, decodeProjectLink, linkedDem, type LinkedDem } from '../../core/project/link';
import { ProjectError, type Project } from '../../core/project';
import { demUnavailableMessage, type ProjectStorage, type StoredDem, type StoredProject } from './storage';

export type StartupChoice =
  /** Open the linked project. Save it as a NEW project (never over the one open last), and clear the fragment
   *  (history.replaceState) so a reload does not import it again. `storedDem` is set when this browser already
   *  holds the DEM (then a local-file DEM need not be asked for). */
  | { kind: 'link'; project: Project; dem: LinkedDem; storedDem: StoredDem | undefined }
  /** Reopen the project open last; `dem` is undefined when its DEM is not stored (a sample or URL: load it again). */
  | { kind: 'last'; stored: StoredProject; dem: StoredDem | undefined }
  | { kind: 'none' };

export interface Startup {
  choice: StartupChoice;
  /** A sentence to show (a refused link, an unreadable saved project), or null. */
  message: string | null;
}

/** Joins sentences, adding a full stop only where one is missing (messages may end with their own). */
export function sentences(...parts: string[]): string {
  return parts.map((p) => p.trim()).filter(Boolean).map((p) => (/[.!?…]$/.test(p) ? p : `${p}.`)).join(' ');
}

/** Whether a fragment is meant as a Berann link (other fragments, such as `#help`, are left alone). */
export function looksLikeProjectLink(hash: string): boolean {
  const s = hash.replace(/^#/, '');
  return new RegExp(`(^|&)${LINK_PARAM}=`).test(s) || /^b\d+\./.test(s);
}

export async function chooseStartup(storage: ProjectStorage, hash: string): Promise<Startup> {
  let message: string | null = null;
  if (looksLikeProjectLink(hash)) {
    try {
      const project = decodeProjectLink(hash);
      const dem = linkedDem(project);
      return { choice: { kind: 'link', project, dem, storedDem: await storage.getDem(dem.sha256) }, message: null };
    } catch (e) {
      if (!(e instanceof LinkError)) throw e;
      message = sentences(e.message, 'Your saved projects are unchanged.');
    }
  }
  const id = await storage.getLastProjectId();
  if (id !== null) {
    try {
      const stored = await storage.getProject(id);
      if (stored) {
        const found = await storage.lookupDem(stored.demSha256);
        if (found.kind === 'stored') return { choice: { kind: 'last', stored, dem: found.dem }, message };
        // A local file must come from this browser's copy; a sample or URL is loaded again.
        if (stored.project.dem.source !== 'file') return { choice: { kind: 'last', stored, dem: undefined }, message };
        return { choice: { kind: 'none' }, message: sentences(message ?? '', demUnavailableMessage(stored.name, stored.project.dem.name, found)) };
      }
    } catch (e) {
      if (!(e instanceof ProjectError)) throw e;
      message = sentences(message ?? '', e.message, 'It is kept as it is; open another project from the projects dialog.');
    }
  }
  return { choice: { kind: 'none' }, message };
}
