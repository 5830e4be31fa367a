// `npm start`: installs what is missing, builds the app if needed and serves it on http://127.0.0.1:$PORT/.
// preview() reads vite.config.ts, whose preview.headers send the Content-Security-Policy (docs/hosting.md).
import { ensureNodeModules, ensureAppBuilt, root } from './ensure.mjs';
import { join } from 'node:path';
import { pathToFileURL } from 'node:url';

ensureNodeModules();
ensureAppBuilt();
const port = Number(process.env.PORT || 4173);
const { preview } = await import(pathToFileURL(join(root, 'node_modules/vite/dist/node/index.js')).href);
let server;
try {
  server = await preview({ root, preview: { host: '127.0.0.1', port, strictPort: true }, logLevel: 'warn' });
} catch (e) {
  console.error(`berann: cannot serve on port ${port}: ${e.message}. Start with another port, e.g. PORT=4174 npm start.`);
  process.exit(1);
}
console.log(`Berann is running at http://127.0.0.1:${port}/`);
server.httpServer.on('close', () => process.exit(0));
