/**
 * Telling a web page from a DEM. A link to a download page, a login wall or a server's error page comes back as HTML;
 * without this check the user would read a decoder's complaint ("Invalid byte order value.") about it.
 */

/** Whether the bytes start like an HTML document (after a BOM, white space and comments). */
export function looksLikeHtml(b: Uint8Array): boolean {
  let s = '';
  for (let i = 0; i < Math.min(b.length, 1024); i++) s += String.fromCharCode(b[i]);
  s = s.replace(/^(\xef\xbb\xbf|\xfe\xff|\xff\xfe)/, '').replace(/^(\s|<!--[\s\S]*?-->|<\?xml[^>]*\?>)*/, '').toLowerCase();
  return /^<(!doctype\s+html|html|head|body|meta|title)[\s>/]/.test(s);
}
