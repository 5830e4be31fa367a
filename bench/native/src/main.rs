//! Reads the benchmark's case from the file named by the first argument:
//!   line 1: x0 dx y0 dy width height   (grid point (c, r) is at (x0 + c dx, y0 + r dy))
//!   line 2: runs
//!   then one handle per line: px py qx qy
//! and deforms every grid point with `moving_least_squares::deform_rigid`, on one thread, `runs` times. Prints one
//! JSON line: each run's milliseconds and the mean displacement (so the work cannot be optimised away).
use std::time::Instant;

fn main() {
    let path = std::env::args().nth(1).expect("usage: berann-native-baseline <case file>");
    let text = std::fs::read_to_string(&path).expect("cannot read the case file");
    let mut lines = text.lines();
    let g: Vec<f64> = lines.next().unwrap().split_whitespace().map(|s| s.parse().unwrap()).collect();
    let runs: usize = lines.next().unwrap().trim().parse().unwrap();
    let (mut p, mut q) = (Vec::new(), Vec::new());
    for l in lines.filter(|l| !l.trim().is_empty()) {
        let v: Vec<f32> = l.split_whitespace().map(|s| s.parse().unwrap()).collect();
        p.push((v[0], v[1]));
        q.push((v[2], v[3]));
    }
    let (w, h) = (g[4] as usize, g[5] as usize);
    let mut ms = Vec::with_capacity(runs);
    let mut mean = 0.0f64;
    for _ in 0..runs {
        let t0 = Instant::now();
        let mut sum = 0.0f64;
        for r in 0..h {
            let y = (g[2] + r as f64 * g[3]) as f32;
            for c in 0..w {
                let x = (g[0] + c as f64 * g[1]) as f32;
                let (u, v) = moving_least_squares::deform_rigid(&p, &q, (x, y));
                sum += ((u - x) as f64).hypot((v - y) as f64);
            }
        }
        ms.push(t0.elapsed().as_secs_f64() * 1000.0);
        mean = sum / (w * h) as f64;
    }
    let list: Vec<String> = ms.iter().map(|m| format!("{m:.1}")).collect();
    println!("{{\"ms\":[{}],\"meanDisplacement\":{mean}}}", list.join(","));
}
