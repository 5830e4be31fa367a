/** Messages between the downloads menu and its export worker. */
import type { Dem } from '../../core/dem';
import type { Project } from '../../core/project';
import type { ExportFormat } from '../../core/pipeline';

export interface DownloadRequest {
  format: ExportFormat;
  /** The DEM at full resolution; the worker takes the pyramid level itself, as the CLI does. */
  dem: Dem;
  project: Project;
  level: number;
  texture?: { bytes: Uint8Array; mimeType: 'image/png' | 'image/jpeg' };
  generator: string;
}
