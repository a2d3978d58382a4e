//! Pairs of 2D points on the unit torus closer than a cutoff, for the pair
//! energies of the optimised blue-noise samplers (Step, Fattal).

use crate::metrics::neighbors::CellGrid;
use crate::points::{Domain, PointsView};

/// A cell grid over torus points for one cutoff radius.
pub(crate) struct TorusPairs<'a> {
    pts: &'a [[f64; 2]],
    grid: Option<CellGrid>,
    cut2: f64,
}

impl<'a> TorusPairs<'a> {
    /// `cutoff` must be at most 1/2 (minimal-image distances).
    pub fn new(pts: &'a [[f64; 2]], cutoff: f64) -> Self {
        debug_assert!(cutoff <= 0.5);
        // Cells of half the cutoff, visited 5 × 5 (tighter around the disk
        // than 3 × 3 cells of the cutoff). Fewer than 5 cells per side would
        // visit a cell twice: then all points are scanned.
        let g = (2.0 / cutoff).floor() as usize;
        let grid = (g >= 5).then(|| {
            CellGrid::new(
                PointsView {
                    data: pts.as_flattened(),
                    dim: 2,
                    domain: Domain::UnitCube,
                },
                g.min(4096),
            )
        });
        TorusPairs {
            pts,
            grid,
            cut2: cutoff * cutoff,
        }
    }

    /// Calls `f(j, dx, dy, r²)` for every j ≠ i within the cutoff, with
    /// `(dx, dy) = p_i − p_j` the minimal-image difference, in an order
    /// that depends only on the points (not on threads).
    #[inline]
    pub fn visit(&self, i: usize, mut f: impl FnMut(usize, f64, f64, f64)) {
        let p = self.pts[i];
        let mut one = |j: usize| {
            if j == i {
                return;
            }
            let q = self.pts[j];
            let (dx, dy) = (min_image(p[0] - q[0]), min_image(p[1] - q[1]));
            let r2 = dx * dx + dy * dy;
            if r2 < self.cut2 {
                f(j, dx, dy, r2);
            }
        };
        match &self.grid {
            None => (0..self.pts.len()).for_each(&mut one),
            Some(grid) => {
                let g = grid.g as f64;
                let cx = ((p[0] * g) as i64).min(grid.g as i64 - 1);
                let cy = ((p[1] * g) as i64).min(grid.g as i64 - 1);
                for oy in -2..=2 {
                    for ox in -2..=2 {
                        if let Some(cell) = grid.cell(&[cx + ox, cy + oy], true) {
                            for &j in cell {
                                one(j as usize);
                            }
                        }
                    }
                }
            }
        }
    }
}

/// The minimal-image form of a coordinate difference in (−1, 1) on the
/// unit torus, by branches (`round` is a libm call on baseline x86-64).
#[inline]
pub(crate) fn min_image(mut d: f64) -> f64 {
    if d > 0.5 {
        d -= 1.0;
    } else if d < -0.5 {
        d += 1.0;
    }
    d
}

/// Wraps onto [0, 1).
#[inline]
pub(crate) fn wrap(x: f64) -> f64 {
    (x - x.floor()).min(crate::sampler::ONE_MINUS_EPSILON)
}
