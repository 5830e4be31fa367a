// The signal handlers of src/cli/interrupt.ts are on from before a temporary file is created until the last one is
// released: a signal between creating the file and registering it must not end the process with the file left behind.
import { describe, expect, it } from 'vitest';
import { guardTemporary, holdSignals, releaseTemporary, STOP_SIGNALS } from '../../src/cli/interrupt';

const counts = () => STOP_SIGNALS.map((s) => process.listenerCount(s));

describe('signal handlers around a temporary file', () => {
  it('a hold installs them before any file is registered, and they stay until both the hold and the file are gone', () => {
    const before = counts();
    const release = holdSignals();
    expect(counts()).toEqual(before.map((n) => n + 1));
    guardTemporary('/nonexistent/berann-hold-test.tmp');
    release();
    release(); // a second call does nothing
    expect(counts()).toEqual(before.map((n) => n + 1));
    releaseTemporary('/nonexistent/berann-hold-test.tmp');
    expect(counts()).toEqual(before);
  });

  it('two holds and a file: one handler each, removed with the last', () => {
    const before = counts();
    const a = holdSignals(), b = holdSignals();
    guardTemporary('/nonexistent/berann-hold-test-2.tmp');
    expect(counts()).toEqual(before.map((n) => n + 1));
    a(); releaseTemporary('/nonexistent/berann-hold-test-2.tmp');
    expect(counts()).toEqual(before.map((n) => n + 1));
    b();
    expect(counts()).toEqual(before);
  });
});
