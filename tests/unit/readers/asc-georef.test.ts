// Issue #10, item 9: an ESRI ASCII grid whose georeference overflows or collapses, or whose header is ambiguous, is
// refused with a DemError naming the file, as the GeoTIFF reader refuses an unusable transform.
import { describe, expect, it } from 'vitest';
import { DemError } from '../../../src/core/dem';
import { readDem } from '../../../src/core/readers';

const enc = (s: string) => new TextEncoder().encode(s);
const WGS84 = 'GEOGCS["GCS_WGS_1984",DATUM["D_WGS_1984",SPHEROID["WGS_1984",6378137.0,298.257223563]],PRIMEM["Greenwich",0.0],UNIT["Degree",0.0174532925199433]]';

/** A 2 × 2 grid with the given header lines in place of the defaults. */
function grid(over: Record<string, string>, data = '1 2\n3 4\n'): Uint8Array {
  const header: Record<string, string> = { ncols: '2', nrows: '2', xllcorner: '500000', yllcorner: '4000000', cellsize: '30', ...over };
  return enc(Object.entries(header).filter(([, v]) => v !== '').map(([k, v]) => `${k} ${v}`).join('\n') + '\n' + data);
}

async function refusal(bytes: Uint8Array, prj?: string): Promise<string> {
  try {
    await readDem(bytes, { name: 'g.asc', prj });
  } catch (e) {
    expect(e).toBeInstanceOf(DemError);
    return (e as Error).message;
  }
  throw new Error('expected g.asc to be refused');
}

describe('ESRI ASCII grid georeference', () => {
  it('refuses corners that overflow any CRS (xllcorner 1e308, cellsize 1e307)', async () => {
    expect(await refusal(grid({ xllcorner: '1e308' }))).toMatch('g.asc declares an extent from 1e+308, 4,000,000 to 1e+308, 4,000,060; coordinates beyond ±100,000,000 are not on Earth in any CRS, so its header (xllcorner, yllcorner, cellsize) is corrupt.');
    expect(await refusal(grid({ xllcorner: '0', yllcorner: '0', cellsize: '1e307' }))).toMatch(/^g\.asc declares an extent from 0, 0 to 2e\+307, 2e\+307; coordinates beyond/);
    expect(await refusal(grid({ yllcorner: '-1e8' }))).toMatch(/^g\.asc declares an extent/);
    // The largest header a double holds: the extent overflows to Infinity.
    expect(await refusal(grid({ cellsize: '1e308' }))).toMatch(/^g\.asc declares an extent .*Infinity/);
  });

  it('refuses degenerate cells (1e-320, a legal double, or too small for their coordinates)', async () => {
    expect(await refusal(grid({ cellsize: '1e-320' }))).toMatch(/^g\.asc declares a cell size of 1e-320 × 1e-320, too small to be a DEM/);
    expect(await refusal(grid({ dx: '30', dy: '1e-12', cellsize: '' }))).toMatch(/too small to be a DEM/);
    expect(await refusal(grid({ xllcorner: '9e7', cellsize: '1e-5' }))).toBe(
      'g.asc declares a cell size of 0.00001 × 0.00001, too small to tell its cells apart at coordinates near 90,000,000.',
    );
  });

  it('refuses a geographic .prj whose coordinates are not longitudes and latitudes', async () => {
    expect(await refusal(grid({}), WGS84)).toBe("The .prj of g.asc declares a geographic CRS but the grid's coordinates are not longitudes and latitudes.");
  });

  it('reads the same header at sensible values, and 1 cm cells in UTM', async () => {
    const dem = await readDem(grid({ cellsize: '0.01' }), { name: 'g.asc' });
    expect(dem.georef.transform).toEqual([500000, 0.01, 0, 4000000.02, 0, -0.01]);
    const deg = await readDem(grid({ xllcorner: '-179.5', yllcorner: '-89.5', cellsize: '0.5' }), { name: 'g.asc', prj: WGS84 });
    expect(deg.georef.geographic).toBe(true);
  });
});

describe('ESRI ASCII grid header', () => {
  it('refuses a fractional ncols or nrows instead of rounding it', async () => {
    expect(await refusal(grid({ ncols: '2.5' }, '1 2 3\n4 5 6\n'))).toBe('g.asc: its header gives ncols 2.5, but the number of columns must be a whole number.');
    expect(await refusal(grid({ nrows: '1.9999' }))).toBe('g.asc: its header gives nrows 1.9999, but the number of rows must be a whole number.');
    // A whole number written with a decimal point is still whole.
    expect((await readDem(grid({ ncols: '2.0' }), { name: 'g.asc' })).width).toBe(2);
  });

  it('refuses header values that are not decimal numbers (hex, Infinity)', async () => {
    expect(await refusal(grid({ ncols: '0x2' }))).toBe('g.asc: the header value of ncols ("0x2") is not a number.');
    expect(await refusal(grid({ xllcorner: 'Infinity' }))).toBe('g.asc: the header value of xllcorner ("Infinity") is not a number.');
  });

  it('refuses a key given twice, and corner and centre together', async () => {
    const twice = enc('ncols 2\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize 1\ncellsize 2\n1 2\n3 4\n');
    expect(await refusal(twice)).toBe('g.asc: its header gives cellsize twice; which one is meant is unclear.');
    expect(await refusal(grid({ xllcenter: '0' }))).toBe('g.asc: its header gives both xllcorner and xllcenter; which one is meant is unclear.');
  });
});

describe('ESRI ASCII grid values', () => {
  it('refuses an elevation beyond float32, which would be stored as Infinity', async () => {
    expect(await refusal(grid({}, '1 2\n1e39 4\n'))).toBe('g.asc: the value 1e39 on line 7 is too large to be an elevation.');
    expect(await refusal(grid({}, '1 -1e300\n3 4\n'))).toBe('g.asc: the value -1e300 on line 6 is too large to be an elevation.');
    expect(await refusal(grid({}, '1 2\nInfinity 4\n'))).toBe('g.asc: "Infinity" on line 7 is not a number.');
  });

  it('keeps a nodata value beyond float32 as a void, and the float32 extremes as values', async () => {
    const dem = await readDem(grid({ nodata_value: '-1e39' }, '1 -1e39\n3 -3.4028234e38\n'), { name: 'g.asc' });
    expect(Number.isNaN(dem.elevations[1])).toBe(true);
    expect(dem.elevations[3]).toBe(Math.fround(-3.4028234e38));
  });
});
