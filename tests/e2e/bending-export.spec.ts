/**
 * A GLB exported with bending: the browser's download passes the Khronos validator and has exactly the positions the
 * CLI writes for the same project and level (both run src/core/pipeline.ts).
 */
import { test, expect } from '@playwright/test';
import { execFileSync } from 'node:child_process';
import { readFileSync } from 'node:fs';
import { createRequire } from 'node:module';
import path from 'node:path';
import { REPO_ROOT, waitReady } from './app-helpers';
import { centreHandles, download, flush, glbPositions, openProjectsApp } from './projects-helpers';

test('a bent GLB from the browser passes the validator and equals the CLI export', async ({ page }) => {
  await openProjectsApp(page);
  await page.evaluate(async (hs) => window.berann.setHandles(hs), await centreHandles(page, 600));
  await page.getByRole('button', { name: 'Berann', exact: true }).click();
  await waitReady(page);
  await flush(page);
  const level = await page.evaluate(() => window.berann.store.getState().level);

  const proj = await download(page, 'Download project');
  const saved = JSON.parse(proj.bytes.toString('utf8'));
  expect(saved.bending.curve.length).toBeGreaterThan(0);

  const glb = await download(page, 'Download glTF');
  const validator = createRequire(import.meta.url)('gltf-validator') as { validateBytes(b: Uint8Array, o?: object): Promise<{ issues: { numErrors: number } }> };
  expect((await validator.validateBytes(new Uint8Array(glb.bytes))).issues.numErrors).toBe(0);

  const cliOut = path.join(path.dirname(proj.file), 'cli-bent.glb');
  execFileSync(process.execPath, ['bin/berann.js', 'export', 'public/samples/fuji.tif', '--project', proj.file, '--level', String(level), '--out', cliOut, '--quiet'], { cwd: REPO_ROOT });
  const cli = glbPositions(new Uint8Array(readFileSync(cliOut)));
  const mine = glbPositions(new Uint8Array(glb.bytes));
  expect(mine.length).toBe(cli.length);
  for (let k = 0; k < cli.length; k++) expect(Buffer.from(mine[k].buffer).equals(Buffer.from(cli[k].buffer)), `primitive ${k}`).toBe(true);

  // And it is bent: the same export without the bending differs (the background drops by kilometres).
  const flatOut = path.join(path.dirname(proj.file), 'cli-flat.glb');
  execFileSync(process.execPath, ['bin/berann.js', 'export', 'public/samples/fuji.tif', '--project', proj.file, '--level', String(level), '--no-bending', '--out', flatOut, '--quiet'], { cwd: REPO_ROOT });
  const flat = glbPositions(new Uint8Array(readFileSync(flatOut)));
  let maxDrop = 0;
  for (let k = 0; k < flat.length; k++) for (let i = 1; i < flat[k].length; i += 3) maxDrop = Math.max(maxDrop, flat[k][i] - mine[k][i]);
  expect(maxDrop).toBeGreaterThan(1000);
});
