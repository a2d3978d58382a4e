//! Point sets: row-major `n × dim` arrays of `f64`.

/// The domain a point set lives on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Domain {
    /// The half-open unit cube [0,1)^dim.
    UnitCube,
    /// The unit sphere; `dim` is the ambient dimension.
    Sphere,
}

/// `n` points as one contiguous row-major `n × dim` array.
#[derive(Debug, Clone, PartialEq)]
pub struct PointSet {
    /// Row-major coordinates, `n * dim` values.
    pub data: Vec<f64>,
    /// Coordinates per point.
    pub dim: usize,
    /// Where the points live.
    pub domain: Domain,
}

impl PointSet {
    /// Number of points.
    pub fn n(&self) -> usize {
        self.data.len().checked_div(self.dim).unwrap_or(0)
    }

    /// The coordinates of point `i`.
    pub fn point(&self, i: usize) -> &[f64] {
        &self.data[i * self.dim..(i + 1) * self.dim]
    }
}
