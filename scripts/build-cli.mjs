// Bundles the CLI and its worker entry points with esbuild into dist/cli/.
import { build } from 'esbuild';
import { join } from 'node:path';
import { existsSync, mkdirSync, renameSync, writeFileSync } from 'node:fs';
import { root } from './ensure.mjs';

// The worker is found at run time beside the bundle, as ./deform-worker.mjs (src/node/parallel-deform.ts); without it
// the CLI would still run, silently on one thread, so its source is required here.
const worker = join(root, 'src/node/deform-worker.ts');
if (!existsSync(worker)) throw new Error(`build-cli: the deformation worker ${worker} is missing`);
const entryPoints = { berann: join(root, 'src/cli/main.ts'), 'deform-worker': worker };

// Outputs are written to a temporary name and renamed, so a CLI started while another process rebuilds (bin/berann.js
// rebuilds when src/ changed) never imports a half-written bundle.
const result = await build({
  write: false,
  entryPoints,
  outdir: join(root, 'dist/cli'),
  outExtension: { '.js': '.mjs' },
  bundle: true,
  platform: 'node',
  format: 'esm',
  target: 'node20',
  sourcemap: false,
  logLevel: 'warning',
  loader: { '.wasm': 'binary', '.glsl': 'text' },
  // geotiff's optional decoders pull in Node-incompatible web workers; they are not used in Node.
  banner: { js: "import { createRequire as __cr } from 'node:module'; const require = __cr(import.meta.url);" },
});
for (const f of result.outputFiles) {
  mkdirSync(join(f.path, '..'), { recursive: true });
  const tmp = `${f.path}.tmp-${process.pid}`;
  writeFileSync(tmp, f.contents);
  renameSync(tmp, f.path);
}
