import { describe, it, expect } from 'vitest';
import { createProgress, etaText } from '../../src/cli/progress';

/** A stderr that records what is written, and a clock the test moves. */
function fake(isTTY: boolean) {
  let text = '';
  let t = 0;
  const stream = { isTTY, write: (s: string) => { text += s; return true; } } as unknown as NodeJS.WriteStream;
  return { stream, clock: () => t, advance: (ms: number) => { t += ms; }, text: () => text };
}

describe('progress: the time left of a long stage', () => {
  it('says nothing for the first 3 s, then extrapolates the pace so far (terminal)', () => {
    const f = fake(true);
    const p = createProgress(false, f.stream, f.clock);
    p.stage('deforming and writing 288,000,000 points…');
    f.advance(1000);
    p.fraction(0.1);
    expect(f.text()).toMatch(/… 10%$/);
    f.advance(3000); // 4 s for 20 %: 16 s to go
    p.fraction(0.2);
    expect(f.text()).toMatch(/… 20% \(about 16 s left\)$/);
    f.advance(116_000); // 120 s for 50 %: 2 min to go
    p.fraction(0.5);
    expect(f.text()).toMatch(/… 50% \(about 2 min 00 s left\)$/);
    p.fraction(1);
    expect(f.text()).toMatch(/… 100%$/);
  });

  it('a new stage starts its own clock; a log gets the time left at its quarter marks', () => {
    const f = fake(false);
    const p = createProgress(false, f.stream, f.clock);
    p.stage('reading big.tif…');
    f.advance(10_000);
    p.fraction(0.25);
    p.stage('writing big.tif…');
    p.fraction(0.25);
    f.advance(20_000);
    p.fraction(0.5);
    p.done();
    expect(f.text()).toBe('reading big.tif… 25% (about 30 s left)\nwriting big.tif… 25% 50% (about 20 s left)\n');
  });

  it('formats seconds, minutes and hours', () => {
    expect(etaText(400)).toBe('about 1 s left');
    expect(etaText(59_000)).toBe('about 59 s left');
    expect(etaText(200_000)).toBe('about 3 min 20 s left');
    expect(etaText(3_900_000)).toBe('about 1 h 05 min left');
  });
});
