// Raster passes that run once per export over every cell, in the kernel's module so that they are fast on their
// first call: a JavaScript loop that runs once is mostly run before V8 has optimised it (a 1 M-cell export spent
// 60–75 ms in each of these two, against ~15 ms once optimised). The JS wrappers (src/core/raster-passes.ts) copy
// the data in and out by chunks of rows and fall back on the JavaScript versions where there is no kernel; both give
// the same bytes and the same flags (tests/unit/raster-passes.test.ts).

// ---- TIFF floating-point predictor (predictor 3) ------------------------------------------------------------------
// Each row of `width` little-endian float32 values at SRC becomes, at DST, its bytes by plane (most significant byte
// of every value first, then the next, …), each byte then minus the byte before it in the row (the row's first byte
// stays), as src/core/export/tiff-tags.ts predictFloatRows does.
export function predictFloat(SRC: usize, DST: usize, width: i32, rows: i32): void {
  const w = <usize>width, rowBytes = w << 2;
  for (let r: usize = 0; r < <usize>rows; r++) {
    const s = SRC + r * rowBytes, d = DST + r * rowBytes;
    let i: usize = 0;
    for (; i + 16 <= w; i += 16) {
      // Four vectors of four values, each with its bytes grouped by plane (lane k: plane k of its four values)…
      const a = i8x16.shuffle(v128.load(s + (i << 2)), v128.splat<i32>(0), 3, 7, 11, 15, 2, 6, 10, 14, 1, 5, 9, 13, 0, 4, 8, 12);
      const b = i8x16.shuffle(v128.load(s + (i << 2) + 16), v128.splat<i32>(0), 3, 7, 11, 15, 2, 6, 10, 14, 1, 5, 9, 13, 0, 4, 8, 12);
      const c = i8x16.shuffle(v128.load(s + (i << 2) + 32), v128.splat<i32>(0), 3, 7, 11, 15, 2, 6, 10, 14, 1, 5, 9, 13, 0, 4, 8, 12);
      const e = i8x16.shuffle(v128.load(s + (i << 2) + 48), v128.splat<i32>(0), 3, 7, 11, 15, 2, 6, 10, 14, 1, 5, 9, 13, 0, 4, 8, 12);
      // …then a 4 × 4 transpose of their 32-bit lanes: vector k holds plane k of all sixteen values.
      const t0 = i8x16.shuffle(a, b, 0, 1, 2, 3, 16, 17, 18, 19, 4, 5, 6, 7, 20, 21, 22, 23);
      const t1 = i8x16.shuffle(c, e, 0, 1, 2, 3, 16, 17, 18, 19, 4, 5, 6, 7, 20, 21, 22, 23);
      const t2 = i8x16.shuffle(a, b, 8, 9, 10, 11, 24, 25, 26, 27, 12, 13, 14, 15, 28, 29, 30, 31);
      const t3 = i8x16.shuffle(c, e, 8, 9, 10, 11, 24, 25, 26, 27, 12, 13, 14, 15, 28, 29, 30, 31);
      v128.store(d + i, i8x16.shuffle(t0, t1, 0, 1, 2, 3, 4, 5, 6, 7, 16, 17, 18, 19, 20, 21, 22, 23));
      v128.store(d + w + i, i8x16.shuffle(t0, t1, 8, 9, 10, 11, 12, 13, 14, 15, 24, 25, 26, 27, 28, 29, 30, 31));
      v128.store(d + 2 * w + i, i8x16.shuffle(t2, t3, 0, 1, 2, 3, 4, 5, 6, 7, 16, 17, 18, 19, 20, 21, 22, 23));
      v128.store(d + 3 * w + i, i8x16.shuffle(t2, t3, 8, 9, 10, 11, 12, 13, 14, 15, 24, 25, 26, 27, 28, 29, 30, 31));
    }
    for (; i < w; i++) {
      const p = s + (i << 2);
      store<u8>(d + i, load<u8>(p + 3));
      store<u8>(d + w + i, load<u8>(p + 2));
      store<u8>(d + 2 * w + i, load<u8>(p + 1));
      store<u8>(d + 3 * w + i, load<u8>(p));
    }
    // Differences from the end backwards, so that each byte's predecessor is still the plain byte.
    let k: usize = rowBytes - 1;
    while (k >= 16) {
      v128.store(d + k - 15, i8x16.sub(v128.load(d + k - 15), v128.load(d + k - 16)));
      k -= 16;
    }
    while (k > 0) {
      store<u8>(d + k, <u8>(load<u8>(d + k) - load<u8>(d + k - 1)));
      k--;
    }
  }
}

// ---- fold-over ------------------------------------------------------------------------------------------------------
// src/core/foldover.ts detectFoldOver on `rows` rows of cells: vertex rows 0…rows of W vertices at Z (elevations),
// DX, DY (float32), one flag byte per cell ((W − 1) per row) at FLAGS, 1 where either triangle of the cell is not
// positive, else 0; cells with a NaN corner are skipped (flag 0) and not counted as valid. Returns the folded cells;
// the valid ones are then foldValid(). The arithmetic is foldover.ts's, in float64, in the same order: the same flags.
let VALID: i32 = 0;
export function foldValid(): i32 { return VALID; }

export function foldCells(Z: usize, DX: usize, DY: usize, FLAGS: usize, W: i32, rows: i32,
  a1: f64, a2: f64, a4: f64, a5: f64, orientation: f64): i32 {
  let folded = 0, valid = 0;
  const cw = <usize>(W - 1), rowBytes = <usize>W << 2;
  for (let r: usize = 0; r < <usize>rows; r++) {
    const o0 = r * rowBytes, o1 = o0 + rowBytes, f = FLAGS + r * cw;
    for (let c: usize = 0; c < cw; c++) {
      const i00 = o0 + (c << 2), i10 = i00 + 4, i01 = o1 + (c << 2), i11 = i01 + 4;
      const x00 = <f64>load<f32>(DX + i00), x10 = <f64>load<f32>(DX + i10), x01 = <f64>load<f32>(DX + i01), x11 = <f64>load<f32>(DX + i11);
      const y00 = <f64>load<f32>(DY + i00), y10 = <f64>load<f32>(DY + i10), y01 = <f64>load<f32>(DY + i01), y11 = <f64>load<f32>(DY + i11);
      const s = <f64>load<f32>(Z + i00) + <f64>load<f32>(Z + i10) + <f64>load<f32>(Z + i01) + <f64>load<f32>(Z + i11)
        + x00 + x10 + x01 + x11 + y00 + y10 + y01 + y11;
      if (s != s) { store<u8>(f + c, 0); continue; }
      valid++;
      const ux = a2 + x01 - x00, uy = a5 + y01 - y00;
      const vx = a1 + x10 - x00, vy = a4 + y10 - y00;
      const px = a1 + x11 - x01, py = a4 + y11 - y01;
      const qx = a1 - a2 + x10 - x01, qy = a4 - a5 + y10 - y01;
      const t1 = (ux * vy - uy * vx) * orientation, t2 = (px * qy - py * qx) * orientation;
      const bad = t1 <= 0 || t2 <= 0;
      store<u8>(f + c, <u8>bad);
      folded += <i32>bad;
    }
  }
  VALID = valid;
  return folded;
}
