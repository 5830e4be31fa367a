/**
 * The bending curve's graph: distance along the axis (foreground edge left, background edge right) against the
 * angle of the base. Click on the graph adds a control point, dragging moves one, dragging it off the graph and
 * letting go removes it. The line drawn is the curve the terrain is bent with (bendingAngle: the monotone cubic).
 */
import { bendingAngle, type BendingCurvePoint } from '../../core/bending';
import { addCurvePoint, moveCurvePoint, removeCurvePoint } from './model';

const SVG = 'http://www.w3.org/2000/svg';
export const GRAPH = { width: 260, height: 140, pad: 18, maxAngle: 45 };
/** How far off the graph (px) a dragged point must go to be removed when released. */
const REMOVE_PX = 16;

export interface CurveEditor {
  element: SVGSVGElement;
  /** Redraws for a curve and the extent length (metres) it spans. */
  render(curve: readonly BendingCurvePoint[], length: number): void;
}

/** onChange(curve, final): final is false while a point is dragged, true when the edit is complete. */
export function createCurveEditor(onChange: (curve: BendingCurvePoint[], final: boolean) => void): CurveEditor {
  const { width: W, height: H, pad: P, maxAngle: A } = GRAPH;
  const svg = document.createElementNS(SVG, 'svg');
  svg.setAttribute('viewBox', `0 0 ${W} ${H}`);
  svg.setAttribute('width', String(W));
  svg.setAttribute('height', String(H));
  svg.setAttribute('role', 'img');
  svg.setAttribute('aria-label', 'Bending curve');
  svg.classList.add('bending-curve');
  const title = document.createElementNS(SVG, 'title');
  title.textContent = 'Bending curve: how steeply the base of the terrain tilts from the foreground (left) to the background (right). '
    + 'Below the middle line the terrain bends down toward a horizon; above it the background rises toward you. '
    + 'Click to add a point, drag a point to change the curve, drag it off the graph to remove it.';
  svg.append(title);
  const el = <K extends keyof SVGElementTagNameMap>(tag: K, attrs: Record<string, string>): SVGElementTagNameMap[K] => {
    const e = document.createElementNS(SVG, tag);
    for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, v);
    return e;
  };
  svg.append(el('rect', { x: String(P), y: String(P / 2), width: String(W - 2 * P), height: String(H - P), class: 'frame' }));
  svg.append(el('line', { x1: String(P), x2: String(W - P), y1: String(H / 2), y2: String(H / 2), class: 'zero' }));
  const label = (x: number, y: number, text: string, anchor: string) => { const t = el('text', { x: String(x), y: String(y), 'text-anchor': anchor }); t.textContent = text; svg.append(t); };
  label(P, H - 1, 'foreground', 'start');
  label(W - P, H - 1, 'background', 'end');
  label(2, P / 2 + 8, `+${A}°`, 'start');
  label(2, H - P / 2, `−${A}°`, 'start');
  const path = el('path', { class: 'curve' });
  svg.append(path);
  const dots = el('g', { class: 'points' });
  svg.append(dots);

  let curve: BendingCurvePoint[] = [];
  let length = 1;
  let drag: { index: number; pointerId: number; off: boolean; moved: boolean } | null = null;

  const xOf = (d: number) => P + (d / length) * (W - 2 * P);
  const yOf = (a: number) => H / 2 - (a / A) * (H / 2 - P / 2);
  const toGraph = (e: PointerEvent): { p: BendingCurvePoint; off: boolean } => {
    const r = svg.getBoundingClientRect();
    const x = ((e.clientX - r.left) / r.width) * W, y = ((e.clientY - r.top) / r.height) * H;
    const off = x < -REMOVE_PX || x > W + REMOVE_PX || y < -REMOVE_PX || y > H + REMOVE_PX;
    const d = Math.min(Math.max((x - P) / (W - 2 * P), 0), 1) * length;
    const a = Math.min(Math.max(((H / 2 - y) / (H / 2 - P / 2)) * A, -A), A);
    return { p: { distance: d, angle: Math.round(a * 10) / 10 }, off };
  };

  const draw = () => {
    const n = 96;
    let d = '';
    for (let i = 0; i <= n; i++) {
      const s = (i / n) * length;
      const a = Math.max(-A, Math.min(A, bendingAngle(curve, s)));
      d += `${i ? 'L' : 'M'}${xOf(s).toFixed(1)},${yOf(a).toFixed(1)}`;
    }
    path.setAttribute('d', d);
    dots.replaceChildren(...curve.map((p, i) => {
      const c = el('circle', { cx: xOf(p.distance).toFixed(1), cy: yOf(Math.max(-A, Math.min(A, p.angle))).toFixed(1), r: '5', class: 'point', 'data-index': String(i) });
      if (drag?.index === i && drag.off) c.classList.add('removing');
      const t = document.createElementNS(SVG, 'title');
      t.textContent = `${(p.distance / 1000).toFixed(2)} km from the foreground edge, ${p.angle.toFixed(1)}°`;
      c.append(t);
      return c;
    }));
  };

  svg.addEventListener('pointerdown', (e) => {
    if (e.button !== 0) return;
    const target = e.target as Element;
    const idx = target.getAttribute('data-index');
    if (idx !== null) {
      drag = { index: Number(idx), pointerId: e.pointerId, off: false, moved: false };
    } else {
      const { p } = toGraph(e);
      const added = addCurvePoint(curve, p, length);
      if (!added) return;
      curve = added.curve;
      drag = { index: added.index, pointerId: e.pointerId, off: false, moved: true };
      draw();
      onChange(curve, false);
    }
    svg.setPointerCapture(e.pointerId);
    e.preventDefault();
  });
  svg.addEventListener('pointermove', (e) => {
    if (!drag || e.pointerId !== drag.pointerId) return;
    const { p, off } = toGraph(e);
    drag.off = off;
    drag.moved = true;
    if (!off) curve = moveCurvePoint(curve, drag.index, p, length);
    draw();
    onChange(off ? removeCurvePoint(curve, drag.index) : curve, false);
  });
  const end = (e: PointerEvent) => {
    if (!drag || e.pointerId !== drag.pointerId) return;
    const d = drag;
    drag = null;
    if (svg.hasPointerCapture(e.pointerId)) svg.releasePointerCapture(e.pointerId);
    if (d.off) curve = removeCurvePoint(curve, d.index);
    draw();
    if (d.moved || d.off) onChange(curve, true);
  };
  svg.addEventListener('pointerup', end);
  svg.addEventListener('pointercancel', end);

  return {
    element: svg,
    render(c, len) {
      if (drag) return; // the graph owns the curve while a point is dragged
      curve = [...c];
      length = len > 0 ? len : 1;
      draw();
    },
  };
}
