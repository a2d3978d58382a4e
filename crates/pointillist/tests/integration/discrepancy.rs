//! Discrepancies against closed forms, brute force and each other.

use pointillist::metrics::discrepancy::*;
use pointillist::points::PointsView;
use pointillist::seed::{next_f64, Seed, Stream};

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

fn view(data: &[f64], d: usize) -> PointsView<'_> {
    PointsView::unit_cube(data, d, "test").unwrap()
}

/// The star discrepancy by brute force over every critical box.
fn star_brute(data: &[f64], d: usize) -> f64 {
    let n = data.len() / d;
    let grids: Vec<Vec<f64>> = (0..d)
        .map(|k| {
            let mut g: Vec<f64> = (0..n).map(|i| data[i * d + k]).collect();
            g.push(1.0);
            g.sort_by(f64::total_cmp);
            g.dedup();
            g
        })
        .collect();
    let mut idx = vec![0usize; d];
    let mut best: f64 = 0.0;
    loop {
        let y: Vec<f64> = idx.iter().zip(&grids).map(|(&i, g)| g[i]).collect();
        let vol: f64 = y.iter().product();
        let open = (0..n)
            .filter(|&i| (0..d).all(|k| data[i * d + k] < y[k]))
            .count();
        let closed = (0..n)
            .filter(|&i| (0..d).all(|k| data[i * d + k] <= y[k]))
            .count();
        best = best
            .max(vol - open as f64 / n as f64)
            .max(closed as f64 / n as f64 - vol);
        let mut k = 0;
        loop {
            if k == d {
                return best;
            }
            idx[k] += 1;
            if idx[k] < grids[k].len() {
                break;
            }
            idx[k] = 0;
            k += 1;
        }
    }
}

#[test]
fn star_exact_matches_brute_force() {
    for (d, n) in [(1, 40), (2, 60), (3, 25), (4, 10)] {
        for seed in 0..4 {
            for bits in [None, Some(3)] {
                // Coarse digits force ties in every coordinate.
                let data = random(n, d, seed + 10 * d as u64, bits);
                let exact = star_exact(view(&data, d), 1e12).unwrap();
                let brute = star_brute(&data, d);
                assert!(
                    (exact - brute).abs() < 1e-14,
                    "d={d} n={n} seed={seed} bits={bits:?}: {exact} vs {brute}"
                );
            }
        }
    }
}

#[test]
fn star_exact_1d_closed_form() {
    // Centred grid (2i−1)/(2n): D* = 1/(2n).
    let n = 50;
    let data: Vec<f64> = (1..=n)
        .map(|i| (2 * i - 1) as f64 / (2 * n) as f64)
        .collect();
    assert!((star_exact(view(&data, 1), 1e12).unwrap() - 0.5 / n as f64).abs() < 1e-15);
}

#[test]
fn star_bounds_bracket_exact() {
    for (d, n) in [(2, 300), (3, 80)] {
        let data = random(n, d, 5, None);
        let v = view(&data, d);
        let exact = star_exact(v, 1e12).unwrap();
        let opts = StarOptions {
            iterations: 3000,
            restarts: 4,
            ..Default::default()
        };
        let lower = star_lower_bound(v, &opts).unwrap();
        let upper = star_upper_bound(v, 1 << 18).unwrap();
        assert!(
            lower <= exact + 1e-15 && exact <= upper + 1e-15,
            "{lower} {exact} {upper}"
        );
        assert!(lower > 0.7 * exact, "TA found {lower} of {exact}");
        let m = if d == 2 { 256.0 } else { 32.0 };
        assert!(upper - exact <= d as f64 / m + 1e-12);
    }
}

#[test]
fn bracketing_depth_first_passes_hold_and_close() {
    use pointillist::cancel::Cancel;
    use pointillist::metrics::discrepancy::bracket::star_upper_bound_bracketing;
    // A cover of ~2,000 words stops the best-first phase early; the
    // depth-first passes must certify the same closed bound, with ties
    // (coarse digits) and without.
    for (d, n) in [(2, 50), (3, 30), (4, 16)] {
        for bits in [None, Some(3)] {
            for seed in 0..3 {
                let data = random(n, d, 100 + seed + 7 * d as u64, bits);
                let v = view(&data, d);
                let exact = star_exact(v, 1e12).unwrap();
                for kept in [1usize << 25, 2000] {
                    let (up, splits, why) =
                        star_upper_bound_bracketing(v, exact, 1 << 20, kept, Cancel::NEVER)
                            .unwrap();
                    assert!(
                        exact <= up && up <= exact + 1.1e-12,
                        "d={d} {bits:?} {kept}: {up} vs {exact} ({why})"
                    );
                    assert!(
                        why == "closed" || why == "resolution",
                        "{why} after {splits}"
                    );
                }
                // Stacks over a tiny cap end the passes: a valid bound, stopped on memory.
                let (up, _, why) =
                    star_upper_bound_bracketing(v, exact, 1 << 20, 40, Cancel::NEVER).unwrap();
                assert!(up >= exact && why == "memory", "{up} {exact} {why}");
                // A lower floor than D*: the bound still holds when the budget ends.
                let (up, splits, why) =
                    star_upper_bound_bracketing(v, 0.5 * exact, 5000, 300, Cancel::NEVER).unwrap();
                assert!(up >= exact && splits <= 5000, "{up} {exact} {why}");
            }
        }
    }
    // Beyond 255 dimensions the per-point axis counts give way to the
    // direct test; same bound either way.
    let d = 300;
    let data = random(3, d, 9, None);
    let v = view(&data, d);
    let (a, _, _) = star_upper_bound_bracketing(v, 0.0, 20000, 1 << 25, Cancel::NEVER).unwrap();
    let (b, _, _) = star_upper_bound_bracketing(v, 0.0, 20000, 2000, Cancel::NEVER).unwrap();
    assert!(a <= 1.0 && b <= 1.0 && a > 0.0 && b > 0.0);
    assert!(star_upper_bound_bracketing(v, 0.0, (1 << 24) + 1, 2000, Cancel::NEVER).is_err());
}

#[test]
fn star_refuses_oversized_exact() {
    let data = random(2000, 5, 1, None);
    let e = star_exact(view(&data, 5), 1e9).unwrap_err().to_string();
    assert!(e.contains("bounds"), "{e}");
    let r = star_discrepancy(
        view(&data, 5),
        &StarOptions {
            max_exact_work: 1e9,
            iterations: 200,
            restarts: 2,
            ..Default::default()
        },
    )
    .unwrap();
    assert!(!r.exact && r.lower <= r.upper);
}

fn l2(data: &[f64], d: usize, kind: L2Kind, w: Option<&[f64]>, m: Method) -> f64 {
    l2_discrepancy(view(data, d), kind, w, m).unwrap().squared
}

#[test]
fn one_point_closed_forms() {
    for d in 1..=5usize {
        let x: Vec<f64> = (0..d).map(|k| 0.1 + 0.15 * k as f64).collect();
        let p: f64 = x.iter().map(|v| (1.0 - v * v) / 2.0).product();
        let q: f64 = x.iter().map(|v| 1.0 - v).product();
        let want = 3f64.powi(-(d as i32)) - 2.0 * p + q;
        assert!((l2(&x, d, L2Kind::L2Star, None, Method::Direct) - want).abs() < 1e-15);
        let c = vec![0.5; d];
        let want = (13.0f64 / 12.0).powi(d as i32) - 1.0;
        assert!((l2(&c, d, L2Kind::Centered, None, Method::Auto) - want).abs() < 1e-14);
    }
}

#[test]
fn centred_grid_1d_l2_star() {
    // Niederreiter (1992) eq. 2.14: D² = 1/(12 n²) for (2i−1)/(2n).
    let n = 64;
    let data: Vec<f64> = (1..=n)
        .map(|i| (2 * i - 1) as f64 / (2 * n) as f64)
        .collect();
    let v = l2_discrepancy(view(&data, 1), L2Kind::L2Star, None, Method::Auto).unwrap();
    assert!((v.squared - 1.0 / (12.0 * (n * n) as f64)).abs() < 1e-18);
    assert!((v.value - v.squared.sqrt()).abs() < 1e-18);
}

#[test]
fn fast2d_equals_direct() {
    for kind in L2Kind::ALL {
        for (seed, bits) in [(1, None), (2, Some(4)), (3, None)] {
            let data = random(700, 2, seed, bits);
            for w in [None, Some(&[0.7, 0.2][..])] {
                let a = l2(&data, 2, kind, w, Method::Fast2d);
                let b = l2(&data, 2, kind, w, Method::Direct);
                // Both keep the O(1) sums to ~1e-17 (unit weights); arbitrary
                // weights round the kernel constants α + γe once (ε of O(1)).
                // Diaphony's kernel has irrational constants (2π²) and terms up to ~18.
                let tol = if kind == L2Kind::Diaphony {
                    1e-14
                } else if w.is_some() {
                    1e-15
                } else {
                    2e-16
                };
                assert!((a - b).abs() <= tol, "{kind:?} {w:?}: {a} vs {b}");
            }
        }
    }
}

#[test]
fn weighted_all_projections_identity() {
    // With α = 1, D²_γ = Σ_{u≠∅} γ_u D²_u: check for d = 2 by projections.
    let data = random(200, 2, 9, None);
    let g = [0.3, 0.8];
    for kind in [
        L2Kind::Centered,
        L2Kind::WrapAround,
        L2Kind::Mixture,
        L2Kind::Symmetric,
    ] {
        let full = l2(&data, 2, kind, Some(&g), Method::Direct);
        let col = |k: usize| -> Vec<f64> { (0..200).map(|i| data[2 * i + k]).collect() };
        let one = |k: usize| l2(&col(k), 1, kind, Some(&[1.0]), Method::Direct);
        // The unit-weight 2D value is D²_{1} + D²_{2} + D²_{12}.
        let d12 = l2(&data, 2, kind, None, Method::Direct) - one(0) - one(1);
        let want = g[0] * one(0) + g[1] * one(1) + g[0] * g[1] * d12;
        assert!((full - want).abs() < 1e-14, "{kind:?}: {full} vs {want}");
    }
    // Generalized = weighted L2-star with unit weights.
    let a = l2(&data, 2, L2Kind::Generalized, None, Method::Auto);
    let b = l2(&data, 2, L2Kind::L2Star, Some(&[1.0, 1.0]), Method::Auto);
    assert!((a - b).abs() < 1e-15);
}

#[test]
fn bad_input_is_refused() {
    let empty: [f64; 0] = [];
    assert!(PointsView::unit_cube(&empty, 2, "x").is_err());
    assert!(PointsView::unit_cube(&[0.1, f64::NAN], 2, "x")
        .unwrap_err()
        .to_string()
        .contains("NaN"));
    assert!(PointsView::unit_cube(&[0.1, 1.5], 2, "x").is_err());
    assert!(PointsView::unit_cube(&[0.1, 0.2, 0.3], 2, "x").is_err());
    let data = random(10, 3, 1, None);
    assert!(l2_discrepancy(view(&data, 3), L2Kind::L2Star, None, Method::Fast2d).is_err());
    assert!(l2_discrepancy(view(&data, 3), L2Kind::L2Star, Some(&[1.0]), Method::Auto).is_err());
    assert!(l2_discrepancy(
        view(&data, 3),
        L2Kind::L2Star,
        Some(&[1.0, -1.0, 1.0]),
        Method::Auto
    )
    .is_err());
    assert!(L2Kind::parse("cd")
        .unwrap_err()
        .to_string()
        .contains("centered"));
}
