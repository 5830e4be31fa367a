// Bundles the CLI and its worker entry points with esbuild into dist/cli/.
import { build } from 'esbuild';
import { join } from 'node:path';
import { existsSync } from 'node:fs';
import { root } from './ensure.mjs';

const entryPoints = { berann: join(root, 'src/cli/main.ts') };
const worker = join(root, 'src/core/deformation/worker-node.ts');
if (existsSync(worker)) entryPoints['deform-worker'] = worker;

await build({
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
