// Bundles the CLI and its worker entry point with esbuild into dist/cli/:
//   berann.cjs          the CLI (src/cli/main.ts), CommonJS so that it can be compiled through V8's code cache;
//   berann.mjs          the entry point bin/berann.js imports: loads berann.cjs with the cache (see LOADER below);
//   deform-worker.mjs   the deformation worker (src/node/deform-worker.ts);
//   kernel.wasm         the deformation kernel's bytes (src/core/deformation/kernel.wasm.ts), which berann.mjs starts
//                       compiling before it loads berann.cjs.
import { build } from 'esbuild';
import { createHash } from 'node:crypto';
import { dirname, join } from 'node:path';
import { existsSync, mkdirSync, readdirSync, renameSync, rmSync, writeFileSync } from 'node:fs';
import { root } from './ensure.mjs';

// The worker is found at run time beside the bundle, as ./deform-worker.mjs (src/node/parallel-deform.ts); without it
// the CLI would still run, silently on one thread, so its source is required here.
const worker = join(root, 'src/node/deform-worker.ts');
if (!existsSync(worker)) throw new Error(`build-cli: the deformation worker ${worker} is missing`);
const outdir = join(root, 'dist/cli');

// zod's classic API re-exports its ~40 message locales as a namespace (z.locales), a quarter of the bundle that the
// CLI never uses (zod itself imports English directly): the namespace keeps only English.
const zodLocalesEnglishOnly = {
  name: 'zod-locales-english-only',
  setup(b) {
    b.onResolve({ filter: /[\\/]locales[\\/]index\.js$/ }, (a) => (/[\\/]zod[\\/]/.test(a.importer)
      ? { path: join(dirname(a.importer), a.path), namespace: 'zod-locales' } : undefined));
    b.onLoad({ filter: /.*/, namespace: 'zod-locales' }, (a) => ({
      contents: `export { default as en } from ${JSON.stringify(join(dirname(a.path), 'en.js'))};`, resolveDir: dirname(a.path),
    }));
  },
};

const common = {
  write: false, bundle: true, platform: 'node', target: 'node20', sourcemap: false, logLevel: 'warning',
  loader: { '.wasm': 'binary', '.glsl': 'text' }, plugins: [zodLocalesEnglishOnly],
};
const [cli, workerBuild] = await Promise.all([
  build({
    ...common, entryPoints: [join(root, 'src/cli/main.ts')], outfile: join(outdir, 'berann.cjs'), format: 'cjs',
    // parallel-deform.ts finds its worker beside the bundle through import.meta.url, which CommonJS lacks.
    define: { 'import.meta.url': '__berannBundleUrl' },
    banner: { js: "const __berannBundleUrl = require('node:url').pathToFileURL(__filename).href;" },
  }),
  build({
    ...common, entryPoints: [worker], outfile: join(outdir, 'deform-worker.mjs'), format: 'esm',
    banner: { js: "import { createRequire as __cr } from 'node:module'; const require = __cr(import.meta.url);" },
  }),
]);
const cliCode = cli.outputFiles[0].contents;

// The kernel's bytes, exactly as kernel.ts decodes them from the base64 it imports: V8 shares one compilation between
// compiles of the same bytes, so the loader's early compile (LOADER below) is the one preloadKernel and the workers get.
const kernelModule = await build({ ...common, entryPoints: [join(root, 'src/core/deformation/kernel.wasm.ts')], format: 'cjs', plugins: [] });
const kernelModuleObject = { exports: {} };
new Function('module', 'exports', kernelModule.outputFiles[0].text)(kernelModuleObject, kernelModuleObject.exports);
const kernelWasm = Buffer.from(kernelModuleObject.exports.KERNEL_WASM_BASE64 ?? '', 'base64');
if (kernelWasm.length < 8 || kernelWasm.readUInt32BE(0) !== 0x0061736d) throw new Error('build-cli: KERNEL_WASM_BASE64 is not a WASM module');
const id = createHash('sha256').update(cliCode).digest('hex').slice(0, 16);

// Node 20 has no compile cache for modules, and compiling the 1.4 MB bundle is a large part of a short export's
// start-up. So the bundle runs as a script compiled with V8's code cache: the first `export` or `info` after a build
// writes berann-<id>-<command>.cache (the bytecode of every function that run compiled, taken when it ends), later
// runs of the same build start from it. V8 checks a cache only against the source's length, hence the bundle's hash
// (id) in the name. A cache that cannot be written (a read-only install) or that V8 rejects (other V8 flags) only
// means compiling as without one.
//
// The V8 flags come first, since V8 keys a code cache to its flags too. The deformation kernel (WASM SIMD) runs for a
// fraction of a second, and V8's baseline tier (Liftoff) runs it 4-8 times slower than its optimizing tier, to which
// it moves a function only after many calls: most of a short export's kernel ran at Liftoff's pace. So WASM is compiled
// optimized and eagerly; the export starts that in the background while it reads (startDeformWorkers,
// src/node/parallel-deform.ts), and the worker threads, compiling the same bytes, get the compiled module from V8's
// process-wide cache.
//
// For \`export\`, the loader starts that compilation itself, before it reads and runs the bundle: the 60-70 ms of
// optimizing compilation (one background thread: the kernel is a few large functions) then run while this thread
// loads the bundle, when the second core has nothing else to do, instead of beside the DEM's read, which the
// workers' start-up already shares with it. preloadKernel, compiling the same bytes, gets the same module from V8's
// cache (or waits for it); the promise is kept so that the module is not collected before. V8 decodes the module on
// a background thread but starts compiling it from a task on this thread's event loop, which a thread busy loading
// the bundle would only run when the bundle is loaded: so the bundle and its cache are read asynchronously, a turn of
// the event loop in which that task runs.
const LOADER = `// Generated by scripts/build-cli.mjs: runs berann.cjs through V8's code cache, with WASM optimized up front (see there).
import { setFlagsFromString } from 'node:v8';
setFlagsFromString('--no-liftoff');
setFlagsFromString('--no-wasm-lazy-compilation');
import { createRequire } from 'node:module';
import { readFileSync, renameSync, writeFileSync } from 'node:fs';
import { readFile } from 'node:fs/promises';
import { dirname } from 'node:path';
import { fileURLToPath } from 'node:url';
import { Script } from 'node:vm';

// The command, for the cache to read (the CLI's own argv is given to main() later).
const command = process.argv.slice(2).find((a) => a === 'export' || a === 'info') ?? null;
let kernel = null;
if (command === 'export') {
  try {
    kernel = WebAssembly.compile(readFileSync(fileURLToPath(new URL('./kernel.wasm', import.meta.url))));
    kernel.catch(() => { /* preloadKernel compiles (and reports) for itself */ });
  } catch { /* no kernel.wasm: preloadKernel compiles it later */ }
}
const file = fileURLToPath(new URL('./berann.cjs', import.meta.url));
const cachePath = (command) => fileURLToPath(new URL(\`./berann-${id}-\${command}.cache\`, import.meta.url));
const readCache = async () => {
  for (const c of command ? [command] : ['export', 'info']) {
    try { return await readFile(cachePath(c)); } catch { /* none yet */ }
  }
  return undefined;
};
const [source, cachedData] = await Promise.all([readFile(file, 'utf8'), readCache()]);
const script = new Script(\`(function (exports, require, module, __filename, __dirname) {\${source}\\n})\`,
  { filename: file, ...(cachedData ? { cachedData } : {}) });
const mod = { exports: {} };
script.runInThisContext()(mod.exports, createRequire(file), mod, file, dirname(file));
let fresh = command !== null && (cachedData === undefined || script.cachedDataRejected === true);

export async function main(argv) {
  const code = await mod.exports.main(argv);
  kernel = null;
  if (fresh && argv[0] === command) {
    fresh = false; // once per process (a caller may run several commands)
    try {
      const tmp = \`\${cachePath(command)}.tmp-\${process.pid}\`;
      writeFileSync(tmp, script.createCachedData());
      renameSync(tmp, cachePath(command));
    } catch { /* not writable: compile each time */ }
  }
  return code;
}
`;

// Outputs are written to a temporary name and renamed, so a CLI started while another process rebuilds (bin/berann.js
// rebuilds when src/ changed) never imports a half-written bundle.
mkdirSync(outdir, { recursive: true });
const put = (name, contents) => {
  const path = join(outdir, name), tmp = `${path}.tmp-${process.pid}`;
  writeFileSync(tmp, contents);
  renameSync(tmp, path);
};
put('deform-worker.mjs', workerBuild.outputFiles[0].contents);
put('kernel.wasm', kernelWasm);
put('berann.cjs', cliCode);
put('berann.mjs', LOADER);
// Caches of earlier builds are of no use any more.
for (const f of readdirSync(outdir)) if (f.endsWith('.cache') && !f.startsWith(`berann-${id}-`)) rmSync(join(outdir, f), { force: true });
