//! The divide-and-conquer L2 discrepancies against the direct O(n²d) sum.

use pointillist::metrics::discrepancy::*;
use pointillist::points::PointsView;
use pointillist::seed::{next_f64, Seed, Stream};
use pointillist::sequence::select;

fn random(n: usize, d: usize, seed: u64, bits: Option<u32>) -> Vec<f64> {
    let mut rng = Seed(seed).rng(Stream::Block, 0);
    (0..n * d)
        .map(|_| {
            let x = next_f64(&mut rng);
            match bits {
                Some(b) => (x * (1u64 << b) as f64).floor() / (1u64 << b) as f64,
                None => x,
            }
        })
        .collect()
}

fn both(data: &[f64], d: usize, kind: L2Kind, w: Option<&[f64]>) -> (f64, f64) {
    let v = PointsView::unit_cube(data, d, "test").unwrap();
    let a = l2_discrepancy(v, kind, w, Method::Direct).unwrap().squared;
    let b = l2_discrepancy(v, kind, w, Method::DivideConquer)
        .unwrap()
        .squared;
    (a, b)
}

#[test]
fn dac_matches_direct_every_kind_and_dim() {
    for d in 1..=5usize {
        for (s, n) in [(1u64, 300usize), (2, 1000)] {
            let n = if d >= 4 { n / 2 } else { n };
            let data = random(n, d, s + 10 * d as u64, None);
            for kind in L2Kind::ALL {
                let (a, b) = both(&data, d, kind, None);
                assert!(
                    (a - b).abs() <= 1e-9 * a.abs(),
                    "{kind:?} d={d} n={n}: direct {a:e}, dac {b:e}"
                );
            }
        }
    }
}

#[test]
fn dac_matches_direct_with_ties_and_duplicates() {
    for d in [3usize, 4] {
        // Coordinates on a grid of 8 values: many ties; plus duplicated points.
        let mut data = random(400, d, 7 + d as u64, Some(3));
        let copy = data[..50 * d].to_vec();
        data.extend_from_slice(&copy);
        for kind in L2Kind::ALL {
            let (a, b) = both(&data, d, kind, None);
            assert!(
                (a - b).abs() <= 1e-9 * a.abs(),
                "{kind:?} d={d}: {a:e} vs {b:e}"
            );
        }
    }
}

#[test]
fn dac_matches_direct_weighted() {
    let d = 4;
    let data = random(500, d, 99, None);
    let w = [1.0, 0.5, 0.25, 2.0];
    for kind in L2Kind::ALL {
        let (a, b) = both(&data, d, kind, Some(&w));
        assert!((a - b).abs() <= 1e-9 * a.abs(), "{kind:?}: {a:e} vs {b:e}");
    }
}

#[test]
fn dac_keeps_small_discrepancies() {
    // A well-spread set (D² small against O(1) sums): the cancellation must not eat the digits.
    let d = 3;
    let n = 4096;
    let mut data = Vec::with_capacity(n * d);
    for i in 0..n {
        // Rank-1 lattice (Korobov a = 1571), shifted.
        for (k, g) in [1u64, 1571, 1571 * 1571 % n as u64].iter().enumerate() {
            let v = ((i as u64 * g) % n as u64) as f64 / n as f64 + 0.5 / n as f64 + k as f64 * 0.0;
            data.push(v.min(1.0));
        }
    }
    for kind in [
        L2Kind::L2Star,
        L2Kind::Centered,
        L2Kind::WrapAround,
        L2Kind::Symmetric,
    ] {
        let (a, b) = both(&data, d, kind, None);
        assert!(a > 0.0);
        assert!((a - b).abs() <= 1e-9 * a, "{kind:?}: {a:e} vs {b:e}");
    }
}

#[test]
fn dac_matches_direct_on_sobol_points_past_the_leaves() {
    // Owen-scrambled and plain Sobol' points: D² is ~1e-7 of the O(1) sums
    // (the hardest cancellation), and n spans several levels of splits and
    // merges above the directly summed leaves and their plain row sums.
    for (d, n) in [(3usize, 8192usize), (4, 4096), (5, 2048), (6, 1024)] {
        for scramble in ["owen", "none"] {
            let s = select::sobol(d, scramble, 3, "natural", false).unwrap();
            let pts = s.sample(n).unwrap();
            for kind in L2Kind::ALL {
                let (a, b) = both(&pts.data, d, kind, None);
                // Rank three (never taken by `auto`): its separable terms
                // cancel, ~1e-9 here and ~1e-8 at 65,536 points.
                let rank3 = matches!(
                    kind,
                    L2Kind::WrapAround | L2Kind::Mixture | L2Kind::Diaphony
                );
                let tol = if rank3 { 1e-8 } else { 1e-9 };
                assert!(
                    (a - b).abs() <= tol * a.abs(),
                    "{kind:?} {scramble} d={d} n={n}: direct {a:e}, dac {b:e}"
                );
            }
        }
    }
}

#[test]
fn auto_takes_divide_and_conquer_past_the_crossover() {
    let n = pointillist::metrics::discrepancy::l2::DAC_CROSSOVER_3D;
    let data = random(n, 3, 5, None);
    let v = PointsView::unit_cube(&data, 3, "test").unwrap();
    let sq = |m| l2_discrepancy(v, L2Kind::L2Star, None, m).unwrap().squared;
    let (auto, dac, dir) = (
        sq(Method::Auto),
        sq(Method::DivideConquer),
        sq(Method::Direct),
    );
    assert_eq!(auto.to_bits(), dac.to_bits());
    assert!((dac - dir).abs() <= 1e-9 * dir);
    // Below the crossover, and for kernels of rank > 1, auto is the direct sum.
    let small = PointsView::unit_cube(&data[..3 * (n / 2)], 3, "test").unwrap();
    let sq2 = |k, m| l2_discrepancy(small, k, None, m).unwrap().squared;
    assert_eq!(
        sq2(L2Kind::L2Star, Method::Auto).to_bits(),
        sq2(L2Kind::L2Star, Method::Direct).to_bits()
    );
    assert_eq!(
        sq2(L2Kind::Centered, Method::Auto).to_bits(),
        sq2(L2Kind::Centered, Method::Direct).to_bits()
    );
    // Every crossover is in 3D–6D; 7D, rank two in 4D and rank three stay direct.
    for kind in L2Kind::ALL {
        assert_eq!(l2::dac_crossover(kind, false, 7), None);
    }
    assert_eq!(l2::dac_crossover(L2Kind::Centered, false, 4), None);
    assert_eq!(l2::dac_crossover(L2Kind::WrapAround, false, 3), None);
}

#[test]
fn dac_matches_direct_at_the_leaf_sizes() {
    // n at and one past the sizes where a whole cross problem is one
    // direct leaf (its pairs at the limit for its number of axes), and tiny n.
    for (d, sizes) in [
        (3usize, [1usize, 2, 3, 257, 512, 513]),
        (4, [2, 3, 256, 257, 1024, 1025]),
        (5, [2, 5, 257, 1000, 4096, 4097]),
        (6, [2, 7, 300, 1000, 8192, 8193]),
    ] {
        for n in sizes {
            let data = random(n, d, 40 + n as u64 + d as u64, Some(6));
            // Rank three (3^d separable terms) only up to 4D, to keep the test short.
            let rank3 = (d <= 4).then_some(L2Kind::WrapAround);
            for kind in [L2Kind::L2Star, L2Kind::Centered].into_iter().chain(rank3) {
                let (a, b) = both(&data, d, kind, None);
                assert!(
                    (a - b).abs() <= 1e-9 * a.abs(),
                    "{kind:?} d={d} n={n}: direct {a:e}, dac {b:e}"
                );
            }
        }
    }
}

#[test]
fn dac_matches_direct_past_the_high_dimensional_leaves() {
    // Enough points in 5D and 6D that the cross problems split past their
    // (large) direct leaves down to the merges; coordinates on a grid of
    // 16 values (ties on every axis) and a block of duplicated points.
    for (d, n) in [(5usize, 8192usize), (6, 16384)] {
        let mut data = random(n - 200, d, 3 + d as u64, Some(4));
        let copy = data[..200 * d].to_vec();
        data.extend_from_slice(&copy);
        // Rank two (2^d separable terms) only in 5D, to keep the test short.
        let centred = (d == 5).then_some(L2Kind::Centered);
        for kind in [L2Kind::L2Star, L2Kind::Generalized]
            .into_iter()
            .chain(centred)
        {
            let (a, b) = both(&data, d, kind, None);
            assert!(
                (a - b).abs() <= 1e-9 * a.abs(),
                "{kind:?} d={d} n={n}: direct {a:e}, dac {b:e}"
            );
        }
        // Owen-scrambled Sobol' points: D² ~1e-7 of the sums.
        let s = select::sobol(d, "owen", 3, "natural", false).unwrap();
        let pts = s.sample(n).unwrap();
        let (a, b) = both(&pts.data, d, L2Kind::L2Star, None);
        assert!(
            (a - b).abs() <= 1e-9 * a,
            "sobol d={d} n={n}: {a:e} vs {b:e}"
        );
    }
}
