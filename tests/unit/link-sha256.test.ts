import { createHash } from 'node:crypto';
import { readFileSync } from 'node:fs';
import { fileURLToPath } from 'node:url';
import { describe, expect, it } from 'vitest';
import { matchesSha256, sha256Hex } from '../../src/core/sha256';

const fuji = fileURLToPath(new URL('../../../shared/data/samples/fuji_srtm1_cog.tif', import.meta.url));

describe('sha256Hex', () => {
  it('matches the FIPS 180-2 vectors', async () => {
    expect(await sha256Hex(new TextEncoder().encode('abc'))).toBe('ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad');
    expect(await sha256Hex(new ArrayBuffer(0))).toBe('e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855');
  });

  it('hashes a real DEM file like node:crypto does', async () => {
    const bytes = readFileSync(fuji);
    const expected = createHash('sha256').update(bytes).digest('hex');
    expect(await sha256Hex(new Uint8Array(bytes.buffer, bytes.byteOffset, bytes.byteLength))).toBe(expected);
    expect(await matchesSha256(bytes, expected.toUpperCase())).toBe(true);
    const changed = Uint8Array.from(bytes);
    changed[1000] ^= 1;
    expect(await matchesSha256(changed, expected)).toBe(false);
  });

  it('hashes only the range of a view, not its whole buffer', async () => {
    const buf = new Uint8Array([0, 0x61, 0x62, 0x63, 0]);
    expect(await sha256Hex(buf.subarray(1, 4))).toBe(await sha256Hex(new TextEncoder().encode('abc')));
  });
});
