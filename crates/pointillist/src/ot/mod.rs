//! Optimal-transport sampling: sliced OT in the ball and the cube, and the
//! sliced Wasserstein metrics that measure it.

pub mod ball;
pub mod bsp;
pub mod cube;
pub mod hyperbolic;
pub mod sliced;
pub mod sphere;
pub mod sphere_metrics;
pub mod sw;

pub use bsp::{bsp_matching, BspOptions, Matching};
pub use cube::{CubeSot, CubeTarget, Projection};
pub use hyperbolic::{HyperbolicSot, HyperbolicTarget};
pub use sliced::{SlicedOt, SotOutput, SotTarget};
pub use sphere::{Aggregate, SphereSot, SphereTarget};
