/**
 * A remote DEM read with one download. A first range request, the size of the block the range reader asks first,
 * tells the file's size (its Content-Range). A file of at most MAX_WHOLE_REMOTE_BYTES is then fetched whole (the rest
 * of it by a second range, so no byte comes twice) and read from memory, and its bytes go back with the DEM: the
 * project made on it hashes and stores them rather than downloading the file again (ProjectSession). A bigger file,
 * or one whose size the host does not tell, is read by range requests, only the blocks the preview needs.
 * Every request goes through remote.ts's BoundedClient: no credentials, its bounds, its sentences for what failed.
 */
import { DemError, type Dem } from '../../core/dem';
import { readDem, readGeoTiffUrl } from '../../core/readers/index';
import { BoundedClient, checkRemoteAddress } from '../../core/readers/remote';
import { isTiffSignature } from '../../core/readers/tiff-structure';
import { MAX_WHOLE_REMOTE_BYTES } from '../projects/remote-dem';

/** geotiff.js's block size: a file no longer than this arrives whole with the first answer. */
export const FIRST_RANGE_BYTES = 64 * 1024;

/** The share of the progress bar the download takes, when the file is fetched whole; reading it takes the rest. */
const DOWNLOAD_SHARE = 0.5;

export interface RemoteRead {
  dem: Dem;
  /** The file's bytes, when it was small enough to be fetched whole. */
  bytes?: ArrayBuffer;
}

/** A BoundedClient that also says how many bytes have arrived, for the progress bar. */
class CountingClient extends BoundedClient {
  private arrived = 0;

  constructor(url: URL, name: string, private readonly onBytes: (arrived: number) => void) {
    super(url, name);
  }

  override count(bytes: number, reader: ReadableStreamDefaultReader<Uint8Array>): void {
    super.count(bytes, reader);
    this.arrived += bytes;
    this.onBytes(this.arrived);
  }
}

/** The byte range an answer holds, from its Content-Range (`bytes 0-65535/2124493`). */
function rangeOf(header: string | undefined): { start: number; end: number; total: number } | null {
  const m = /^\s*bytes\s+(\d+)-(\d+)\/(\d+)\s*$/i.exec(header ?? '');
  return m ? { start: Number(m[1]), end: Number(m[2]), total: Number(m[3]) } : null;
}

export async function readRemoteDem(
  url: string, name: string, onProgress?: (fraction: number) => void, opts: { wholeLimit?: number } = {},
): Promise<RemoteRead> {
  const limit = opts.wholeLimit ?? MAX_WHOLE_REMOTE_BYTES;
  const byRanges = async (): Promise<RemoteRead> => ({ dem: await readGeoTiffUrl(url, { name, onProgress }) });
  let size: number | null = null;
  const client = new CountingClient(checkRemoteAddress(url, name), name, (arrived) => {
    if (size) onProgress?.(DOWNLOAD_SHARE * Math.min(1, arrived / size));
  });

  const first = await client.request({ headers: { Range: `bytes=0-${FIRST_RANGE_BYTES - 1}` } });
  const head = rangeOf(first.getHeader('content-range'));
  // Too big to hold, or of a size the host does not tell (it hides Content-Range): only the blocks needed. The first
  // block read here is asked again by the range reader; it is at most 64 KiB of a file of over 64 MiB.
  if (!head || head.start !== 0 || head.total > limit) {
    void first.getData().catch(() => undefined);
    return byRanges();
  }
  size = head.total;
  const start = new Uint8Array(await first.getData()); // a web page is told by its first bytes, there
  if (!isTiffSignature(start)) {
    throw new DemError(`${name} could not be opened as a GeoTIFF over the network (the file at ${client.host} is not a TIFF).`);
  }
  const bytes = new Uint8Array(size);
  bytes.set(start.subarray(0, size));
  if (start.byteLength < size) {
    const restRes = await client.request({ headers: { Range: `bytes=${start.byteLength}-${size - 1}` } });
    const rest = rangeOf(restRes.getHeader('content-range'));
    if (!rest || rest.start !== start.byteLength || rest.end !== size - 1 || rest.total !== size) {
      // Not the rest of the same file (it changed between the two answers, or the host answered another range).
      void restRes.getData().catch(() => undefined);
      return byRanges();
    }
    const tail = new Uint8Array(await restRes.getData());
    if (tail.byteLength !== size - start.byteLength) return byRanges();
    bytes.set(tail, start.byteLength);
  }
  onProgress?.(DOWNLOAD_SHARE);
  const dem = await readDem(bytes, { name, onProgress: (f) => onProgress?.(DOWNLOAD_SHARE + (1 - DOWNLOAD_SHARE) * f) });
  return { dem, bytes: bytes.buffer };
}
