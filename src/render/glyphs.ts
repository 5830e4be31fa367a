/**
 * Handle glyphs, drawn at `at`, the deformed terrain at the handle (p + d(p), computed by the UI with the core):
 * point handles as spheres, vertical handles as cones standing on that point, radial handles as a ring of the
 * handle's radius around a small sphere. A handle that moves the terrain also shows where it came from, as the
 * paper's Fig. 2 does: a small dot at its origin p and a line from p to the glyph. Markers keep a constant size on
 * screen (rescaled per viewport before it is drawn); the ring is world-sized since its radius is the handle's.
 * With "Show original" the glyphs stand at their origins, on the terrain as it was.
 */
import * as THREE from 'three';
import type { HandleGlyph } from './contract';

/** Marker radius in CSS pixels. */
export const GLYPH_PIXELS = 7;
/** Height of a handle's label on screen, CSS pixels. */
const LABEL_PIXELS = 17;

const COLOURS = { point: 0x1f6fd1, vertical: 0x8a2be2, radial: 0xe07b00 } as const;
const SELECTED = 0xffe600;
const RING_SEGMENTS = 96;

export class HandleGlyphs {
  readonly group = new THREE.Group();
  private readonly sphere = new THREE.SphereGeometry(1, 16, 12);
  private readonly cone = new THREE.ConeGeometry(0.8, 2, 16).translate(0, 1, 0);
  private readonly ring: THREE.BufferGeometry;
  private readonly materials = new Map<number, THREE.Material>();
  /** Label sprites' materials by text and emphasis: set() runs every frame of a drag, so they are made once. */
  private readonly labels = new Map<string, { material: THREE.SpriteMaterial; aspect: number }>();
  private glyphs: readonly HandleGlyph[] = [];
  private exaggeration = 1;
  private original = false;

  constructor() {
    const pts: number[] = [];
    for (let i = 0; i < RING_SEGMENTS; i++) {
      const a = (i / RING_SEGMENTS) * Math.PI * 2;
      pts.push(Math.cos(a), 0, Math.sin(a));
    }
    this.ring = new THREE.BufferGeometry();
    this.ring.setAttribute('position', new THREE.Float32BufferAttribute(pts, 3));
    this.group.renderOrder = 10;
  }

  set(glyphs: readonly HandleGlyph[], exaggeration: number): void {
    this.glyphs = glyphs;
    this.exaggeration = exaggeration;
    for (const o of this.group.children) if (o instanceof THREE.Line && o.userData.path) o.geometry.dispose();
    this.group.clear();
    const three = (v: readonly number[]) => new THREE.Vector3(v[0], v[2] * exaggeration, -v[1]);
    for (const g of glyphs) {
      const colour = g.selected ? SELECTED : COLOURS[g.kind];
      const at = three(this.original ? g.p : g.at);
      const from = three(g.p), to = three(g.at);
      if (from.distanceToSquared(to) > 1e-6) {
        // Origin and path: where the handle took the terrain from.
        const path = new THREE.Line(new THREE.BufferGeometry().setFromPoints([from, to]), this.material(colour, 'line'));
        path.userData = { id: g.id, path: true };
        this.group.add(path);
        const origin = new THREE.Mesh(this.sphere, this.material(colour, 'mesh'));
        origin.position.copy(this.original ? to : from);
        origin.userData = { id: g.id, screenSized: true, factor: 0.45 };
        this.group.add(origin);
      }
      const marker = new THREE.Mesh(g.kind === 'vertical' ? this.cone : this.sphere, this.material(colour, 'mesh'));
      marker.position.copy(at);
      marker.userData = { id: g.id, screenSized: true, selected: g.selected, factor: g.hovered ? 1.5 : 1 };
      this.group.add(marker);
      // The handle's id beside its marker, as the Handles panel and the project name it.
      const label = this.label(g.id, g.selected || !!g.hovered);
      const sprite = new THREE.Sprite(label.material);
      sprite.position.copy(at);
      sprite.center.set(-0.35, -0.2); // up and to the right of the marker
      sprite.userData = { id: g.id, label: label.aspect };
      sprite.renderOrder = 11;
      this.group.add(sprite);
      if (g.kind === 'radial' && g.radius > 0) {
        const ring = new THREE.LineLoop(this.ring, this.material(colour, 'line'));
        ring.position.copy(at);
        ring.scale.setScalar(g.radius);
        ring.userData = { id: g.id };
        this.group.add(ring);
      }
    }
  }

  setExaggeration(e: number): void { this.set(this.glyphs, e); }

  /** "Show original": the markers at the handles' origins p (the small dot then marks where they take the terrain). */
  setOriginal(on: boolean): void {
    if (on === this.original) return;
    this.original = on;
    this.set(this.glyphs, this.exaggeration);
  }

  handles(): readonly HandleGlyph[] { return this.glyphs; }

  /** Rescales the markers so they measure GLYPH_PIXELS on screen for this camera and viewport height (CSS px). */
  fitToScreen(camera: THREE.Camera, viewportHeight: number): void {
    const tmp = new THREE.Vector3();
    for (const o of this.group.children) {
      if (o.userData.label) {
        const h = this.perPixel(o.position, camera, viewportHeight, tmp) * LABEL_PIXELS;
        o.scale.set(h * o.userData.label, h, 1);
        continue;
      }
      if (!o.userData.screenSized) continue;
      let perPixel: number;
      if (camera instanceof THREE.PerspectiveCamera) {
        const dist = tmp.copy(o.position).applyMatrix4(camera.matrixWorldInverse).z;
        perPixel = (2 * Math.abs(dist) * Math.tan((camera.fov * Math.PI) / 360)) / viewportHeight;
      } else {
        const c = camera as THREE.OrthographicCamera;
        perPixel = (c.top - c.bottom) / c.zoom / viewportHeight;
      }
      o.scale.setScalar(perPixel * GLYPH_PIXELS * (o.userData.selected ? 1.4 : 1) * (o.userData.factor ?? 1));
    }
  }

  /** World units per CSS pixel at `p` for this camera. */
  private perPixel(p: THREE.Vector3, camera: THREE.Camera, viewportHeight: number, tmp: THREE.Vector3): number {
    if (camera instanceof THREE.PerspectiveCamera) {
      const dist = tmp.copy(p).applyMatrix4(camera.matrixWorldInverse).z;
      return (2 * Math.abs(dist) * Math.tan((camera.fov * Math.PI) / 360)) / viewportHeight;
    }
    const c = camera as THREE.OrthographicCamera;
    return (c.top - c.bottom) / c.zoom / viewportHeight;
  }

  private label(text: string, strong: boolean): { material: THREE.SpriteMaterial; aspect: number } {
    const key = `${strong ? 'b' : 'n'}:${text}`;
    let l = this.labels.get(key);
    if (!l) {
      // Drawn at 3× for sharpness; dark text on a light halo reads on any terrain colour.
      const px = 3 * LABEL_PIXELS, font = `${strong ? 'bold ' : ''}${Math.round(px * 0.8)}px system-ui, sans-serif`;
      const canvas = document.createElement('canvas');
      const ctx = canvas.getContext('2d')!;
      ctx.font = font;
      canvas.width = Math.ceil(ctx.measureText(text).width + px * 0.4);
      canvas.height = px;
      ctx.font = font;
      ctx.textBaseline = 'middle';
      ctx.lineJoin = 'round';
      ctx.lineWidth = px * 0.18;
      ctx.strokeStyle = 'rgba(255, 255, 255, 0.9)';
      ctx.strokeText(text, px * 0.2, px / 2);
      ctx.fillStyle = strong ? '#000000' : '#1d2430';
      ctx.fillText(text, px * 0.2, px / 2);
      const texture = new THREE.CanvasTexture(canvas);
      texture.colorSpace = THREE.SRGBColorSpace;
      l = { material: new THREE.SpriteMaterial({ map: texture, depthTest: false, transparent: true }), aspect: canvas.width / canvas.height };
      this.labels.set(key, l);
    }
    return l;
  }

  dispose(): void {
    for (const l of this.labels.values()) { l.material.map?.dispose(); l.material.dispose(); }
    this.labels.clear();
    for (const o of this.group.children) if (o instanceof THREE.Line && o.userData.path) o.geometry.dispose();
    this.group.clear();
    this.sphere.dispose();
    this.cone.dispose();
    this.ring.dispose();
    for (const m of this.materials.values()) m.dispose();
    this.materials.clear();
  }

  private material(colour: number, kind: 'mesh' | 'line'): THREE.Material {
    const key = colour * 2 + (kind === 'line' ? 1 : 0);
    let m = this.materials.get(key);
    if (!m) {
      m = kind === 'line'
        ? new THREE.LineBasicMaterial({ color: colour, depthTest: false, transparent: true })
        : new THREE.MeshLambertMaterial({ color: colour, emissive: colour, emissiveIntensity: 0.35, depthTest: false, transparent: true });
      this.materials.set(key, m);
    }
    return m;
  }
}
