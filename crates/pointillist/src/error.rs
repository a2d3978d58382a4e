//! The one error type of the core.

use crate::points::Domain;

/// Every way a pointillist call can fail on user input.
///
/// Messages are lowercase, carry the offending value and the allowed range,
/// and are shown unchanged in Python (`pointillist.ParameterError`) and the CLI.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// The number of coordinates is outside what the sampler supports.
    #[error("dim {dim} is outside 1..={max} for {sampler}")]
    Dim {
        /// Sampler name.
        sampler: &'static str,
        /// Requested dimension.
        dim: usize,
        /// Largest supported dimension.
        max: usize,
    },
    /// A requested index window runs past the distinct points of a sequence.
    #[error("points {start}..{end} exceed the {max} distinct points of {sampler}")]
    Capacity {
        /// Sampler name.
        sampler: &'static str,
        /// First requested index.
        start: u64,
        /// One past the last requested index.
        end: u64,
        /// Number of distinct points.
        max: u64,
    },
    /// Any other invalid parameter.
    #[error("invalid {name}: {reason}")]
    Parameter {
        /// Parameter name as the user wrote it.
        name: &'static str,
        /// What was wrong and what is allowed.
        reason: String,
    },
    /// A metric got points on the wrong domain.
    #[error("{metric} needs points on {expected:?}, got {found:?}")]
    Domain {
        /// Metric name.
        metric: &'static str,
        /// Domain it needs.
        expected: Domain,
        /// Domain it got.
        found: Domain,
    },
    /// The caller's observer asked to stop.
    #[error("cancelled")]
    Cancelled,
}

impl Error {
    /// Shorthand for [`Error::Parameter`].
    pub fn param(name: &'static str, reason: impl Into<String>) -> Self {
        Error::Parameter {
            name,
            reason: reason.into(),
        }
    }
}
