/**
 * Numbers in messages exactly as `n.toLocaleString('en-US', { maximumFractionDigits })` writes them — thousands
 * grouped with commas, at most that many decimals, the shortest decimal that reads back as `n` rounded half away from
 * zero — without ICU: its first use costs ~17 ms, and the project and bending schemas format their bounds as they are
 * built, at every start of the CLI (issue #11). tests/unit/format-number.test.ts compares the two.
 */
export function formatNumber(n: number, maxFractionDigits = 0): string {
  if (!Number.isFinite(n)) return n.toLocaleString('en-US', { maximumFractionDigits: maxFractionDigits });
  // toExponential() gives the shortest digits that read back as n, which is what ICU rounds.
  const [mantissa, exponent] = Math.abs(n).toExponential().split('e');
  let digits = mantissa.replace('.', ''), point = Number(exponent) + 1;
  if (point <= 0) { digits = '0'.repeat(1 - point) + digits; point = 1; }
  if (digits.length < point) digits += '0'.repeat(point - digits.length);
  const keep = point + maxFractionDigits;
  if (digits.length > keep) {
    const up = digits.charCodeAt(keep) >= 53; // the first digit dropped is 5 or more
    digits = digits.slice(0, keep);
    if (up) {
      let i = keep - 1;
      while (i >= 0 && digits[i] === '9') i--;
      digits = i < 0 ? `1${'0'.repeat(keep)}` : digits.slice(0, i) + String.fromCharCode(digits.charCodeAt(i) + 1) + '0'.repeat(keep - i - 1);
      if (i < 0) point++;
    }
  }
  const whole = digits.slice(0, point).replace(/^0+(?=\d)/, '');
  const fraction = digits.slice(point).replace(/0+$/, '');
  const grouped = whole.replace(/\B(?=(\d{3})+$)/g, ',');
  return `${n < 0 || Object.is(n, -0) ? '-' : ''}${grouped}${fraction ? `.${fraction}` : ''}`;
}
