/**
 * The void regions of a DEM seen row by row, for exports streamed by windows (src/cli/stream-export.ts): which void
 * cells are enclosed by data (the ones the in-memory export fills, voids.ts) and which reach the edge.
 *
 * A void region is an 8-connected component of NaN cells, as in voids.ts. Each row's runs of NaN cells are joined to
 * the runs of the row above that touch them (overlap, or meet at a corner) with a union-find over runs; a region
 * reaches the edge when one of its runs touches the first or last column or lies in the first or last row. Memory is
 * one record per run (13 bytes), not per cell.
 */
export class VoidRegions {
  private parent = new Int32Array(1024);
  private cells = new Float64Array(1024);
  private edge = new Uint8Array(1024);
  private runs = 0;
  /** The previous row's runs: [start, end) columns and their ids. */
  private above: number[] = [];
  private row = 0;

  constructor(private readonly width: number, private readonly height: number) {}

  /** The next row's elevations (width values; NaN is a void). */
  addRow(z: Float32Array, offset = 0): void {
    const w = this.width, last = this.row === this.height - 1 || this.row === 0;
    const here: number[] = [];
    let k = 0; // index into this.above, in steps of 3
    for (let c = 0; c < w;) {
      if (z[offset + c] === z[offset + c]) { c++; continue; }
      const start = c;
      while (c < w && z[offset + c] !== z[offset + c]) c++;
      const id = this.newRun(c - start, last || start === 0 || c === w);
      // Runs above that touch [start − 1, c + 1): 8-connected.
      while (k < this.above.length && this.above[k + 1] < start) k += 3;
      for (let j = k; j < this.above.length && this.above[j] <= c; j += 3) this.union(id, this.above[j + 2]);
      here.push(start, c, id);
    }
    this.above = here;
    this.row++;
  }

  /** Whether the last row had voids (rows without any can then be skipped with skipRows). */
  get hasOpenRuns(): boolean { return this.above.length > 0; }

  /** `n` rows without voids, after a row without voids: nothing to join. */
  skipRows(n: number): void {
    this.row += n;
  }

  /** Void cells in regions enclosed by data, and in regions that reach the edge. */
  counts(): { interior: number; edge: number } {
    let interior = 0, edge = 0;
    for (let i = 0; i < this.runs; i++) {
      if (this.parent[i] !== i) continue;
      if (this.edge[i]) edge += this.cells[i]; else interior += this.cells[i];
    }
    return { interior, edge };
  }

  private newRun(cells: number, edge: boolean): number {
    if (this.runs === this.parent.length) {
      const n = this.parent.length * 2;
      const p = new Int32Array(n); p.set(this.parent); this.parent = p;
      const c = new Float64Array(n); c.set(this.cells); this.cells = c;
      const e = new Uint8Array(n); e.set(this.edge); this.edge = e;
    }
    const id = this.runs++;
    this.parent[id] = id; this.cells[id] = cells; this.edge[id] = edge ? 1 : 0;
    return id;
  }

  private find(i: number): number {
    const p = this.parent;
    while (p[i] !== i) { p[i] = p[p[i]]; i = p[i]; }
    return i;
  }

  private union(a: number, b: number): void {
    const ra = this.find(a), rb = this.find(b);
    if (ra === rb) return;
    const [root, child] = ra < rb ? [ra, rb] : [rb, ra];
    this.parent[child] = root;
    this.cells[root] += this.cells[child];
    this.edge[root] |= this.edge[child];
  }
}
