/**
 * The bending axis as an arrow over the map view: from the DEM's centre toward the background. Dragging its head
 * turns the axis. The arrow lives in an overlay outside the view's element, so the terrain's own pointer handling
 * (handles, orbit) never sees these drags.
 */
import type { TerrainView } from '../../render/contract';
import type { Vec3 } from '../../core/handle';

const SVG = 'http://www.w3.org/2000/svg';

export interface AxisArrow {
  /** Redraws (whenever the map camera, the viewport or the axis changes): the azimuth, the centre and the arrow's length in metres. */
  update(visible: boolean, direction: number, centre: Vec3, length: number): void;
}

export function createAxisArrow(view: TerrainView, viewportEl: HTMLElement, onTurn: (direction: number, final: boolean) => void): AxisArrow {
  const svg = document.createElementNS(SVG, 'svg');
  svg.classList.add('bending-axis-overlay');
  Object.assign(svg.style, { position: 'fixed', left: '0', top: '0', pointerEvents: 'none', overflow: 'visible', zIndex: '5' });
  const line = document.createElementNS(SVG, 'line');
  line.setAttribute('class', 'bending-axis-line');
  const head = document.createElementNS(SVG, 'circle');
  head.setAttribute('r', '9');
  head.setAttribute('class', 'bending-axis-head');
  head.setAttribute('data-testid', 'bending-axis-head');
  head.style.pointerEvents = 'all';
  const tip = document.createElementNS(SVG, 'title');
  tip.textContent = 'Bending axis: the arrow points from the foreground to the background of the panorama. Drag its head to turn it.';
  head.append(tip);
  svg.append(line, head);
  document.body.append(svg);

  let centre: Vec3 = [0, 0, 0];
  let dragging: number | null = null;

  /** Azimuth of a client-space point seen from the centre, using the map's own north and east on screen. */
  const azimuthAt = (x: number, y: number): number | null => {
    const c = view.project(centre, 'map');
    const n = view.project([centre[0], centre[1] + 1000, centre[2]], 'map');
    const e = view.project([centre[0] + 1000, centre[1], centre[2]], 'map');
    if (!c || !n || !e) return null;
    const nx = n[0] - c[0], ny = n[1] - c[1], ex = e[0] - c[0], ey = e[1] - c[1];
    const px = x - c[0], py = y - c[1];
    // Solve p = a·east + b·north on screen, then the azimuth is atan2(a, b).
    const det = ex * ny - ey * nx;
    if (Math.abs(det) < 1e-9) return null;
    const a = (px * ny - py * nx) / det, b = (ex * py - ey * px) / det;
    const deg = (Math.atan2(a, b) * 180) / Math.PI;
    return deg < 0 ? deg + 360 : deg;
  };

  head.addEventListener('pointerdown', (e) => {
    if (e.button !== 0) return;
    dragging = e.pointerId;
    head.setPointerCapture(e.pointerId);
    e.preventDefault();
    e.stopPropagation();
  });
  head.addEventListener('pointermove', (e) => {
    if (dragging !== e.pointerId) return;
    const d = azimuthAt(e.clientX, e.clientY);
    if (d !== null) onTurn(d, false);
  });
  const end = (e: PointerEvent) => {
    if (dragging !== e.pointerId) return;
    dragging = null;
    const d = azimuthAt(e.clientX, e.clientY);
    if (d !== null) onTurn(d, true);
  };
  head.addEventListener('pointerup', end);
  head.addEventListener('pointercancel', end);

  return {
    update(visible, direction, c, length) {
      centre = c;
      const rad = (direction * Math.PI) / 180;
      const a = visible ? view.project(c, 'map') : null;
      const b = visible ? view.project([c[0] + Math.sin(rad) * length, c[1] + Math.cos(rad) * length, c[2]], 'map') : null;
      const r = viewportEl.getBoundingClientRect();
      const inside = (p: [number, number] | null) => !!p && p[0] >= r.left && p[0] <= r.right && p[1] >= r.top && p[1] <= r.bottom;
      svg.style.display = a && b && inside(a) ? '' : 'none';
      if (!a || !b) return;
      line.setAttribute('x1', String(a[0])); line.setAttribute('y1', String(a[1]));
      line.setAttribute('x2', String(b[0])); line.setAttribute('y2', String(b[1]));
      head.setAttribute('cx', String(b[0])); head.setAttribute('cy', String(b[1]));
    },
  };
}
