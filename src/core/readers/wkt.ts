/**
 * Just enough of WKT (1 in its OGC and ESRI flavours, and 2) to tell from a .prj whether the CRS is geographic,
 * the unit of its projected coordinates and its EPSG code where it names one.
 */
import type { LinearUnit } from '../dem';

interface WktNode {
  keyword: string;
  args: (string | number | WktNode)[];
}

export interface WktCrs {
  geographic: boolean;
  unit: LinearUnit;
  epsg: number | null;
  /** Set when the unit could not be classified: its name and metres per unit. */
  unknownUnit?: { name: string; factor: number };
}

const MAX_WKT = 100_000;
const MAX_DEPTH = 64;

/** Parses WKT into a tree; null if it is not WKT. Linear time, bounded depth: safe on any text. */
export function parseWkt(text: string): WktNode | null {
  if (text.length > MAX_WKT) return null;
  let i = 0;
  const s = text;
  const ws = () => {
    while (i < s.length && /\s/.test(s[i])) i++;
  };
  const ident = (): string => {
    const start = i;
    while (i < s.length && /[A-Za-z0-9_.+\-]/.test(s[i])) i++;
    return s.slice(start, i);
  };
  const node = (depth: number): WktNode | null => {
    if (depth > MAX_DEPTH) return null;
    ws();
    const keyword = ident();
    if (!/^[A-Za-z]/.test(keyword)) return null;
    ws();
    const open = s[i];
    if (open !== '[' && open !== '(') return { keyword: keyword.toUpperCase(), args: [] };
    const close = open === '[' ? ']' : ')';
    i++;
    const args: WktNode['args'] = [];
    for (;;) {
      ws();
      if (i >= s.length) return null;
      const ch = s[i];
      if (ch === close || ch === ']' || ch === ')') {
        i++;
        break;
      }
      if (ch === ',') {
        i++;
        continue;
      }
      if (ch === '"') {
        let str = '';
        i++;
        for (;;) {
          if (i >= s.length) return null;
          if (s[i] === '"') {
            if (s[i + 1] === '"') {
              str += '"';
              i += 2;
              continue;
            }
            i++;
            break;
          }
          str += s[i++];
        }
        args.push(str);
      } else if (/[-+.0-9]/.test(ch)) {
        const t = ident();
        const v = Number(t);
        if (t === '' || Number.isNaN(v)) return null;
        args.push(v);
      } else if (/[A-Za-z]/.test(ch)) {
        const save = i;
        const word = ident();
        ws();
        if (s[i] === '[' || s[i] === '(') {
          i = save;
          const child = node(depth + 1);
          if (!child) return null;
          args.push(child);
        } else {
          args.push(word);
        }
      } else {
        return null;
      }
    }
    return { keyword: keyword.toUpperCase(), args: args };
  };
  const root = node(0);
  if (!root) return null;
  ws();
  return root;
}

const GEOGRAPHIC = new Set(['GEOGCS', 'GEOGCRS', 'GEODCRS', 'GEOGRAPHICCRS', 'GEODETICCRS']);
const PROJECTED = new Set(['PROJCS', 'PROJCRS', 'PROJECTEDCRS']);
const COMPOUND = new Set(['COMPD_CS', 'COMPOUNDCRS']);
/** Subtrees whose units are not those of the CRS coordinates. */
const NOT_COORDINATE_UNITS = new Set(['GEOGCS', 'BASEGEOGCRS', 'BASEGEODCRS', 'DATUM', 'CONVERSION', 'PARAMETER', 'PROJECTION', 'METHOD']);

function children(n: WktNode): WktNode[] {
  return n.args.filter((a): a is WktNode => typeof a === 'object');
}

function authorityCode(n: WktNode): number | null {
  for (const c of children(n)) {
    if ((c.keyword === 'AUTHORITY' || c.keyword === 'ID') && String(c.args[0]).toUpperCase() === 'EPSG') {
      const code = Number(c.args[1]);
      if (Number.isInteger(code) && code > 0) return code;
    }
  }
  return null;
}

function findUnit(n: WktNode): { name: string; factor: number } | null {
  let found: { name: string; factor: number } | null = null;
  for (const c of children(n)) {
    if (NOT_COORDINATE_UNITS.has(c.keyword)) continue;
    if ((c.keyword === 'UNIT' || c.keyword === 'LENGTHUNIT') && typeof c.args[1] === 'number') {
      found = { name: String(c.args[0]), factor: c.args[1] };
    } else {
      const inner = findUnit(c);
      if (inner && !found) found = inner;
    }
  }
  return found;
}

export function classifyUnit(name: string, factor: number): Exclude<LinearUnit, 'degree'> | null {
  if (Math.abs(factor - 1) < 1e-9) return 'metre';
  if (Math.abs(factor - 1200 / 3937) < 1e-10) return 'us-survey-foot';
  if (Math.abs(factor - 0.3048) < 1e-9) return 'foot';
  const n = name.toLowerCase();
  if (/^(metre|meter|m)$/.test(n)) return 'metre';
  if (/us|survey/.test(n) && /f(oo|ee)t/.test(n)) return 'us-survey-foot';
  if (/^(foot|feet|ft|international foot|foot_international)$/.test(n)) return 'foot';
  return null;
}

/** What Berann needs from a .prj; null if the text is not a CRS WKT it understands. */
export function crsFromWkt(text: string): WktCrs | null {
  let root = parseWkt(text.trim());
  if (!root) return null;
  if (COMPOUND.has(root.keyword)) {
    const horizontal = children(root).find((c) => GEOGRAPHIC.has(c.keyword) || PROJECTED.has(c.keyword));
    if (!horizontal) return null;
    root = horizontal;
  }
  const name = String(root.args[0] ?? '');
  if (GEOGRAPHIC.has(root.keyword)) {
    let epsg = authorityCode(root);
    if (epsg === null && isWgs84(root)) epsg = 4326;
    return { geographic: true, unit: 'degree', epsg };
  }
  if (!PROJECTED.has(root.keyword)) return null;
  let epsg = authorityCode(root);
  if (epsg === null) {
    const utm = /WGS[_ ]?(?:19)?84[_ /]+UTM[_ ]zone[_ ]?(\d{1,2})([NS])/i.exec(name);
    if (utm && Number(utm[1]) >= 1 && Number(utm[1]) <= 60) epsg = (utm[2].toUpperCase() === 'N' ? 32600 : 32700) + Number(utm[1]);
  }
  const u = findUnit(root);
  if (!u) return { geographic: false, unit: 'unknown', epsg };
  const unit = classifyUnit(u.name, u.factor);
  return unit ? { geographic: false, unit, epsg } : { geographic: false, unit: 'unknown', epsg, unknownUnit: u };
}

function isWgs84(root: WktNode): boolean {
  const datum = children(root).find((c) => c.keyword === 'DATUM');
  const label = `${datum ? String(datum.args[0]) : ''} ${String(root.args[0] ?? '')}`;
  return /WGS[_ ]?(19)?84/i.test(label);
}
