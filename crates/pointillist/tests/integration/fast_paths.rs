//! Batch fast paths (shuffled Sobol' tables, permuted-Halton digit tables)
//! against per-point evaluation, on random unaligned windows, bit for bit.

use pointillist::prelude::*;
use pointillist::sequence::select;

/// splitmix64, for reproducible random windows.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    fn below(&mut self, n: u64) -> u64 {
        self.next() % n
    }
}

/// Every point of `fill(start, n)` equals `point(start + i)`, for random
/// starts (unaligned, near the end of the sequence) and n not a power of two.
fn check(seq: &dyn Sequence, label: &str, rng: &mut Rng, windows: usize, max_n: u64) {
    let dim = seq.dim();
    let max = seq.max_points();
    let mut p = vec![f64::NAN; dim];
    for w in 0..windows {
        let n = 257 + rng.below(max_n - 257) as usize; // above the table thresholds
        let n = n.min(max as usize);
        let start = match w % 4 {
            0 => rng.below((1u64 << 12).min(max - n as u64 + 1)),
            1 => max - n as u64, // the last window
            _ => rng.below(max - n as u64 + 1),
        };
        // NaN start values: a value `fill` leaves unwritten fails the test.
        let mut batch = vec![f64::NAN; n * dim];
        seq.fill(start, &mut batch).unwrap();
        for i in 0..n {
            seq.point(start + i as u64, &mut p);
            assert_eq!(
                &batch[i * dim..(i + 1) * dim],
                &p[..],
                "{label}: point {} of window start {start}, n {n}",
                start + i as u64
            );
        }
    }
}

#[test]
fn shuffled_sobol_tables_equal_points() {
    let mut rng = Rng(1);
    for scramble in select::BINARY_SCRAMBLES {
        for order in ["natural", "gray"] {
            for dim in [1, 2, 5] {
                let seed = rng.next();
                let s = select::sobol(dim, scramble, seed, order, true).unwrap();
                check(
                    &*s,
                    &format!("sobol {scramble} {order} dim {dim}"),
                    &mut rng,
                    6,
                    9000,
                );
            }
        }
    }
}

#[test]
fn shuffled_niederreiter_and_small_nets_equal_points() {
    let mut rng = Rng(2);
    for order in ["natural", "gray"] {
        let s = select::niederreiter(3, "owen", 11, order, true).unwrap();
        check(&*s, &format!("niederreiter {order}"), &mut rng, 4, 6000);
    }
    // 2^m-point nets: the shuffle acts on m < 32 bits.
    for (m, dim) in [(9usize, 2usize), (13, 3), (31, 2)] {
        let rows = 32;
        let mut bits = vec![0u8; dim * rows * m];
        for b in bits.iter_mut() {
            *b = (rng.next() & 1) as u8;
        }
        for scramble in ["none", "owen", "lms_shift"] {
            for order in ["natural", "gray"] {
                let s =
                    select::digital_net_b2(&bits, dim, rows, m, scramble, 5, order, true).unwrap();
                check(
                    &*s,
                    &format!("net m={m} {scramble} {order}"),
                    &mut rng,
                    4,
                    5000,
                );
            }
        }
    }
}

#[test]
fn permuted_halton_digit_tables_equal_points() {
    let mut rng = Rng(3);
    for dim in [1usize, 2, 3, 8, 40] {
        let s = select::halton(dim, "permutation", rng.next()).unwrap();
        check(
            &*s,
            &format!("halton permutation dim {dim}"),
            &mut rng,
            8,
            7000,
        );
    }
    // The largest bases (up to 7919): blocks of one digit.
    let s = select::halton(1000, "permutation", 9).unwrap();
    check(&*s, "halton permutation dim 1000", &mut rng, 2, 600);
    let s = select::van_der_corput(3, "permutation", 4).unwrap();
    check(&*s, "van der corput 3 permutation", &mut rng, 4, 5000);
}

#[test]
fn owen_halton_batches_equal_points() {
    let mut rng = Rng(4);
    // Base 2 takes the binary word path, the others the prefix tables
    // (sized by n, so windows of different lengths use different tables).
    for dim in [1usize, 2, 3, 7, 30] {
        let s = select::halton(dim, "owen", rng.next()).unwrap();
        check(&*s, &format!("halton owen dim {dim}"), &mut rng, 8, 7000);
    }
    // The largest bases (up to 7919): three index digits, long cycle walks.
    let s = select::halton(1000, "owen", 9).unwrap();
    check(&*s, "halton owen dim 1000", &mut rng, 2, 600);
    for base in [2u32, 3, 5, 31, 7919] {
        let s = select::van_der_corput(base, "owen", rng.next()).unwrap();
        check(
            &*s,
            &format!("van der corput {base} owen"),
            &mut rng,
            6,
            70000,
        );
    }
}

#[test]
fn unshuffled_fills_equal_points() {
    let mut rng = Rng(5);
    for scramble in select::BINARY_SCRAMBLES {
        for order in ["natural", "gray"] {
            // The step loop over coordinates, in both orders.
            for dim in [1usize, 2, 3, 8, 9] {
                let s = select::sobol(dim, scramble, rng.next(), order, false).unwrap();
                check(
                    &*s,
                    &format!("sobol unshuffled {scramble} {order} dim {dim}"),
                    &mut rng,
                    4,
                    3000,
                );
            }
        }
    }
    for order in ["natural", "gray"] {
        let s = select::niederreiter(3, "none", 11, order, false).unwrap();
        check(
            &*s,
            &format!("niederreiter unshuffled {order}"),
            &mut rng,
            4,
            3000,
        );
    }
}

/// `fill(start, n)` equals `point(start + i)` for the windows the block
/// fill of unscrambled digital sequences splits differently: n from 1 to
/// past two parallel chunks (odd, one block ± 1, not powers of two),
/// starts on and off the 16-point blocks and the 4096-point chunks.
fn check_windows(seq: &dyn Sequence, label: &str, windows: &[(u64, usize)]) {
    let dim = seq.dim();
    let mut p = vec![f64::NAN; dim];
    for &(start, n) in windows {
        let n = n.min((seq.max_points() - start) as usize);
        let mut batch = vec![f64::NAN; n * dim];
        seq.fill(start, &mut batch).unwrap();
        for i in 0..n {
            seq.point(start + i as u64, &mut p);
            assert_eq!(
                &batch[i * dim..(i + 1) * dim],
                &p[..],
                "{label}: point {} of window start {start}, n {n}",
                start + i as u64
            );
        }
    }
}

#[test]
fn unscrambled_block_fills_equal_points_in_every_dimension() {
    let windows: &[(u64, usize)] = &[
        (0, 1),
        (0, 15),
        (0, 16),
        (0, 17),
        (1, 31),
        (7, 100),
        (16, 48),
        (4090, 13),
        (4095, 4098),
        (3, 8195),
        (1 << 20, 1000),
        ((1 << 32) - 33, 33),
    ];
    for dim in 1..=70 {
        for order in ["natural", "gray"] {
            let s = select::sobol(dim, "none", 0, order, false).unwrap();
            check_windows(&*s, &format!("sobol none {order} dim {dim}"), windows);
        }
    }
    // Other scramblers keep the step loop; nets of 2^m points have short tables.
    for scramble in select::BINARY_SCRAMBLES {
        let s = select::sobol(3, scramble, 7, "gray", false).unwrap();
        check_windows(&*s, &format!("sobol {scramble} gray dim 3"), windows);
    }
    let mut rng = Rng(6);
    for (m, dim) in [(1usize, 2usize), (4, 3), (5, 1), (9, 2), (13, 16)] {
        let rows = 32;
        let mut bits = vec![0u8; dim * rows * m];
        for b in bits.iter_mut() {
            *b = (rng.next() & 1) as u8;
        }
        for order in ["natural", "gray"] {
            let s = select::digital_net_b2(&bits, dim, rows, m, "none", 0, order, false).unwrap();
            let max = 1u64 << m;
            let w: Vec<(u64, usize)> = [(0, max as usize), (1, 17), (max / 2, 33), (max - 1, 1)]
                .into_iter()
                .filter(|&(s, _)| s < max)
                .collect();
            check_windows(&*s, &format!("net m={m} dim {dim} none {order}"), &w);
        }
    }
    for order in ["natural", "gray"] {
        let s = select::niederreiter(5, "none", 0, order, false).unwrap();
        check_windows(&*s, &format!("niederreiter none {order}"), windows);
    }
}
