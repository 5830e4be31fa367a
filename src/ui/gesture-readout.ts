/**
 * The live readout beside the pointer while handles are dragged: how far this drag has taken the grabbed handle
 * (horizontal distance, or Δz when moving vertically), or by how much it has turned the selection about its centre.
 */
import type { DragMode } from './gesture';

const fmtM = (m: number) => (Math.abs(m) >= 10_000 ? `${(m / 1000).toFixed(1)} km` : `${Math.round(m).toLocaleString('en')} m`);

export interface DragSoFar { grabbed: string; count: number; mode: DragMode; distance: number; dz: number; degrees: number }

/** "h1: 1,234 m", "h1: Δz +56 m", "h1 (3 handles): 55.0° about the centre" (counter-clockwise seen from above). */
export function readoutText(d: DragSoFar): string {
  const who = `${d.grabbed}${d.count > 1 ? ` (${d.count} handles)` : ''}`;
  if (d.mode === 'rotate') {
    // −0.0° would read as a turn the wrong way.
    const deg = Math.abs(d.degrees) < 0.05 ? 0 : d.degrees;
    return `${who}: ${deg < 0 ? '−' : ''}${Math.abs(deg).toFixed(1)}° about the centre`;
  }
  if (d.mode === 'vertical') return `${who}: Δz ${d.dz >= 0 ? '+' : '−'}${fmtM(Math.abs(d.dz))}`;
  return `${who}: ${fmtM(d.distance)}`;
}

/** The readout element inside `host` (the terrain view): shown at a client point, hidden on release. */
export function createReadout(host: HTMLElement): { show(text: string, x: number, y: number): void; hide(): void; dispose(): void } {
  const readout = document.createElement('div');
  readout.className = 'drag-readout';
  readout.setAttribute('role', 'status');
  readout.hidden = true;
  host.append(readout);
  return {
    show(text, x, y) {
      readout.textContent = text;
      const r = host.getBoundingClientRect();
      readout.style.left = `${x - r.left + 16}px`;
      readout.style.top = `${y - r.top + 16}px`;
      readout.hidden = false;
    },
    hide() { readout.hidden = true; },
    dispose() { readout.remove(); },
  };
}
