/** Messages between the downloads menu and its export worker. */
import type { Dem } from '../../core/dem';
import type { Project } from '../../core/project';
import type { ExportFormat } from '../../core/pipeline';

export interface DownloadRequest {
  format: ExportFormat;
  /** The DEM file's own bytes when the page has them (sample, local file): the worker reads them as the CLI does,
   *  so the export equals `berann export` with the same project exactly. Otherwise the page's DEM as read (its
   *  fullDem, voids unfilled). Either way voids are filled as the project's dem.fillVoids says. */
  source: { bytes: ArrayBuffer; name: string } | { dem: Dem };
  project: Project;
  level: number;
  texture?: { bytes: Uint8Array; mimeType: 'image/png' | 'image/jpeg' };
  generator: string;
}
