/** Numbers and sizes as the page shows them. */
import type { Dem } from '../core/dem';

export function fmtInt(n: number): string {
  return Math.round(n).toLocaleString('en-US');
}

export function fmtVertices(n: number): string {
  return n >= 1e6 ? `${(n / 1e6).toFixed(2)} M` : n >= 1e3 ? `${Math.round(n / 1e3)} k` : String(n);
}

/** The status line after loading: the DEM's size, the pyramid level shown and its notices (how it was read, the
 *  voids filled at this level and those left empty). */
export function describeDem(full: Dem, dem: Dem, level: number): string {
  const size = `${full.width} × ${full.height} cells`;
  const shown = level === 0
    ? `shown at full resolution (${fmtVertices(dem.width * dem.height)} vertices)`
    : `shown at pyramid level ${level}: ${dem.width} × ${dem.height} (${fmtVertices(dem.width * dem.height)} vertices)`;
  const notes = dem.notices.length > 0 ? ` — ${dem.notices.join(' ')}` : '';
  return `${full.name}: ${size}, ${shown}${notes}`;
}

/** "Folded area: 0.12 km² (0.3 %)". */
export function describeFoldOver(f: { area: number; fraction: number }): string {
  if (f.area === 0) return 'Folded area: 0 km² (0 %)';
  const km2 = f.area / 1e6;
  const a = km2 >= 10 ? km2.toFixed(1) : km2 >= 0.01 ? km2.toFixed(2) : km2.toFixed(4);
  const p = f.fraction * 100;
  return `Folded area: ${a} km² (${p >= 1 ? p.toFixed(1) : p.toFixed(2)} %)`;
}
