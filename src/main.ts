// Entry point of the app; the interface lives in src/ui, the rendering in src/render.
import './ui/style.css';
import { startApp, type BerannApi } from './ui/app';
import { createTerrainView } from './render/index';

declare global {
  interface Window { berann: BerannApi }
}

window.berann = startApp(createTerrainView);
