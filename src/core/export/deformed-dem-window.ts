/**
 * The deformed-DEM resampling of deformed-dem.ts, by windows of rows, for grids too big to hold whole.
 *
 * The resampling is a scatter: each deformed triangle lands on the cell centres it covers, wherever the
 * deformation took it. Source rows arrive in order, north first; an output row is final once no triangle still to
 * come can reach it. A triangle moves at most `halo` rows (the largest displacement, in rows; the caller bounds it
 * from the handles), so after the cells above source row C are scattered, output rows above C − halo are final and
 * are handed to `emit` in blocks of `blockRows` rows. Only the rows between hold memory. A triangle that lands above
 * a row already emitted (the displacement exceeded the halo) throws HaloExceeded with the halo that would have been
 * needed, so the caller can start again with it.
 *
 * The arithmetic is deformed-dem.ts's, operation for operation (grid positions in float64 from the float32
 * displacement, the same cover tolerance, the maximum where triangles overlap, islands at the nearest centre), and
 * the maximum does not depend on the order triangles arrive in, so the result equals resampleDeformedDem's bit for
 * bit.
 */
import { DemError } from '../dem';
import type { Displacement } from '../deformation/reference';
import type { GridTransform } from '../model-space';

const COVER_EPS = 1e-6;

export class HaloExceeded extends Error {
  constructor(readonly needed: number) {
    super(`the deformation moves the terrain by up to ${needed} rows, more than the rows held for it`);
    this.name = 'HaloExceeded';
  }
}

interface VertexRows {
  gc: Float64Array; gr: Float64Array; gz: Float64Array; valid: Uint8Array; used: Uint8Array;
}

export class DeformedDemScatter {
  private readonly m00: number; private readonly m01: number; private readonly m10: number; private readonly m11: number;
  /** Output rows [bufRow0, bufRow0 + bufRows) accumulate here (−Infinity: nothing yet). */
  private buf: Float32Array;
  private bufRow0 = 0;
  private bufRows: number;
  /** The last vertex row of the previous window, whose cells below it come with the next. */
  private carry: VertexRows | null = null;
  private nextRow = 0;
  private emitted = 0;
  private needed = 0;
  /** Output cells with a value, so far. */
  valueCells = 0;

  constructor(private readonly width: number, private readonly height: number, a: GridTransform, private readonly halo: number,
    private readonly blockRows: number, private readonly emit: (rows: Float32Array, row0: number) => void) {
    const det = a[1] * a[5] - a[2] * a[4];
    if (!(Math.abs(det) > 0)) throw new DemError('The DEM has a degenerate geotransform.');
    this.m00 = a[5] / det; this.m01 = -a[2] / det; this.m10 = -a[4] / det; this.m11 = a[1] / det;
    this.bufRows = Math.min(height, blockRows + 2 * halo + 2);
    this.buf = new Float32Array(this.bufRows * width).fill(-Infinity);
  }

  /** Source rows [row0, row0 + n): their undeformed elevations `z` and displacement `d` (n × width values each). */
  addRows(row0: number, z: Float32Array, d: Displacement): void {
    const w = this.width, n = z.length / w;
    if (row0 !== this.nextRow) throw new Error(`DeformedDemScatter: rows must come in order (${this.nextRow}, not ${row0})`);
    const k0 = this.carry ? 1 : 0, rows = n + k0, N = rows * w;
    const v: VertexRows = { gc: new Float64Array(N), gr: new Float64Array(N), gz: new Float64Array(N), valid: new Uint8Array(N), used: new Uint8Array(N) };
    if (this.carry) {
      v.gc.set(this.carry.gc); v.gr.set(this.carry.gr); v.gz.set(this.carry.gz); v.valid.set(this.carry.valid); v.used.set(this.carry.used);
    }
    const { m00, m01, m10, m11 } = this;
    for (let r = 0; r < n; r++) {
      const row = row0 + r;
      for (let col = 0, i = r * w, j = (r + k0) * w; col < w; col++, i++, j++) {
        const dx = d.dx[i], dy = d.dy[i], zz = z[i] + d.dz[i];
        if (!(Number.isFinite(zz) && Number.isFinite(dx) && Number.isFinite(dy))) continue;
        v.valid[j] = 1;
        v.gc[j] = col + m00 * dx + m01 * dy;
        v.gr[j] = row + m10 * dx + m11 * dy;
        v.gz[j] = zz;
      }
    }
    const top = row0 - k0; // the source row of v's first row
    for (let r = 0; r + 1 < rows; r++) {
      for (let col = 0; col + 1 < w; col++) {
        const i00 = r * w + col, i10 = i00 + 1, i01 = i00 + w, i11 = i01 + 1;
        if (v.valid[i10] & v.valid[i01]) {
          if (v.valid[i00]) { this.triangle(v, i00, i01, i10, top + r); v.used[i00] = v.used[i01] = v.used[i10] = 1; }
          if (v.valid[i11]) { this.triangle(v, i10, i01, i11, top + r); v.used[i10] = v.used[i01] = v.used[i11] = 1; }
        }
      }
    }
    this.nextRow = row0 + n;
    const last = this.nextRow === this.height;
    // Vertex rows whose cells are all scattered: all but the last, unless it is the grid's last.
    this.islands(v, 0, last ? rows : rows - 1, top);
    if (!last) {
      const s = (rows - 1) * w;
      this.carry = { gc: v.gc.slice(s), gr: v.gr.slice(s), gz: v.gz.slice(s), valid: v.valid.slice(s), used: v.used.slice(s) };
    } else this.carry = null;
    // Cells above source row nextRow − 1 are done: output rows above it less the halo are final.
    this.flush(last ? this.height : this.nextRow - 1 - this.halo);
  }

  /** The largest displacement seen beyond the halo (rows), or 0. */
  get rowsNeeded(): number { return this.needed; }

  private islands(v: VertexRows, r0: number, r1: number, top: number): void {
    const w = this.width;
    for (let i = r0 * w; i < r1 * w; i++) {
      if (!v.valid[i] || v.used[i]) continue;
      const x = Math.round(v.gc[i]), y = Math.round(v.gr[i]);
      if (x < 0 || y < 0 || x >= w || y >= this.height) continue;
      this.check(y, top + Math.floor(i / w));
      this.grow(y);
      const k = (y - this.bufRow0) * w + x;
      if (v.gz[i] > this.buf[k]) this.buf[k] = v.gz[i];
    }
  }

  /** Output row `y` must not be emitted yet; a triangle or island from source row `src` reaches it. */
  private check(y: number, src: number): void {
    if (y < this.emitted) {
      this.needed = Math.max(this.needed, src - y + 1);
      throw new HaloExceeded(Math.max(this.needed, 2 * this.halo + 1));
    }
  }

  /** Makes the buffer reach output row `y`. */
  private grow(y: number): void {
    if (y < this.bufRow0 + this.bufRows) return;
    const rows = Math.min(this.height - this.bufRow0, Math.max(y - this.bufRow0 + 1, 2 * this.bufRows));
    const next = new Float32Array(rows * this.width).fill(-Infinity);
    next.set(this.buf);
    this.buf = next;
    this.bufRows = rows;
  }

  /** Emits whole blocks of rows above `final` (all rows when `final` is the grid's height). */
  private flush(final: number): void {
    const w = this.width, B = this.blockRows;
    while (this.emitted < this.height) {
      const end = Math.min(this.height, this.emitted + B);
      if (end > final && !(final >= this.height)) break;
      const n = (end - this.emitted) * w, at = (this.emitted - this.bufRow0) * w;
      this.grow(end - 1);
      const rows = this.buf.slice(at, at + n);
      for (let k = 0; k < n; k++) if (rows[k] === -Infinity) rows[k] = NaN; else this.valueCells++;
      this.emit(rows, this.emitted);
      this.emitted = end;
      // Drop the emitted rows from the buffer.
      const keep = this.buf.subarray(at + n);
      const next = new Float32Array(Math.max(keep.length, w)).fill(-Infinity);
      next.set(keep.subarray(0, Math.min(keep.length, next.length)));
      this.buf = next;
      this.bufRow0 = end;
      this.bufRows = next.length / w;
    }
  }

  private triangle(v: VertexRows, p: number, q: number, s: number, srcRow: number): void {
    const { gc, gr, gz } = v;
    const w = this.width, h = this.height;
    const c0 = gc[p], r0 = gr[p], c1 = gc[q], r1 = gr[q], c2 = gc[s], r2 = gr[s];
    const colMin = Math.max(0, Math.ceil((c0 < c1 ? (c0 < c2 ? c0 : c2) : (c1 < c2 ? c1 : c2)) - COVER_EPS));
    const colMax = Math.min(w - 1, Math.floor((c0 > c1 ? (c0 > c2 ? c0 : c2) : (c1 > c2 ? c1 : c2)) + COVER_EPS));
    if (colMin > colMax) return;
    const rowMin = Math.max(0, Math.ceil((r0 < r1 ? (r0 < r2 ? r0 : r2) : (r1 < r2 ? r1 : r2)) - COVER_EPS));
    const rowMax = Math.min(h - 1, Math.floor((r0 > r1 ? (r0 > r2 ? r0 : r2) : (r1 > r2 ? r1 : r2)) + COVER_EPS));
    if (rowMin > rowMax) return;
    const e1c = c1 - c0, e1r = r1 - r0, e2c = c2 - c0, e2r = r2 - r0;
    const area = e1c * e2r - e2c * e1r;
    if (!(Math.abs(area) > 1e-12)) return; // collapsed to a line: covers no area
    this.check(rowMin, srcRow);
    this.grow(rowMax);
    const inv = 1 / area;
    const za = gz[p], zb = gz[q] - za, zc = gz[s] - za;
    const out = this.buf, base = this.bufRow0;
    for (let y = rowMin; y <= rowMax; y++) {
      const ey = y - r0;
      for (let x = colMin; x <= colMax; x++) {
        const ex = x - c0;
        const l1 = (ex * e2r - e2c * ey) * inv;
        const l2 = (e1c * ey - ex * e1r) * inv;
        if (l1 < -COVER_EPS || l2 < -COVER_EPS || 1 - l1 - l2 < -COVER_EPS) continue;
        const z = za + l1 * zb + l2 * zc;
        const k = (y - base) * w + x;
        if (z > out[k]) out[k] = z;
      }
    }
  }
}
