/**
 * "Import project": the files chosen in its file dialog — a project JSON, and for a project on a local DEM the DEM
 * file with it — checked and opened. Apart from the button that asks for them (index.ts).
 */
import { parseProject, type Project } from '../../core/project';
import { linkedDemAddress } from '../../core/project/link';
import { sha256Hex } from '../../core/sha256';
import { storedBytes } from '../persistence/storage';
import type { ProjectsApi } from '../projects';
import { askForLinkedFile } from '../projects/link-file';
import { askToLoadRemoteDem } from '../projects/remote-consent';

/** The page's side of an import: the stored projects and DEMs, and asking the user (both replaceable in tests). */
export interface ImportDeps {
  projects: Pick<ProjectsApi, 'storage' | 'openProject' | 'alert'>;
  askForLinkedFile?: typeof askForLinkedFile;
  askToLoadRemoteDem?: typeof askToLoadRemoteDem;
}

/** Opens the project among `files`; every refusal is said in the warning line, naming the file. */
export async function importProjectFiles(files: readonly File[], deps: ImportDeps): Promise<void> {
  const { projects } = deps;
  const alert = projects.alert;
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
        else bytes = (await (deps.askForLinkedFile ?? askForLinkedFile)(project.dem.name, project.dem.sha256)) ?? undefined;
        if (!bytes) return;
      }
      await projects.storage.putDem(project.dem.name, bytes);
    } else if (project.dem.source.startsWith('https://')) {
      // As for a link (docs/links.md): a file someone sent names the host, and nothing is fetched until Load.
      const address = linkedDemAddress(project.dem.source);
      if (!(await (deps.askToLoadRemoteDem ?? askToLoadRemoteDem)(address))) {
        alert(`${json.name} was not opened: its DEM ${address.fileName} on ${address.host} was not loaded, and ${address.host} was not contacted.`);
        return;
      }
    }
    await projects.openProject(project, bytes);
  } catch (e) {
    alert((e as Error).message);
  }
}
