//! Nearest neighbours on the 4–8D grid against a brute-force scan (bit-identical).

use pointillist::metrics::neighbors::nearest_neighbors;
use pointillist::points::PointsView;
use pointillist::seed::{next_f64, Seed, Stream};

fn brute(data: &[f64], d: usize, toroidal: bool) -> Vec<f64> {
    let n = data.len() / d;
    (0..n)
        .map(|i| {
            let p = &data[i * d..(i + 1) * d];
            let mut best = f64::INFINITY;
            for j in (0..n).filter(|&j| j != i) {
                let q = &data[j * d..(j + 1) * d];
                let s: f64 = p
                    .iter()
                    .zip(q)
                    .map(|(&a, &b)| {
                        let t = (a - b).abs();
                        if toroidal { t.min(1.0 - t) } else { t }.powi(2)
                    })
                    .sum();
                best = best.min(s);
            }
            best.sqrt()
        })
        .collect()
}

#[test]
fn grid_matches_brute_force_in_4_to_8_dims() {
    for d in 4..=8usize {
        for (n, clustered) in [(700usize, false), (500, true), (3000, false)] {
            let mut rng = Seed(d as u64).rng(Stream::Block, 0);
            let mut data: Vec<f64> = (0..n * d)
                .map(|_| {
                    let x = next_f64(&mut rng);
                    if clustered {
                        0.3 + 0.05 * x
                    } else {
                        x
                    }
                })
                .collect();
            // Duplicates and coordinates on cell boundaries.
            let copy = data[..20 * d].to_vec();
            data.extend_from_slice(&copy);
            data[0] = 0.5;
            data[d] = 1.0;
            data[2 * d + 1] = 0.0;
            for toroidal in [false, true] {
                let v = PointsView::unit_cube(&data, d, "t").unwrap();
                let got = nearest_neighbors(v, toroidal).unwrap().distances;
                let want = brute(&data, d, toroidal);
                assert_eq!(got.len(), want.len());
                for (i, (a, b)) in got.iter().zip(&want).enumerate() {
                    assert_eq!(
                        a.to_bits(),
                        b.to_bits(),
                        "d={d} toroidal={toroidal} i={i}: {a} vs {b}"
                    );
                }
            }
        }
    }
}
