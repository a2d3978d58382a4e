//! Cooperative cancellation of long computations.
//!
//! A [`Cancel`] is a borrowed flag that long loops poll at coarse
//! granularity (per tile, per prefix, per iteration); once it is set they
//! stop early and the call returns [`Error::Cancelled`]. The Python
//! bindings set it when Ctrl-C arrives while the GIL is released.

use crate::error::Error;
use std::sync::atomic::{AtomicBool, Ordering};

/// A cancellation flag, or none.
#[derive(Debug, Clone, Copy)]
pub struct Cancel<'a>(Option<&'a AtomicBool>);

impl<'a> Cancel<'a> {
    /// Never cancelled.
    pub const NEVER: Cancel<'static> = Cancel(None);

    /// Cancelled once `flag` is set.
    pub fn new(flag: &'a AtomicBool) -> Self {
        Cancel(Some(flag))
    }

    /// Whether cancellation was asked for.
    #[inline]
    pub fn is_set(&self) -> bool {
        self.0.is_some_and(|f| f.load(Ordering::Relaxed))
    }

    /// `Err(Error::Cancelled)` once cancellation was asked for.
    ///
    /// # Errors
    /// [`Error::Cancelled`].
    #[inline]
    pub fn check(&self) -> Result<(), Error> {
        if self.is_set() {
            Err(Error::Cancelled)
        } else {
            Ok(())
        }
    }
}
