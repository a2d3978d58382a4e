//! Turns the canonical text tables in `data/` into compact binary tables.
//!
//! Sobol' (Joe–Kuo new-joe-kuo-6.21201): for each dimension 2..=21201 the
//! record `s, a, m_1..m_s` as little-endian u32.

use std::env;
use std::fs;
use std::path::Path;

fn main() {
    let src = Path::new("data/sobol/new-joe-kuo-6.21201.txt");
    println!("cargo:rerun-if-changed={}", src.display());
    println!("cargo:rerun-if-changed=build.rs");
    let text =
        fs::read_to_string(src).expect("data/sobol/new-joe-kuo-6.21201.txt is part of the crate");
    let mut out: Vec<u8> = Vec::new();
    let mut count = 0u32;
    for (lineno, line) in text.lines().enumerate().skip(1) {
        let fields: Vec<u32> = line
            .split_whitespace()
            .map(|f| {
                f.parse()
                    .unwrap_or_else(|_| panic!("bad field on line {}", lineno + 1))
            })
            .collect();
        if fields.is_empty() {
            continue;
        }
        let (d, s, a) = (fields[0], fields[1], fields[2]);
        assert_eq!(
            d,
            count + 2,
            "dimensions must be consecutive (line {})",
            lineno + 1
        );
        assert_eq!(
            fields.len(),
            3 + s as usize,
            "line {} has s = {s} but {} m values",
            lineno + 1,
            fields.len() - 3
        );
        for v in std::iter::once(s)
            .chain(std::iter::once(a))
            .chain(fields[3..].iter().copied())
        {
            out.extend_from_slice(&v.to_le_bytes());
        }
        count += 1;
    }
    assert_eq!(count, 21200, "expected 21200 dimension records");
    let dest =
        Path::new(&env::var("OUT_DIR").expect("cargo sets OUT_DIR")).join("sobol_joe_kuo.bin");
    fs::write(dest, out).expect("write OUT_DIR table");
}
