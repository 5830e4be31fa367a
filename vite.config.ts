import { defineConfig } from 'vitest/config';

// One config for the app build (Vite) and the core tests (Vitest, in Node).
export default defineConfig({
  root: '.',
  publicDir: 'public',
  base: './',
  build: {
    outDir: 'dist/app',
    emptyOutDir: true,
    chunkSizeWarningLimit: 2000,
  },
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
