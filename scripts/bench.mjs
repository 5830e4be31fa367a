// npm run bench: bundles bench/core.ts (and the deformation worker beside it, so deformGridParallel finds it) with
// esbuild into a temporary folder and runs it. `--make-fuji` regenerates bench/fuji-71.json first; `--phases` runs
// only the export-phases and codec benchmarks (bench/export-phases.ts, bench/codecs.ts; with `--big` the generated
// 282M-cell export too, bench/big-export.ts, which a full run includes unless `--no-big`), `--cli <bin/berann.js>`
// times another checkout's CLI.
import { build } from 'esbuild';
import { mkdtempSync, rmSync, writeFileSync } from 'node:fs';
import { join, dirname } from 'node:path';
import { tmpdir } from 'node:os';
import { fileURLToPath, pathToFileURL } from 'node:url';

const root = join(dirname(fileURLToPath(import.meta.url)), '..');
const out = mkdtempSync(join(tmpdir(), 'berann-bench-build-'));
try {
  writeFileSync(join(out, 'entry.ts'), `export { main } from ${JSON.stringify(join(root, 'bench/core.ts'))};\n`);
  await build({
    entryPoints: { core: join(out, 'entry.ts'), 'deform-worker': join(root, 'src/node/deform-worker.ts') },
    outdir: out, outExtension: { '.js': '.mjs' }, bundle: true, platform: 'node', format: 'esm', target: 'node20',
    logLevel: 'warning',
    banner: { js: "import { createRequire as __cr } from 'node:module'; const require = __cr(import.meta.url);" },
  });
  const { main } = await import(pathToFileURL(join(out, 'core.mjs')).href);
  const cli = process.argv.indexOf('--cli');
  process.exitCode = await main(root, {
    makeFuji: process.argv.includes('--make-fuji'), phasesOnly: process.argv.includes('--phases'),
    big: process.argv.includes('--phases') ? process.argv.includes('--big') : !process.argv.includes('--no-big'),
    ...(cli > 0 ? { cliBin: process.argv[cli + 1] } : {}),
  });
} finally {
  rmSync(out, { recursive: true, force: true });
}
