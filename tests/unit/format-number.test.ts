// formatNumber (src/core/format-number.ts) writes what toLocaleString('en-US', { maximumFractionDigits }) writes,
// without ICU (whose first use cost every CLI start ~17 ms, issue #11); and the CLI's start-up no longer uses ICU.
import { describe, expect, it } from 'vitest';
import { spawnSync } from 'node:child_process';
import { mkdtempSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { formatNumber } from '../../src/core/format-number';
import * as bounds from '../../src/core/project/bounds';

const icu = (n: number, d: number) => n.toLocaleString('en-US', { maximumFractionDigits: d });

describe('formatNumber', () => {
  it('is toLocaleString en-US for the schemas\' bounds, halves, carries, huge, tiny and negative numbers', () => {
    const values = [
      ...(Object.values(bounds) as unknown[]).filter((v): v is number => typeof v === 'number').flatMap((v) => [v, -v]),
      0, -0, 0.5, 1.5, 2.5, -2.5, 0.0005, 0.0015, 1.0005, 9.9995, 999.9995, 99_999.9999, 0.1 + 0.2, 123_456_789.123456,
      1e-7, -0.0004, 1e20, 1e21, 1.5e22, 43_086_520_625_784_310, 5e-324, Number.MAX_VALUE, NaN, Infinity, -Infinity,
    ];
    let s = 12345;
    const rnd = () => { s = (s * 16807) % 2147483647; return s / 2147483647; };
    for (let i = 0; i < 2_000; i++) {
      values.push((rnd() - 0.5) * 10 ** (Math.floor(rnd() * 60) - 30), Math.round((rnd() - 0.5) * 1e7) / 1000 + 0.0005, Math.round((rnd() - 0.5) * 1e9));
    }
    const wrong = values.flatMap((v) => [0, 1, 3, 6].filter((d) => formatNumber(v, d) !== icu(v, d)).map((d) => `${v} (${d}): ${formatNumber(v, d)} ≠ ${icu(v, d)}`));
    expect(wrong.slice(0, 5)).toEqual([]);
    expect(formatNumber(1_048_576)).toBe('1,048,576');
    expect(formatNumber(-100_000_000, 3)).toBe('-100,000,000');
  });

  it('leaves ICU unused while the project and bending schemas are built', async () => {
    const { build } = await import('esbuild');
    const src = (f: string) => JSON.stringify(fileURLToPath(new URL(`../../src/core/${f}`, import.meta.url)));
    const bundle = await build({
      stdin: { contents: `import ${src('project/schema.ts')};\nimport ${src('bending/schema.ts')};`, resolveDir: process.cwd(), loader: 'ts' },
      bundle: true, write: false, platform: 'node', format: 'esm', logLevel: 'silent',
    });
    // A fresh process in which toLocaleString and Intl.NumberFormat throw, then the schemas are built.
    const dir = mkdtempSync(join(tmpdir(), 'berann-format-number-'));
    writeFileSync(join(dir, 'schemas.mjs'), bundle.outputFiles[0].text);
    writeFileSync(join(dir, 'probe.mjs'), "Number.prototype.toLocaleString = () => { throw new Error('toLocaleString called'); };\n" +
      "Intl.NumberFormat = function () { throw new Error('Intl.NumberFormat called'); };\n" +
      "await import('./schemas.mjs');\nconsole.log('built');\n");
    const r = spawnSync(process.execPath, [join(dir, 'probe.mjs')], { encoding: 'utf8' });
    rmSync(dir, { recursive: true, force: true });
    expect(r.stderr).not.toMatch(/called/);
    expect(r.stdout.trim()).toBe('built');
  }, 60_000);
});
