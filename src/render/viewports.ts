/**
 * The two cameras and their controls: a perspective camera with orbit/pan/zoom, and an orthographic top view (north
 * up) with pan/zoom. 'split' shows both side by side in one canvas. Each viewport has its own transparent element over
 * its part of the canvas so that each set of controls gets only its own pointer events; the elements are children of
 * the container, so the UI's listeners on the container still see every event.
 */
import * as THREE from 'three';
import { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';
import { MapControls } from 'three/examples/jsm/controls/MapControls.js';
import type { SecondPane, ViewMode, ViewportId } from './contract';
import { MAP_LAYER } from './vector-overlay';

export interface Viewport {
  id: ViewportId;
  camera: THREE.PerspectiveCamera | THREE.OrthographicCamera;
  controls: OrbitControls;
  element: HTMLDivElement;
  /** CSS pixels relative to the container's top-left corner. */
  rect: { x: number; y: number; width: number; height: number };
  visible: boolean;
}

function overlay(container: HTMLElement, id: ViewportId): HTMLDivElement {
  const el = document.createElement('div');
  el.dataset.viewport = id;
  el.className = `berann-viewport berann-viewport-${id}`;
  Object.assign(el.style, { position: 'absolute', top: '0', left: '0', width: '100%', height: '100%' });
  container.appendChild(el);
  return el;
}

export class Viewports {
  readonly perspective: Viewport;
  readonly map: Viewport;
  /** Side by side with the original: the perspective camera again, in the right half, drawing the terrain as it was
   *  (its own controls turn the same camera about the same target, so both halves always show the same view). */
  readonly original: Viewport;
  mode: ViewMode = 'perspective';
  secondPane: SecondPane = 'map';

  constructor(container: HTMLElement, onChange: () => void) {
    const pc = new THREE.PerspectiveCamera(40, 1, 1, 1e6);
    const pe = overlay(container, 'perspective');
    const orbit = new OrbitControls(pc, pe);
    orbit.maxPolarAngle = Math.PI / 2 - 0.02; // stay above the horizon
    orbit.screenSpacePanning = false;
    orbit.addEventListener('change', onChange);

    const mc = new THREE.OrthographicCamera(-1, 1, 1, -1, 1, 1e6);
    mc.up.set(0, 0, -1); // north (model +y, three −z) at the top of the screen
    mc.layers.enable(MAP_LAYER);
    const me = overlay(container, 'map');
    const mapControls = new MapControls(mc, me);
    mapControls.enableRotate = false;
    mapControls.screenSpacePanning = true;
    mapControls.zoomToCursor = true;
    mapControls.addEventListener('change', onChange);

    const oe = overlay(container, 'original');
    const twin = new OrbitControls(pc, oe);
    twin.target = orbit.target; // one target for both halves
    twin.maxPolarAngle = orbit.maxPolarAngle;
    twin.screenSpacePanning = false;
    twin.addEventListener('change', onChange);

    this.perspective = { id: 'perspective', camera: pc, controls: orbit, element: pe, rect: { x: 0, y: 0, width: 1, height: 1 }, visible: true };
    this.map = { id: 'map', camera: mc, controls: mapControls, element: me, rect: { x: 0, y: 0, width: 1, height: 1 }, visible: false };
    this.original = { id: 'original', camera: pc, controls: twin, element: oe, rect: { x: 0, y: 0, width: 1, height: 1 }, visible: false };
  }

  list(): Viewport[] { return [this.perspective, this.map, this.original]; }
  visible(): Viewport[] { return this.list().filter((v) => v.visible); }

  setMode(mode: ViewMode): void { this.mode = mode; }
  setSecondPane(pane: SecondPane): void { this.secondPane = pane; }

  /** Lays the viewports out in a container of the given CSS size. */
  layout(width: number, height: number): void {
    const split = this.mode === 'split';
    const twin = split && this.secondPane === 'original';
    const half = Math.floor(width / 2);
    this.perspective.visible = this.mode !== 'map';
    this.map.visible = this.mode === 'map' || (split && !twin);
    this.original.visible = twin;
    this.perspective.rect = { x: 0, y: 0, width: split ? half : width, height };
    this.map.rect = split ? { x: half, y: 0, width: width - half, height } : { x: 0, y: 0, width, height };
    // Both halves are the same width, so the one perspective camera's aspect fits both.
    this.original.rect = { x: half, y: 0, width: width - half, height };
    for (const v of this.list()) {
      Object.assign(v.element.style, {
        display: v.visible ? 'block' : 'none', left: `${v.rect.x}px`, top: `${v.rect.y}px`,
        width: `${v.rect.width}px`, height: `${v.rect.height}px`,
      });
    }
    const aspect = Math.max(1, this.perspective.rect.width) / Math.max(1, height);
    const pc = this.perspective.camera as THREE.PerspectiveCamera;
    pc.aspect = aspect;
    pc.updateProjectionMatrix();
    this.setMapHeight(this.mapHeight());
  }

  /** Visible height of the map view in metres. */
  mapHeight(): number {
    const c = this.map.camera as THREE.OrthographicCamera;
    return (c.top - c.bottom) / c.zoom;
  }

  setMapHeight(h: number): void {
    const c = this.map.camera as THREE.OrthographicCamera;
    const aspect = Math.max(1, this.map.rect.width) / Math.max(1, this.map.rect.height);
    c.zoom = 1;
    c.top = h / 2; c.bottom = -h / 2; c.left = (-h / 2) * aspect; c.right = (h / 2) * aspect;
    c.updateProjectionMatrix();
  }

  /** The map camera looks straight down on (x, −y) in three.js from far above. */
  setMapCentre(x: number, z: number, above: number): void {
    const c = this.map.camera as THREE.OrthographicCamera;
    c.position.set(x, above, z);
    this.map.controls.target.set(x, 0, z);
    c.lookAt(x, 0, z);
    c.near = 1; c.far = above * 2;
    c.updateProjectionMatrix();
    this.map.controls.update();
  }

  setNavigationEnabled(on: boolean): void {
    for (const v of this.list()) v.controls.enabled = on;
  }

  /** The visible viewport under a client-space point, with the point in normalised device coordinates. */
  at(container: HTMLElement, clientX: number, clientY: number): { viewport: Viewport; ndc: THREE.Vector2 } | null {
    const box = container.getBoundingClientRect();
    const x = clientX - box.left, y = clientY - box.top;
    for (const v of this.visible()) {
      const r = v.rect;
      if (x >= r.x && x <= r.x + r.width && y >= r.y && y <= r.y + r.height) {
        return { viewport: v, ndc: new THREE.Vector2(((x - r.x) / r.width) * 2 - 1, -(((y - r.y) / r.height) * 2 - 1)) };
      }
    }
    return null;
  }

  dispose(): void {
    for (const v of this.list()) {
      v.controls.dispose();
      v.element.remove();
    }
  }
}
