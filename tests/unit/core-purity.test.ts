// The two checks that keep src/core pure (npm test runs both on the real sources, scripts/test.mjs): they must fail
// on what they exist to catch. Probe files are written to a temporary folder, never into src/core, with the repo's
// own biome.json and a tsconfig that extends tsconfig.core.json.
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { spawnSync } from 'node:child_process';
import { copyFileSync, mkdirSync, mkdtempSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { fileURLToPath } from 'node:url';

const repo = fileURLToPath(new URL('../..', import.meta.url));
const biome = join(repo, 'node_modules', '@biomejs', 'biome', 'bin', 'biome');
const tsc = join(repo, 'node_modules', 'typescript', 'bin', 'tsc');

let dir: string;
let probes = 0;
beforeAll(() => {
  dir = mkdtempSync(join(tmpdir(), 'berann-core-purity-'));
  copyFileSync(join(repo, 'biome.json'), join(dir, 'biome.json'));
  mkdirSync(join(dir, 'src', 'core', 'export'), { recursive: true });
  mkdirSync(join(dir, 'src', 'ui'), { recursive: true });
});
afterAll(() => rmSync(dir, { recursive: true, force: true }));

/** Lints one file of source at `path` (relative to a project with the repo's biome.json); the exit status and output. */
function lint(path: string, source: string): { status: number | null; out: string } {
  writeFileSync(join(dir, path), source);
  const r = spawnSync(process.execPath, [biome, 'lint', path], { cwd: dir, encoding: 'utf8' });
  return { status: r.status, out: r.stdout + r.stderr };
}

/** Type-checks one file of source with tsconfig.core.json's options; tsc's exit status and diagnostics. */
function typecheck(source: string): { status: number | null; out: string } {
  const name = `probe${++probes}`;
  writeFileSync(join(dir, `${name}.ts`), source);
  writeFileSync(join(dir, `${name}.json`), JSON.stringify({ extends: join(repo, 'tsconfig.core.json'), include: [`${name}.ts`] }));
  const r = spawnSync(process.execPath, [tsc, '--noEmit', '-p', join(dir, `${name}.json`)], { cwd: dir, encoding: 'utf8' });
  return { status: r.status, out: r.stdout + r.stderr };
}

describe('biome lint: the imports src/core may not make', () => {
  const forbidden = [
    "import 'node:fs';",
    "import { readFileSync } from 'fs';",
    "import { readFile } from 'fs/promises';",
    "import { join } from 'path';",
    "import { Worker } from 'worker_threads';",
    "import { deflateSync } from 'zlib';",
    "import { createHash } from 'crypto';",
    "import { spawn } from 'child_process';",
    "import { fileURLToPath } from 'url';",
    "import { cpus } from 'os';",
    "const z = await import('node:zlib');",
    "import * as THREE from 'three';",
    "import type { Mesh } from 'three';",
    "import { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';",
    "import { menu } from '../../ui/menus';",
    "import { scene } from '../../render/scene';",
    "import { nodeDeflate } from '../../node/codecs';",
  ];
  it.each(forbidden)('refuses %s in src/core', (source) => {
    const r = lint('src/core/export/probe.ts', `${source}\nexport {};\n`);
    expect(r.status, r.out).not.toBe(0);
    expect(r.out).toMatch(/noRestrictedImports/);
    expect(r.out).toMatch(/src\/core is pure|src\/core depends on nothing outside it/);
  }, 30_000);

  it('allows the core its own modules and its browser-safe dependencies', () => {
    const r = lint('src/core/export/probe.ts', [
      "import { z } from 'zod';", "import { fromArrayBuffer } from 'geotiff';", "import { zlibSync } from 'fflate';",
      "import { encode } from 'fast-png';", "import type { Vec3 } from '../handle';", "import { crc32 } from '../crc32';",
      "export { z, fromArrayBuffer, zlibSync, encode, crc32 };", 'export type { Vec3 };', '',
    ].join('\n'));
    expect(r.status, r.out).toBe(0);
  }, 30_000);

  it('leaves the other layers free to use Node and three.js', () => {
    const r = lint('src/ui/probe.ts', "import 'node:fs';\nimport * as THREE from 'three';\nexport { THREE };\n");
    expect(r.status, r.out).toBe(0);
  }, 30_000);
});

describe('tsconfig.core.json: neither DOM nor Node in the core', () => {
  it.each([
    ['document', 'export const t = document.title;'],
    ['window', 'export const w = window.innerWidth;'],
    ['an HTMLCanvasElement', 'export function f(c: HTMLCanvasElement): number { return c.width; }'],
    ['process', 'export const e = process.env.HOME;'],
    ['Buffer', "export const b = Buffer.from('x');"],
    ['require', "export const m = require('fs');"],
  ])('fails on %s', (_what, source) => {
    const r = typecheck(source);
    expect(r.status, r.out).not.toBe(0);
    expect(r.out).toMatch(/error TS\d+: Cannot find name/);
  }, 60_000);

  it('allows what browsers, Web Workers and Node all have', () => {
    const r = typecheck([
      'export async function f(u: string): Promise<string> {',
      '  const body = (await fetch(u)).body!.pipeThrough(new DecompressionStream("gzip"));',
      '  const bytes = new Uint8Array(await new Response(body).arrayBuffer());',
      '  const hash = await crypto.subtle.digest("SHA-256", bytes);',
      '  return new TextDecoder().decode(bytes) + new Blob([hash]).size + new URL(u).host;',
      '}', '',
    ].join('\n'));
    expect(r.status, r.out).toBe(0);
  }, 60_000);
});
