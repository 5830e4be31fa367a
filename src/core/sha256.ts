/**
 * SHA-256 of a DEM's bytes, the key that binds projects, links and stored DEMs to one file. Web Crypto is used
 * because it exists in every place core runs (Node ≥ 20, browsers, workers) and hashes a 100 MB DEM natively.
 */

function subtle(): SubtleCrypto {
  const s = globalThis.crypto?.subtle;
  // Web Crypto is missing only on insecure origins (plain http:// other than localhost); say so plainly.
  if (!s) throw new Error('SHA-256 is unavailable here: the page must be served over https:// or from localhost.');
  return s;
}

/** The SHA-256 of the bytes as 64 lower-case hex digits, as `sha256sum` prints it. */
export async function sha256Hex(bytes: ArrayBuffer | Uint8Array): Promise<string> {
  // digest() wants a BufferSource backed by an ArrayBuffer; a view is hashed over its own range only.
  const view = bytes instanceof Uint8Array ? bytes : new Uint8Array(bytes);
  const digest = await subtle().digest('SHA-256', view as Uint8Array<ArrayBuffer>);
  const out = new Uint8Array(digest);
  let hex = '';
  for (let i = 0; i < out.length; i++) hex += out[i].toString(16).padStart(2, '0');
  return hex;
}

/** Whether the bytes are the file a project or link refers to (its `dem.sha256`). */
export async function matchesSha256(bytes: ArrayBuffer | Uint8Array, expectedHex: string): Promise<boolean> {
  return (await sha256Hex(bytes)) === expectedHex.toLowerCase();
}
