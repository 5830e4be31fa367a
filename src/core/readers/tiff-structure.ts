/**
 * A structural check of a TIFF held in memory, before geotiff.js sees it: the header, the chain of image file
 * directories (bounded, without cycles) and every tag's data lying inside the file. geotiff.js follows a cyclic IFD
 * chain forever and allocates whatever a corrupt count declares, so these checks are what keeps a bad file from
 * hanging or exhausting memory.
 */
import { DemError } from '../dem';

const MAX_IFDS = 256;
const MAX_ENTRIES = 4096;
/** Bytes per value of each TIFF field type; unknown types are skipped (geotiff.js ignores them too). */
const TYPE_SIZE: Record<number, number> = { 1: 1, 2: 1, 3: 2, 4: 4, 5: 8, 6: 1, 7: 1, 8: 2, 9: 4, 10: 8, 11: 4, 12: 8, 13: 4, 16: 8, 17: 8, 18: 8 };

export function isTiffSignature(b: Uint8Array): boolean {
  if (b.length < 4) return false;
  const le = b[0] === 0x49 && b[1] === 0x49 && (b[2] === 42 || b[2] === 43) && b[3] === 0;
  const be = b[0] === 0x4d && b[1] === 0x4d && b[2] === 0 && (b[3] === 42 || b[3] === 43);
  return le || be;
}

/** Number of images (IFDs) in the file; throws a DemError naming the file for any structural fault. */
export function countTiffImages(name: string, b: Uint8Array): number {
  const truncated = () => new DemError(`${name} is truncated or corrupt: its TIFF directory points beyond the end of the file.`);
  if (!isTiffSignature(b) || b.length < 8) throw new DemError(`${name} is too short to be a GeoTIFF.`);
  const dv = new DataView(b.buffer, b.byteOffset, b.byteLength);
  const le = b[0] === 0x49;
  const big = dv.getUint16(2, le) === 43;
  const u16 = (o: number) => dv.getUint16(o, le);
  const u32 = (o: number) => dv.getUint32(o, le);
  const u64 = (o: number) => dv.getUint32(o + (le ? 0 : 4), le) + dv.getUint32(o + (le ? 4 : 0), le) * 2 ** 32;
  const n = b.length;
  if (big && n < 16) throw truncated();
  let offset = big ? u64(8) : u32(4);
  const seen = new Set<number>();
  let count = 0;
  while (offset !== 0) {
    if (seen.has(offset)) throw new DemError(`${name} is corrupt: its chain of TIFF directories loops back on itself.`);
    if (count >= MAX_IFDS) throw new DemError(`${name} is corrupt: it has more than ${MAX_IFDS} TIFF directories.`);
    seen.add(offset);
    const headSize = big ? 8 : 2;
    const entrySize = big ? 20 : 12;
    if (offset + headSize > n) throw truncated();
    const entries = big ? u64(offset) : u16(offset);
    if (entries === 0 || entries > MAX_ENTRIES) throw new DemError(`${name} is corrupt: a TIFF directory declares ${entries} entries.`);
    const end = offset + headSize + entries * entrySize;
    if (end + (big ? 8 : 4) > n) throw truncated();
    for (let e = 0; e < entries; e++) {
      const p = offset + headSize + e * entrySize;
      const size = TYPE_SIZE[u16(p + 2)];
      if (size === undefined) continue;
      const valueCount = big ? u64(p + 4) : u32(p + 4);
      const bytes = valueCount * size;
      if (bytes > (big ? 8 : 4)) {
        const at = big ? u64(p + 12) : u32(p + 8);
        if (at + bytes > n) throw truncated();
      }
    }
    offset = big ? u64(end) : u32(end);
    count++;
  }
  if (count === 0) throw new DemError(`${name} is corrupt: it holds no TIFF image.`);
  return count;
}
