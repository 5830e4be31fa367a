// Entry point of the app; the interface lives in src/ui, the rendering in src/render.
// First: zod must be jitless before any schema parses, or the Content-Security-Policy refuses its eval probe.
import './core/project/zod-config';
import './ui/style.css';
import { startApp, type BerannApi } from './ui/app';
import { createTerrainView } from './render/index';
import { startProjects } from './ui/projects/index';
import { startDownloads } from './ui/downloads/index';
import { startBending } from './ui/bending/index';

declare global {
  interface Window { berann: BerannApi }
}

window.berann = startApp(createTerrainView);
startDownloads(window.berann, startProjects(window.berann));
startBending(window.berann);
