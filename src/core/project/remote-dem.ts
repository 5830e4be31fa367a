/**
 * What a remote DEM's address tells before anything is fetched: the host that would be contacted, the file's name,
 * whether the host is on the reader's own network, and whether the address carries credentials (refused: a link's
 * author must not make the reader's browser log in anywhere). Pure, so the page, the tests and the CLI agree.
 */

/** A remote address as the page presents it in the consent dialog (docs/links.md, "Opening a link"). */
export interface RemoteDemAddress {
  url: string;
  /** Host name (and port when not the default), as the user would recognise it. */
  host: string;
  /** The file's name from the address's last path segment, decoded when it decodes. */
  fileName: string;
  /** A host on the reader's own computer or network: a link would make the browser probe it. */
  intranet: boolean;
}

/**
 * A URL path segment as readable text. A malformed `%` escape (`%E0%A4%A`, `%ZZ`) makes decodeURIComponent throw a
 * bare "URI malformed"; such a name is shown as written instead, since it still tells the user which file it is.
 */
export function decodedSegment(segment: string): string {
  try {
    return decodeURIComponent(segment);
  } catch {
    return segment;
  }
}

/** The file name an address ends in (its host when the path is empty), never throwing on bad escapes. */
export function fileNameOfUrl(u: URL): string {
  return decodedSegment(u.pathname.split('/').pop() || '') || u.hostname;
}

/** Whether a URL carries a user name or password (`https://user:pass@host/…`). */
export function hasCredentials(u: URL): boolean {
  return u.username !== '' || u.password !== '';
}

/**
 * Hosts that are the reader's own machine or private network: loopback (127/8, ::1, localhost), RFC 1918
 * (10/8, 172.16/12, 192.168/16), link-local (169.254/16, fe80::/10), unique-local IPv6 (fc00::/7), 0.0.0.0, and
 * mDNS / single-label names (`.local`, `.localhost`, `intranet`), which only a local resolver answers.
 */
export function isIntranetHost(hostname: string): boolean {
  const h = hostname.toLowerCase().replace(/^\[|\]$/g, '').replace(/\.$/, '');
  if (h === 'localhost' || h.endsWith('.localhost') || h.endsWith('.local') || h.endsWith('.internal') || h.endsWith('.lan')) return true;
  const v4 = /^(\d{1,3})\.(\d{1,3})\.(\d{1,3})\.(\d{1,3})$/.exec(h);
  if (v4) {
    const [a, b] = [Number(v4[1]), Number(v4[2])];
    return a === 127 || a === 10 || a === 0 || (a === 172 && b >= 16 && b <= 31) || (a === 192 && b === 168) || (a === 169 && b === 254);
  }
  if (h.includes(':')) {
    // The URL parser writes IPv6 in its canonical lower-case form; an IPv4-mapped address ends in the IPv4 hex.
    if (h === '::1' || h === '::') return true;
    if (/^f[cd][0-9a-f]{0,2}:/.test(h) || /^fe[89ab][0-9a-f]?:/.test(h)) return true;
    const mapped = /^::ffff:([0-9a-f]{1,4}):([0-9a-f]{1,4})$/.exec(h);
    if (mapped) {
      const n = (parseInt(mapped[1], 16) << 16) | parseInt(mapped[2], 16);
      return isIntranetHost([(n >>> 24) & 255, (n >>> 16) & 255, (n >>> 8) & 255, n & 255].join('.'));
    }
    return false;
  }
  // A single label ("nas", "intranet") resolves only on a local network.
  return !h.includes('.');
}

/**
 * Reads a remote DEM address. Throws `refuse(sentence)` for an address that is not https or that carries
 * credentials; the caller chooses the error type (LinkError for a link, DemError for a typed address).
 */
export function remoteDemAddress(url: string, refuse: (sentence: string) => Error): RemoteDemAddress {
  let u: URL;
  try {
    u = new URL(url);
  } catch {
    throw refuse(`"${url}" is not a web address.`);
  }
  if (u.protocol !== 'https:') throw refuse(`The DEM address ${u.protocol}//${u.host}/… is not an https:// address; Berann fetches remote DEMs only over https.`);
  if (hasCredentials(u)) {
    throw refuse(`The DEM address on ${u.host} contains a user name or password; Berann does not send credentials written in an address. Ask for an address without them.`);
  }
  return { url: u.href, host: u.host, fileName: fileNameOfUrl(u), intranet: isIntranetHost(u.hostname) };
}
