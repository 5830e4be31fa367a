import { describe, expect, it } from 'vitest';
import { DemError } from '../../src/core/dem';
import { serveWorker, type ReplyTarget } from '../../src/ui/workers/reply';

/** A stand-in for a worker's global scope: records what the worker posts. */
function scope() {
  const posted: Array<{ message: unknown; transfer: Transferable[] }> = [];
  const target: ReplyTarget = { onmessage: null, postMessage: (message, transfer) => posted.push({ message, transfer }) };
  const send = async (data: unknown) => { await target.onmessage!({ data } as MessageEvent); };
  return { target, posted, send };
}

describe('serveWorker', () => {
  it('posts progress, then the result with its buffers transferred', async () => {
    const w = scope();
    serveWorker<{ n: number }, Uint8Array>({
      run: async ({ n }, progress) => { progress(0.5); progress(0.9, 'Writing the file'); return new Uint8Array(n); },
      transfer: (bytes) => [bytes.buffer as ArrayBuffer],
      failed: () => 'unused',
    }, w.target);
    await w.send({ n: 4 });
    expect(w.posted.map((p) => p.message)).toEqual([
      { type: 'progress', fraction: 0.5 },
      { type: 'progress', fraction: 0.9, label: 'Writing the file' },
      { type: 'done', result: new Uint8Array(4) },
    ]);
    expect(w.posted[2].transfer).toEqual([(w.posted[2].message as { result: Uint8Array }).result.buffer]);
  });

  it("passes a DemError's message on as the user's, and words any other failure with the job's sentence", async () => {
    const w = scope();
    serveWorker<{ name: string; user: boolean }, number>({
      run: ({ name, user }) => { throw user ? new DemError(`${name} has no georeference.`) : new RangeError('offset out of bounds'); },
      failed: ({ name }, reason) => `${name} could not be read: ${reason}`,
    }, w.target);
    await w.send({ name: 'a.tif', user: true });
    await w.send({ name: 'b.tif', user: false });
    expect(w.posted.map((p) => p.message)).toEqual([
      { type: 'error', message: 'a.tif has no georeference.', userError: true },
      { type: 'error', message: 'b.tif could not be read: offset out of bounds', userError: false },
    ]);
  });
});
