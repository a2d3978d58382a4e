use pointillist::metrics::discrepancy::*;
use pointillist::points::PointsView;
use std::time::Instant;
fn main() {
    let n = 65536;
    let mut s = 12345u64;
    let data: Vec<f64> = (0..2 * n).map(|_| { s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407); (s >> 11) as f64 / (1u64 << 53) as f64 }).collect();
    let v = PointsView::unit_cube(&data, 2, "x").unwrap();
    for kind in [L2Kind::L2Star, L2Kind::Centered] {
        for _ in 0..3 {
            let t = Instant::now();
            let r = l2_discrepancy(v, kind, None, Method::Auto).unwrap();
            println!("{:?} {:?} {}", kind, t.elapsed(), r.value);
        }
    }
    let x: Vec<f64> = v.column(0);
    for _ in 0..5 {
    let t = Instant::now();
    let o = pointillist::metrics::discrepancy::sort_order_pub(&x);
    println!("sort {:?} {}", t.elapsed(), o.len());
    let mut y = x.clone();
    let t = Instant::now();
    y.sort_unstable_by(|a, b| a.total_cmp(b));
    println!("std sort {:?}", t.elapsed());
    }
}
#[allow(dead_code)]
fn more() {}
