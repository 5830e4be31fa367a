/**
 * What the CLI prints is made safe for a terminal. File names, a project's name and handle ids, and the CRS name in
 * a .prj come from files anyone can write; printed raw, an escape sequence in them could retitle the terminal, move
 * the cursor or fake a "wrote …" line. Every such text goes through `printable` (or `printableJson` for --json).
 */

/** C0 controls, DEL, C1 controls (8-bit CSI, OSC, …), the line and paragraph separators, and the bidi controls that
 *  can make a line read differently from its bytes. */
const UNSAFE = /[\u0000-\u001f\u007f-\u009f\u061c\u200e\u200f\u2028\u2029\u202a-\u202e\u2066-\u2069]/g;

const NAMED: Record<string, string> = { '\n': '\\n', '\r': '\\r', '\t': '\\t' };

function escape(ch: string): string {
  const named = NAMED[ch];
  if (named) return named;
  const code = ch.charCodeAt(0);
  return code < 0x100 ? `\\x${code.toString(16).padStart(2, '0')}` : `\\u${code.toString(16).padStart(4, '0')}`;
}

/** `s` with every control character written as a visible escape (`\x1b`, `\n`, `\u202e`): one line of plain text. */
export function printable(s: string): string {
  return s.replace(UNSAFE, escape);
}

/** JSON text (from JSON.stringify) with the characters it leaves raw but a terminal may act on (DEL, C1, bidi
 *  controls, U+2028/9) written as \u escapes; still the same JSON value. */
export function printableJson(json: string): string {
  return json.replace(UNSAFE, (ch) => `\\u${ch.charCodeAt(0).toString(16).padStart(4, '0')}`);
}
