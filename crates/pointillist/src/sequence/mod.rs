//! Sequences: samplers with random access (point i does not depend on n).

pub mod adapters;
pub mod digital_net_b2;
pub mod digital_net_base_b;
pub mod faure;
pub mod halton;
pub mod kronecker;
pub mod niederreiter;
pub mod select;
pub mod sobol;

pub use adapters::Rotated;
pub use digital_net_b2::{columns_from_bits, DigitalNetB2, Order};
pub use digital_net_base_b::{is_prime, primes, DigitalNetBaseB};
pub use faure::{digital_net, faure, faure_base};
pub use halton::{halton, van_der_corput, HALTON_MAX_DIM};
pub use kronecker::Kronecker;
pub use niederreiter::{niederreiter, NIEDERREITER_MAX_DIM};
pub use sobol::{sobol, sobol_columns, SOBOL_MAX_DIM};
