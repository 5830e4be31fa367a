// Installs what `npm start` and `npm test` need when it is missing. Plain Node, no dependencies:
// it runs before node_modules exists.
import { existsSync, statSync, readdirSync } from 'node:fs';
import { spawnSync } from 'node:child_process';
import { join, dirname } from 'node:path';
import { fileURLToPath } from 'node:url';

export const root = join(dirname(fileURLToPath(import.meta.url)), '..');
export const CHROMIUM = process.env.BERANN_CHROMIUM || '/usr/bin/chromium';

export function run(cmd, args, opts = {}) {
  const r = spawnSync(cmd, args, { stdio: 'inherit', cwd: root, ...opts });
  if (r.error) throw r.error;
  return r.status ?? 1;
}

function mustRun(cmd, args, what) {
  const status = run(cmd, args);
  if (status !== 0) {
    console.error(`berann: ${what} failed (exit ${status}).`);
    process.exit(status);
  }
}

/** node_modules is considered current when it is newer than package-lock.json. */
export function ensureNodeModules() {
  const lock = join(root, 'package-lock.json');
  const marker = join(root, 'node_modules', '.package-lock.json');
  if (existsSync(marker) && (!existsSync(lock) || statSync(marker).mtimeMs >= statSync(lock).mtimeMs - 1000)) return;
  console.error('berann: installing node_modules …');
  mustRun('npm', existsSync(lock) ? ['ci', '--no-audit', '--no-fund'] : ['install', '--no-audit', '--no-fund'], 'npm install');
}

/** Playwright cannot download a browser here, so the tests use Debian's Chromium, installed from apt if missing. */
export function ensureChromium() {
  if (existsSync(CHROMIUM)) return;
  console.error('berann: Chromium is missing; installing it with apt-get …');
  const sudo = process.getuid && process.getuid() === 0 ? [] : ['sudo'];
  const apt = (args) => (sudo.length ? run('sudo', ['apt-get', ...args]) : run('apt-get', args));
  if (apt(['update', '-qq']) !== 0 || apt(['install', '-y', '-qq', 'chromium']) !== 0 || !existsSync(CHROMIUM)) {
    console.error(`berann: could not install Chromium at ${CHROMIUM}. Install Debian's "chromium" package, or set BERANN_CHROMIUM.`);
    process.exit(1);
  }
}

function newestMtime(dir) {
  if (!existsSync(dir)) return 0;
  let t = statSync(dir).mtimeMs;
  if (!statSync(dir).isDirectory()) return t;
  for (const e of readdirSync(dir, { withFileTypes: true })) {
    const p = join(dir, e.name);
    t = Math.max(t, e.isDirectory() ? newestMtime(p) : statSync(p).mtimeMs);
  }
  return t;
}

/** Builds the app into dist/app when any source is newer than the last build. */
export function ensureAppBuilt(force = false) {
  const stamp = join(root, 'dist', 'app', 'index.html');
  const inputs = ['src', 'shaders', 'public', 'index.html', 'vite.config.ts', 'package-lock.json'];
  const newest = Math.max(...inputs.map((p) => newestMtime(join(root, p))));
  if (!force && existsSync(stamp) && statSync(stamp).mtimeMs >= newest) return;
  console.error('berann: building the app …');
  mustRun(process.execPath, [join(root, 'node_modules', 'vite', 'bin', 'vite.js'), 'build', '--logLevel', 'warn'], 'vite build');
}

/** Bundles the CLI into dist/cli (plain JS, so worker threads need no TS loader). */
export function ensureCliBuilt(force = false) {
  const out = join(root, 'dist', 'cli', 'berann.mjs');
  const newest = newestMtime(join(root, 'src'));
  if (!force && existsSync(out) && statSync(out).mtimeMs >= newest) return;
  mustRun(process.execPath, [join(root, 'scripts', 'build-cli.mjs')], 'CLI build');
}
