/** The nodata value both GeoTIFF exports write for empty cells: −FLT_MAX, the float32 nodata GDAL and EU-DEM use.
 *  A finite sentinel rather than NaN because several terrain importers mishandle NaN samples. */
export const EXPORT_NODATA = -3.4028234663852886e38;

export function hasNaN(...arrays: Float32Array[]): boolean {
  for (const a of arrays) for (let i = 0; i < a.length; i++) if (a[i] !== a[i]) return true;
  return false;
}
