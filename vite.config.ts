import { defineConfig, type Plugin } from 'vitest/config';

/**
 * The Content-Security-Policy of the app (docs/hosting.md). Each source is there for something the app does:
 * 'wasm-unsafe-eval' compiles the deformation kernel and geotiff.js's LERC/Zstandard decoders, data:/blob: images
 * are the saved projects' thumbnails, https: connections read Cloud-Optimized GeoTIFFs from the web. No
 * 'unsafe-inline' and no 'unsafe-eval' anywhere: the app writes no inline script or style (styles are set through
 * element.style, which CSP allows), and zod runs jitless (src/core/project/zod-config.ts).
 */
export const CSP_DIRECTIVES: Record<string, string> = {
  'default-src': "'self'",
  'script-src': "'self' 'wasm-unsafe-eval'",
  'style-src': "'self'",
  'img-src': "'self' data: blob:",
  'connect-src': "'self' https:",
  'worker-src': "'self'",
  'object-src': "'none'",
  'base-uri': "'none'",
  'form-action': "'none'",
  'frame-ancestors': "'none'",
};

const policy = (d: Record<string, string>) => Object.entries(d).map(([k, v]) => `${k} ${v}`).join('; ');

export const CONTENT_SECURITY_POLICY = policy(CSP_DIRECTIVES);

/** What `npm start` and `vite preview` send with every response, and the build writes to dist/app/_headers. */
export const SECURITY_HEADERS: Record<string, string> = {
  'Content-Security-Policy': CONTENT_SECURITY_POLICY,
  'X-Content-Type-Options': 'nosniff',
  'Referrer-Policy': 'no-referrer',
};

// The dev server injects CSS as <style> elements and talks to its HMR client over a WebSocket; only there.
const DEV_HEADERS: Record<string, string> = {
  ...SECURITY_HEADERS,
  'Content-Security-Policy': policy({ ...CSP_DIRECTIVES, 'style-src': "'self' 'unsafe-inline'", 'connect-src': "'self' https: ws:" }),
};

/**
 * For hosts that cannot send headers: the built index.html carries the policy in a <meta> tag too (a browser
 * enforces both; they are the same), less frame-ancestors, which a <meta> policy cannot set. dist/app/_headers
 * gives the full headers to hosts that read such a file (Netlify, Cloudflare Pages).
 */
function securityHeadersInBuild(): Plugin {
  const { 'frame-ancestors': _, ...metaDirectives } = CSP_DIRECTIVES;
  return {
    name: 'berann-security-headers',
    apply: 'build',
    transformIndexHtml: () => [
      { tag: 'meta', attrs: { 'http-equiv': 'Content-Security-Policy', content: policy(metaDirectives) }, injectTo: 'head-prepend' },
    ],
    generateBundle() {
      const lines = Object.entries(SECURITY_HEADERS).map(([k, v]) => `  ${k}: ${v}`);
      this.emitFile({ type: 'asset', fileName: '_headers', source: `/*\n${lines.join('\n')}\n` });
    },
  };
}

// One config for the app build (Vite) and the core tests (Vitest, in Node).
export default defineConfig({
  root: '.',
  publicDir: 'public',
  base: './',
  plugins: [securityHeadersInBuild()],
  build: {
    outDir: 'dist/app',
    emptyOutDir: true,
    chunkSizeWarningLimit: 2000,
  },
  server: { headers: DEV_HEADERS },
  preview: { headers: SECURITY_HEADERS },
  // GLSL sources are imported as text (`?raw`), so the shaders stay in shaders/.
  assetsInclude: ['**/*.glsl'],
  worker: { format: 'es' },
  test: {
    include: ['tests/unit/**/*.test.ts'],
    environment: 'node',
    testTimeout: 60_000,
    hookTimeout: 60_000,
    // Forks, not threads: geotiff.js's web-worker dependency mistakes a worker thread without workerData for a web worker.
    pool: 'forks',
  },
});
