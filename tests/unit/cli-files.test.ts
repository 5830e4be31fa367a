// The CLI's guard against writing the report over an input or the output (src/cli/files.ts: sameFile,
// checkReportPath, siblingPrjNames), for files that exist and for paths that do not exist yet.
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { linkSync, mkdirSync, mkdtempSync, rmSync, symlinkSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { checkReportPath, sameFile, siblingPrjNames } from '../../src/cli/files';
import { UsageError } from '../../src/cli/args';

let dir: string;
const at = (...p: string[]) => join(dir, ...p);

beforeAll(() => {
  dir = mkdtempSync(join(tmpdir(), 'berann-files-'));
  mkdirSync(at('real'));
  symlinkSync(at('real'), at('link'));
  writeFileSync(at('real', 'a.json'), '{}');
  linkSync(at('real', 'a.json'), at('hard.json'));
  symlinkSync(at('real', 'a.json'), at('soft.json'));
});
afterAll(() => rmSync(dir, { recursive: true, force: true }));

describe('sameFile', () => {
  it('existing files: by device and inode (hard and symbolic links)', () => {
    expect(sameFile(at('real', 'a.json'), at('hard.json'))).toBe(true);
    expect(sameFile(at('soft.json'), at('real', 'a.json'))).toBe(true);
    expect(sameFile(at('link', 'a.json'), at('hard.json'))).toBe(true);
    expect(sameFile(at('real', 'a.json'), at('real', 'b.json'))).toBe(false);
  });

  it('paths that do not exist yet: the real folder and the name', () => {
    expect(sameFile(at('real', 'x.glb'), at('link', 'x.glb'))).toBe(true);
    expect(sameFile(at('real', 'x.glb'), join(dir, 'link', '..', 'real', '.', 'x.glb'))).toBe(true);
    expect(sameFile(at('real', 'x.glb'), at('link', 'y.glb'))).toBe(false);
    // One exists, the other not: never the same.
    expect(sameFile(at('real', 'a.json'), at('link', 'x.glb'))).toBe(false);
    // A folder that does not exist either: by the resolved path.
    expect(sameFile(at('nowhere', 'x'), join(dir, 'nowhere', '.', 'x'))).toBe(true);
    expect(sameFile(at('nowhere', 'x'), at('nowhere', 'y'))).toBe(false);
  });
});

describe('checkReportPath', () => {
  const others = (out: string, dem = at('real', 'dem.asc')) => [
    { role: 'DEM', path: dem }, { role: 'project file', path: at('real', 'a.json') }, { role: 'texture', path: undefined },
    ...siblingPrjNames(dem).map((path) => ({ role: '.prj beside the DEM', path })), { role: 'output (--out)', path: out },
  ];
  const refusal = (report: string, out: string, dem?: string): string | null => {
    try { checkReportPath(report, others(out, dem)); return null; } catch (e) {
      expect(e).toBeInstanceOf(UsageError);
      return (e as Error).message;
    }
  };

  it('refuses the output through a symlinked folder when neither exists yet (--out real/x.glb --report link/x.glb)', () => {
    expect(refusal(at('link', 'x.glb'), at('real', 'x.glb'))).toMatch(/is the output \(--out\);/);
    expect(refusal(at('real', 'x.glb'), at('real', 'x.glb'))).toMatch(/is the output \(--out\);/);
    expect(refusal(at('link', 'r.json'), at('real', 'x.glb'))).toBeNull();
  });

  it('refuses the .prj names beside an .asc DEM whether or not they exist', () => {
    expect(siblingPrjNames(at('real', 'dem.asc'))).toEqual([at('real', 'dem.prj'), at('real', 'dem.PRJ')]);
    expect(siblingPrjNames(at('real', 'dem.ASC'))).toEqual([at('real', 'dem.prj'), at('real', 'dem.PRJ')]);
    expect(siblingPrjNames(at('real', 'dem.tif'))).toEqual([]);
    expect(refusal(at('real', 'dem.prj'), at('o.glb'))).toMatch(/is the \.prj beside the DEM;/);
    expect(refusal(at('link', 'dem.PRJ'), at('o.glb'))).toMatch(/is the \.prj beside the DEM;/);
    writeFileSync(at('real', 'dem.prj'), 'PROJCS[]');
    expect(refusal(at('link', 'dem.prj'), at('o.glb'))).toMatch(/is the \.prj beside the DEM;/);
    expect(refusal(at('real', 'dem.prj'), at('o.glb'), at('real', 'dem.tif'))).toBeNull();
  });

  it('refuses existing inputs by inode, and a directory', () => {
    expect(refusal(at('hard.json'), at('o.glb'))).toMatch(/is the project file;/);
    expect(refusal(at('link'), at('o.glb'))).toMatch(/is a directory, not a file$/);
    expect(refusal(at('report.json'), at('o.glb'))).toBeNull();
  });
});
