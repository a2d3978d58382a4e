//! Warps: maps from the unit square (or cube) to other domains that users
//! apply to any point set. Each keeps the stratification of its input as
//! well as its map allows (the disk, hemisphere and sphere maps are area-preserving).

use crate::error::Error;

fn check_unit(name: &'static str, points: &[f64], dim: usize, want: usize) -> Result<(), Error> {
    if dim != want {
        return Err(Error::param(
            "points",
            format!("{name} needs points with {want} coordinates, got {dim}"),
        ));
    }
    if let Some(bad) = points.iter().find(|x| !(**x >= 0.0 && **x < 1.0)) {
        return Err(Error::param(
            "points",
            format!("{name} needs coordinates in [0, 1), got {bad}"),
        ));
    }
    Ok(())
}

/// Shirley–Chiu concentric map of [0,1)² onto the unit disk (area-preserving,
/// low distortion). Output: `n × 2`.
///
/// # Errors
/// [`Error::Parameter`] for dim ≠ 2 or coordinates outside [0, 1).
///
/// # References
/// 1. P. Shirley, K. Chiu (1997). A low distortion map between disk and square.
///    J. Graphics Tools 2(3):45–52. doi:10.1080/10867651.1997.10487479
pub fn disk_concentric(points: &[f64], dim: usize) -> Result<Vec<f64>, Error> {
    check_unit("disk_concentric", points, dim, 2)?;
    let mut out = Vec::with_capacity(points.len());
    for p in points.chunks_exact(2) {
        let (x, y) = concentric(p[0], p[1]);
        out.push(x);
        out.push(y);
    }
    Ok(out)
}

#[inline]
fn concentric(u0: f64, u1: f64) -> (f64, f64) {
    use std::f64::consts::FRAC_PI_4;
    let a = 2.0 * u0 - 1.0;
    let b = 2.0 * u1 - 1.0;
    if a == 0.0 && b == 0.0 {
        return (0.0, 0.0);
    }
    let (r, theta) = if a.abs() > b.abs() {
        (a, FRAC_PI_4 * (b / a))
    } else {
        (b, 2.0 * FRAC_PI_4 - FRAC_PI_4 * (a / b))
    };
    (r * theta.cos(), r * theta.sin())
}

/// Cosine-weighted hemisphere (z ≥ 0) by Malley's method: the concentric
/// disk lifted to the hemisphere. Output: `n × 3` unit vectors, density cos θ / π.
///
/// # Errors
/// [`Error::Parameter`] for dim ≠ 2 or coordinates outside [0, 1).
///
/// # References
/// 1. M. Pharr, W. Jakob, G. Humphreys (2023). Physically Based Rendering,
///    4th ed., §A.5.3 (Malley's method). 2. P. Shirley, K. Chiu (1997). JGT 2(3):45–52.
pub fn hemisphere_cosine(points: &[f64], dim: usize) -> Result<Vec<f64>, Error> {
    check_unit("hemisphere_cosine", points, dim, 2)?;
    let mut out = Vec::with_capacity(points.len() / 2 * 3);
    for p in points.chunks_exact(2) {
        let (x, y) = concentric(p[0], p[1]);
        let z = (1.0 - x * x - y * y).max(0.0).sqrt();
        let norm = (x * x + y * y + z * z).sqrt();
        out.extend_from_slice(&[x / norm, y / norm, z / norm]);
    }
    Ok(out)
}

/// Equal-area map of [0,1)² onto the unit sphere (Archimedes / Lambert
/// cylindrical): z = 1 − 2u₀, φ = 2πu₁. Output: `n × 3` unit vectors.
///
/// # Errors
/// [`Error::Parameter`] for dim ≠ 2 or coordinates outside [0, 1).
///
/// # References
/// 1. J. Arvo (2001). Stratified sampling of 2-manifolds. SIGGRAPH 2001 Course
///    Notes 29 (the cylindrical equal-area map).
pub fn sphere_equal_area(points: &[f64], dim: usize) -> Result<Vec<f64>, Error> {
    check_unit("sphere_equal_area", points, dim, 2)?;
    let mut out = Vec::with_capacity(points.len() / 2 * 3);
    for p in points.chunks_exact(2) {
        let z = 1.0 - 2.0 * p[0];
        let r = (1.0 - z * z).max(0.0).sqrt();
        let phi = 2.0 * std::f64::consts::PI * p[1];
        let (x, y) = (r * phi.cos(), r * phi.sin());
        let norm = (x * x + y * y + z * z).sqrt();
        out.extend_from_slice(&[x / norm, y / norm, z / norm]);
    }
    Ok(out)
}

/// Heitz's low-distortion map of [0,1)² onto a triangle, as barycentric
/// coordinates (b₀, b₁, b₂) summing to 1. Output: `n × 3`.
///
/// # Errors
/// [`Error::Parameter`] for dim ≠ 2 or coordinates outside [0, 1).
///
/// # References
/// 1. E. Heitz (2019). A low-distortion map between triangle and square. Tech.
///    report, Unity Technologies. hal-02073696
pub fn triangle_low_distortion(points: &[f64], dim: usize) -> Result<Vec<f64>, Error> {
    check_unit("triangle_low_distortion", points, dim, 2)?;
    let mut out = Vec::with_capacity(points.len() / 2 * 3);
    for p in points.chunks_exact(2) {
        let (b0, b1) = if p[0] < p[1] {
            let b0 = p[0] / 2.0;
            (b0, p[1] - b0)
        } else {
            let b1 = p[1] / 2.0;
            (p[0] - b1, b1)
        };
        out.extend_from_slice(&[b0, b1, 1.0 - b0 - b1]);
    }
    Ok(out)
}

/// Standard normal quantile Φ⁻¹(p) for p in (0, 1), Wichura's AS241 (PPND16),
/// relative accuracy about 1e-16.
///
/// # References
/// 1. M. J. Wichura (1988). Algorithm AS 241: The percentage points of the
///    normal distribution. Applied Statistics 37(3):477–484. doi:10.2307/2347330
#[allow(clippy::inconsistent_digit_grouping, clippy::excessive_precision)]
pub fn normal_quantile(p: f64) -> f64 {
    let q = p - 0.5;
    if q.abs() <= 0.425 {
        let r = 0.180625 - q * q;
        return q
            * (((((((r * 2509.080_928_730_122_7 + 33430.575_583_588_128) * r
                + 67265.770_927_008_7)
                * r
                + 45921.953_931_549_87)
                * r
                + 13731.693_765_509_461)
                * r
                + 1971.590_950_306_551_3)
                * r
                + 133.141_667_891_784_38)
                * r
                + 3.387_132_872_796_366_5)
            / (((((((r * 5226.495_278_852_546 + 28729.085_735_721_943) * r
                + 39307.895_800_092_71)
                * r
                + 21213.794_301_586_596)
                * r
                + 5394.196_021_424_751)
                * r
                + 687.187_007_492_057_9)
                * r
                + 42.313_330_701_600_91)
                * r
                + 1.0);
    }
    let mut r = if q < 0.0 { p } else { 1.0 - p };
    r = (-r.ln()).sqrt();
    let val = if r <= 5.0 {
        r -= 1.6;
        (((((((r * 7.745_450_142_783_414e-4 + 0.022_723_844_989_269_184) * r
            + 0.241_780_725_177_450_6)
            * r
            + 1.270_458_252_452_368_4)
            * r
            + 3.647_848_324_763_204_6)
            * r
            + 5.769_497_221_460_691)
            * r
            + 4.630_337_846_156_545)
            * r
            + 1.423_437_110_749_683_5)
            / (((((((r * 1.050_750_071_644_416_9e-9 + 5.475_938_084_995_345e-4) * r
                + 0.015_198_666_563_616_457)
                * r
                + 0.148_103_976_427_480_08)
                * r
                + 0.689_767_334_985_1)
                * r
                + 1.676_384_830_183_803_8)
                * r
                + 2.053_191_626_637_758_8)
                * r
                + 1.0)
    } else {
        r -= 5.0;
        (((((((r * 2.010_334_399_292_288_1e-7 + 2.711_555_568_743_487_6e-5) * r
            + 0.001_242_660_947_388_078_4)
            * r
            + 0.026_532_189_526_576_124)
            * r
            + 0.296_560_571_828_504_9)
            * r
            + 1.784_826_539_917_291_3)
            * r
            + 5.463_784_911_164_114)
            * r
            + 6.657_904_643_501_103)
            / (((((((r * 2.044_263_103_389_939_8e-15 + 1.421_511_758_316_446e-7) * r
                + 1.846_318_317_510_054_8e-5)
                * r
                + 7.868_691_311_456_133e-4)
                * r
                + 0.014_875_361_290_850_615)
                * r
                + 0.136_929_880_922_735_8)
                * r
                + 0.599_832_206_555_887_9)
                * r
                + 1.0)
    };
    if q < 0.0 {
        -val
    } else {
        val
    }
}

/// Standard Gaussian points by the inverse CDF, coordinate by coordinate.
///
/// # Errors
/// [`Error::Parameter`] for coordinates outside (0, 1): Φ⁻¹(0) = −∞, so
/// point 0 of an unscrambled sequence cannot be mapped; scramble it or
/// start at index 1.
///
/// # References
/// 1. M. J. Wichura (1988). Algorithm AS 241. Applied Statistics 37(3):477–484. doi:10.2307/2347330
pub fn gaussian(points: &[f64], dim: usize) -> Result<Vec<f64>, Error> {
    if dim == 0 {
        return Err(Error::param(
            "points",
            "gaussian needs at least one coordinate",
        ));
    }
    if let Some(bad) = points.iter().find(|x| !(**x > 0.0 && **x < 1.0)) {
        return Err(Error::param(
            "points",
            format!("gaussian needs coordinates in (0, 1), got {bad} (Φ⁻¹(0) = −∞: scramble the points or skip point 0)"),
        ));
    }
    Ok(points.iter().map(|&p| normal_quantile(p)).collect())
}
