/**
 * Ctrl-C at any moment of a streamed export: the output's temporary file exists for the whole run (tiles are written
 * as they are made), so a signal must be handled between windows and tiles: it removes the temporary file and exits
 * with 128 + n, promptly, leaving nothing.
 */
import { describe, it, expect, beforeAll, afterAll } from 'vitest';
import { spawn } from 'node:child_process';
import { mkdtempSync, readdirSync, readFileSync, rmSync, writeFileSync, existsSync } from 'node:fs';
import { createHash } from 'node:crypto';
import { constants, tmpdir } from 'node:os';
import { join } from 'node:path';
import { fileURLToPath } from 'node:url';

const repo = fileURLToPath(new URL('../..', import.meta.url));
const bin = join(repo, 'bin', 'berann.js');
const FRONTRANGE = fileURLToPath(new URL('../../../shared/data/samples/frontrange_srtmgl3.tif', import.meta.url));

let dir: string;
beforeAll(() => {
  dir = mkdtempSync(join(tmpdir(), 'berann-stream-sig-'));
  writeFileSync(join(dir, 'p.json'), JSON.stringify({
    format: 'berann-project', version: 1, name: 'sig',
    dem: { name: 'frontrange_srtmgl3.tif', sha256: createHash('sha256').update(readFileSync(FRONTRANGE)).digest('hex'), source: 'file' },
    deformation: { method: 'mls', exponent: 2, alpha: 1, influenceRadius: null },
    handles: [
      { id: 'a', kind: 'point', from: [-105.6, 40.3, 3000], to: [-105.59, 40.29, 3100] },
      { id: 'b', kind: 'point', from: [-105.5, 40.2, 3000], to: [-105.5, 40.2, 3000] },
    ],
  }));
});
afterAll(() => rmSync(dir, { recursive: true, force: true }));

const temporaries = () => readdirSync(dir).filter((f) => f.includes('.tmp-'));

describe('a streamed export stops at once on a signal, leaving nothing', () => {
  for (const sig of ['SIGINT', 'SIGTERM', 'SIGHUP'] as const) {
    it(`${sig} while tiles are being written: exit ${128 + constants.signals[sig]} within 1 s, no output, no temporary file`, async () => {
      const out = `out-${sig}.tif`;
      // Windows of 4 rows on one thread: a few seconds of reading, deforming and writing.
      const r = await new Promise<{ code: number | null; signal: NodeJS.Signals | null; afterSignalMs: number; stderr: string; sawTmp: boolean }>((resolve, reject) => {
        const p = spawn(process.execPath, [bin, 'export', FRONTRANGE, '--project', 'p.json', '--out', out, '--format', 'dem', '--window-rows', '4', '--threads', '1'], { cwd: dir });
        let stderr = '', sentAt = 0, sawTmp = false;
        const poll = setInterval(() => {
          if (sentAt || !/deforming and writing/.test(stderr)) return;
          if (temporaries().length === 0) return;
          sawTmp = true;
          sentAt = Date.now();
          p.kill(sig);
        }, 10);
        p.stderr.setEncoding('utf8').on('data', (d: string) => { stderr += d; });
        p.on('error', reject);
        p.on('close', (code, signal) => { clearInterval(poll); resolve({ code, signal, afterSignalMs: sentAt ? Date.now() - sentAt : -1, stderr, sawTmp }); });
      });
      expect(r.sawTmp, r.stderr).toBe(true);
      expect(r.code, `signal ${r.signal}; ${r.stderr}`).toBe(128 + constants.signals[sig]);
      expect(r.afterSignalMs).toBeLessThan(1000);
      expect(existsSync(join(dir, out))).toBe(false);
      expect(temporaries()).toEqual([]);
    }, 60_000);
  }
});
