/**
 * The downloads' logic without the page: runExport (src/ui/downloads/run-export.ts) with a stand-in worker — the
 * file handed over, the progress line, Cancel, a failure in the user's words, one download at a time — and the
 * import's refusals (src/ui/downloads/import-project.ts).
 */
import { describe, expect, it, vi } from 'vitest';
import { DownloadSlot, runExport, type ExportDeps } from '../../src/ui/downloads/run-export';
import { importProjectFiles } from '../../src/ui/downloads/import-project';
import type { DownloadRequest } from '../../src/ui/downloads/protocol';

/** A worker that answers as export-worker.ts does, when the test says so. */
class FakeWorker {
  onmessage: ((ev: MessageEvent) => void) | null = null;
  onerror: ((ev: ErrorEvent) => void) | null = null;
  posted: unknown[] = [];
  transferred: Transferable[][] = [];
  terminated = false;
  postMessage(m: unknown, transfer: Transferable[]) { this.posted.push(m); this.transferred.push(transfer); }
  terminate() { this.terminated = true; }
  reply(data: unknown) { this.onmessage?.({ data } as MessageEvent); }
}

function setUp(over: Partial<ExportDeps> = {}) {
  const worker = new FakeWorker();
  const log: string[] = [];
  const delivered: Array<{ bytes: Uint8Array; name: string; type: string }> = [];
  const onChange = vi.fn();
  const bytes = new ArrayBuffer(8);
  const request = { format: 'dem', source: { bytes, name: 'fuji.tif' } } as unknown as DownloadRequest;
  const deps: ExportDeps = {
    slot: new DownloadSlot(onChange),
    prepare: vi.fn(async () => ({ request, fileName: 'fuji-deformed.tif' })),
    startWorker: () => worker as unknown as Worker,
    progress: {
      start: (l, c = true) => log.push(`start ${l}${c ? '' : ' (no cancel)'}`),
      update: (f, l) => log.push(`update ${f}${l ? ` ${l}` : ''}`),
      cancellable: (on) => log.push(`cancellable ${on}`),
      end: () => log.push('end'),
    },
    deliver: (b, name, type) => delivered.push({ bytes: b, name, type }),
    status: (t) => log.push(`status ${t}`),
    alert: (t) => log.push(`alert ${t}`),
    ...over,
  };
  return { worker, log, delivered, deps, onChange, bytes };
}
const tick = () => new Promise((r) => setTimeout(r, 0));

describe('runExport', () => {
  it('runs the request in the worker, shows its progress, and hands over the file it answers', async () => {
    const { worker, log, delivered, deps, bytes } = setUp();
    const done = runExport('dem', deps);
    await tick();
    expect(worker.posted).toHaveLength(1);
    expect(worker.transferred[0]).toEqual([bytes]); // the DEM file's bytes are moved, not copied
    expect(deps.slot.busy).toBe(true);
    worker.reply({ type: 'progress', fraction: 0.5, label: 'Deforming' });
    worker.reply({ type: 'progress', fraction: 0.75 });
    const file = new Uint8Array(2_500_000);
    worker.reply({ type: 'done', result: file });
    expect(await done).toBe(file);
    expect(delivered).toHaveLength(1);
    expect(delivered[0].bytes).toBe(file);
    expect(delivered[0]).toMatchObject({ name: 'fuji-deformed.tif', type: 'image/tiff' });
    expect(log.slice(0, 3)).toEqual(['start Exporting fuji-deformed.tif', 'update 0.5 Exporting fuji-deformed.tif: deforming', 'update 0.75']);
    expect(log).toContain('status Exported fuji-deformed.tif (2.5 MB).');
    expect(log.at(-1)).toBe('end');
    expect(worker.terminated).toBe(true);
    expect(deps.slot.busy).toBe(false);
  });

  it('Cancel terminates the worker, resolves null and says so; nothing is handed over', async () => {
    const { worker, log, delivered, deps } = setUp();
    const done = runExport('glb', deps);
    await tick();
    deps.slot.cancel();
    expect(await done).toBeNull();
    expect(worker.terminated).toBe(true);
    expect(delivered).toEqual([]);
    expect(log).toContain('status Cancelled the glTF export.');
    expect(deps.slot.busy).toBe(false);
  });

  it('a failure is said in the warning line, naming the export, and frees the slot', async () => {
    const { worker, log, deps } = setUp();
    const done = runExport('displacement', deps);
    await tick();
    worker.reply({ type: 'error', message: 'The project has no handles.', userError: true });
    expect(await done).toBeNull();
    expect(log).toContain('alert The displacement GeoTIFF export failed: The project has no handles.');
    expect(deps.slot.busy).toBe(false);
  });

  it('one download at a time: a second export while one runs does nothing; the buttons hear both changes', async () => {
    const { worker, deps, onChange } = setUp();
    const first = runExport('dem', deps);
    await tick();
    expect(await runExport('glb', deps)).toBeNull();
    expect(deps.prepare).toHaveBeenCalledTimes(1);
    worker.reply({ type: 'done', result: new Uint8Array(1) });
    await first;
    expect(onChange).toHaveBeenCalledTimes(2);
  });

  it('with nothing to export (no DEM, no project) starts no worker and shows no progress', async () => {
    const startWorker = vi.fn();
    const { log, deps } = setUp({ prepare: async () => null, startWorker });
    expect(await runExport('dem', deps)).toBeNull();
    expect(startWorker).not.toHaveBeenCalled();
    expect(log).toEqual([]);
    expect(deps.slot.busy).toBe(false);
  });
});

describe('importProjectFiles', () => {
  const projects = () => {
    const alerts: string[] = [];
    return {
      alerts,
      deps: {
        projects: {
          alert: (t: string) => alerts.push(t),
          openProject: vi.fn(async () => undefined),
          storage: { getDem: vi.fn(async () => undefined), putDem: vi.fn(async () => undefined) },
        } as never,
      },
    };
  };

  it('asks for a project file when none was chosen', async () => {
    const { alerts, deps } = projects();
    await importProjectFiles([new File(['x'], 'fuji.tif')], deps);
    expect(alerts).toEqual(['Choose a project file (.json), with its DEM file if the project is on a local DEM.']);
  });

  it('refuses a file that is not a project, naming it, and opens nothing', async () => {
    const { alerts, deps } = projects();
    await importProjectFiles([new File(['{"format": "not berann"}'], 'notes.json')], deps);
    expect(alerts).toHaveLength(1);
    expect(alerts[0]).toContain('notes.json');
    expect((deps.projects as unknown as { openProject: ReturnType<typeof vi.fn> }).openProject).not.toHaveBeenCalled();
  });
});
