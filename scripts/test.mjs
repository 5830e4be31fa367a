// `npm test`: installs what is missing (node_modules, Chromium), type-checks and lints (the whole project, and the
// core alone without DOM or Node types), builds, then runs every test: the core tests (Vitest, in Node) and the app
// tests (Playwright, headless Chromium on SwiftShader).
import { ensureNodeModules, ensureChromium, ensureAppBuilt, ensureCliBuilt, run, root } from './ensure.mjs';
import { join } from 'node:path';
import { readFileSync, existsSync, mkdirSync } from 'node:fs';
import { createServer } from 'node:net';

/** A free loopback port for the app server of the browser tests, so a running `npm start` doesn't collide. */
function freePort() {
  return new Promise((resolve, reject) => {
    const srv = createServer();
    srv.once('error', reject);
    srv.listen(0, '127.0.0.1', () => { const { port } = srv.address(); srv.close(() => resolve(port)); });
  });
}

ensureNodeModules();

// The static checks come first: they take seconds, and a core that imports Node or the DOM should fail before the
// minutes of tests. Each failure says which rule was broken and how to rerun just that check.
const checks = [
  { what: 'type check of the whole project', cmd: 'npm run typecheck', args: ['node_modules/typescript/bin/tsc', '--noEmit', '-p', 'tsconfig.json'] },
  { what: 'type check of src/core without DOM or Node types (tsconfig.core.json)', cmd: 'npm run typecheck:core',
    why: 'src/core runs in browsers, Web Workers and Node: document, window, process or Buffer belong in src/ui, src/render, src/node or src/cli',
    args: ['node_modules/typescript/bin/tsc', '--noEmit', '-p', 'tsconfig.core.json'] },
  { what: 'lint (biome.json)', cmd: 'npm run lint',
    why: 'src/core may not import three, Node built-ins, or src/ui, src/render, src/cli, src/node',
    args: ['node_modules/@biomejs/biome/bin/biome', 'lint', 'src'] },
];
for (const c of checks) {
  console.error(`berann: ${c.what} …`);
  const status = run(process.execPath, c.args.map((a, i) => (i === 0 ? join(root, a) : a)));
  if (status !== 0) {
    console.error(`\nberann: the ${c.what} failed (exit ${status}); the tests were not run.${c.why ? `\n  ${c.why}.` : ''}\n  Rerun it alone with: ${c.cmd}`);
    process.exit(1);
  }
}

ensureChromium();
ensureAppBuilt();
ensureCliBuilt();

const extra = process.argv.slice(2);
mkdirSync(join(root, 'test-results'), { recursive: true });
const unitJson = join(root, 'test-results', 'vitest.json');
const e2eJson = join(root, 'test-results', 'playwright.json');

const unit = run(process.execPath, [join(root, 'node_modules/vitest/vitest.mjs'), 'run', '--reporter=default', '--reporter=json', `--outputFile.json=${unitJson}`, ...extra]);
const e2e = run(process.execPath, [join(root, 'node_modules/@playwright/test/cli.js'), 'test', ...extra], {
  env: { ...process.env, PLAYWRIGHT_JSON_OUTPUT_NAME: e2eJson, BERANN_TEST_PORT: process.env.BERANN_TEST_PORT || String(await freePort()) },
});

let passed = 0, failed = 0, skipped = 0;
if (existsSync(unitJson)) {
  const u = JSON.parse(readFileSync(unitJson, 'utf8'));
  passed += u.numPassedTests; failed += u.numFailedTests; skipped += u.numPendingTests + (u.numTodoTests ?? 0);
}
if (existsSync(e2eJson)) {
  const s = JSON.parse(readFileSync(e2eJson, 'utf8')).stats ?? {};
  passed += s.expected ?? 0; failed += (s.unexpected ?? 0) + (s.flaky ?? 0); skipped += s.skipped ?? 0;
}
if (unit !== 0 && failed === 0) failed = 1; // a crash before any test ran still fails the run
if (e2e !== 0 && failed === 0) failed = 1;
console.log(`\n${passed} passed, ${failed} failed, ${skipped} skipped`);
process.exit(unit !== 0 || e2e !== 0 ? 1 : 0);
