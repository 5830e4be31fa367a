/** geotiff.js loads the web-worker package, which, imported inside a worker thread without workerData (as Vitest's
 *  'threads' pool runs test files), takes itself for a web worker and throws. An empty workerData makes it behave as
 *  on the main thread. Import this module before anything that imports geotiff. */
import threads from 'node:worker_threads';

const t = threads as { isMainThread: boolean; workerData: unknown };
if (!t.isMainThread && (t.workerData === undefined || t.workerData === null)) t.workerData = {};
