//! The unit d-ball: its projected (Radon) marginal and a volume-preserving
//! map onto the cube.
//!
//! Every 1D projection of the uniform measure on the unit d-ball has the
//! density `p(t) ∝ (1 − t²)^((d−1)/2)` on [−1, 1]; with t = sin φ its CDF is
//! `∫_{−π/2}^{asin t} cos^d φ dφ`, normalised, computed here by the exact
//! reduction formula for ∫ cos^k.
//!
//! The ball → cube map is the generalised Shirley–Chiu map of Paulin et al.
//! 2020 (§ 5.2): the d-ball goes to the cylinder B^{d−1} × [−1, 1] by a
//! radial map that sends the caps `|y| ≥ γ_d |x|` and the band around the
//! equator to the cylinder's ends and side with constant Jacobian, and the
//! B^{d−1} factor recurses; in 2D it is the inverse concentric map. γ_d
//! balances the two regions' volumes. The output lies in [−1, 1]^d with a
//! constant Jacobian 2^d / V_d, so uniform in the ball maps to uniform in
//! the cube.

/// `∫_a^b sin^k t dt` by the reduction formula.
pub fn integrate_sin_power(a: f64, b: f64, k: u32) -> f64 {
    // I_k(t) = −sin^{k−1} t cos t / k + (k−1)/k I_{k−2}(t).
    fn prim(t: f64, k: u32) -> f64 {
        match k {
            0 => t,
            1 => -t.cos(),
            _ => {
                let kf = f64::from(k);
                -t.sin().powi(k as i32 - 1) * t.cos() / kf + (kf - 1.0) / kf * prim(t, k - 2)
            }
        }
    }
    prim(b, k) - prim(a, k)
}

/// `∫_a^b cos^k t dt` by the reduction formula.
pub fn integrate_cos_power(a: f64, b: f64, k: u32) -> f64 {
    fn prim(t: f64, k: u32) -> f64 {
        match k {
            0 => t,
            1 => t.sin(),
            _ => {
                let kf = f64::from(k);
                t.cos().powi(k as i32 - 1) * t.sin() / kf + (kf - 1.0) / kf * prim(t, k - 2)
            }
        }
    }
    prim(b, k) - prim(a, k)
}

/// The projected marginal of the uniform d-ball.
#[derive(Debug, Clone, Copy)]
pub struct BallMarginal {
    d: u32,
    total: f64,
}

impl BallMarginal {
    /// For dimension d ≥ 1.
    pub fn new(d: usize) -> Self {
        let d = d as u32;
        let h = std::f64::consts::FRAC_PI_2;
        BallMarginal {
            d,
            total: integrate_cos_power(-h, h, d),
        }
    }

    /// The density at t.
    pub fn pdf(&self, t: f64) -> f64 {
        if t.abs() >= 1.0 {
            return 0.0;
        }
        (1.0 - t * t).powf((f64::from(self.d) - 1.0) / 2.0) / self.total
    }

    /// The CDF at t.
    pub fn cdf(&self, t: f64) -> f64 {
        if t <= -1.0 {
            return 0.0;
        }
        if t >= 1.0 {
            return 1.0;
        }
        let h = std::f64::consts::FRAC_PI_2;
        (integrate_cos_power(-h, t.asin(), self.d) / self.total).clamp(0.0, 1.0)
    }

    /// The quantile F⁻¹(u) by safeguarded Newton (bisection fallback) to 1e-15.
    pub fn quantile(&self, u: f64) -> f64 {
        if u <= 0.0 {
            return -1.0;
        }
        if u >= 1.0 {
            return 1.0;
        }
        let (mut lo, mut hi) = (-1.0f64, 1.0f64);
        let mut t = 0.0;
        for _ in 0..200 {
            let f = self.cdf(t) - u;
            if f > 0.0 {
                hi = t;
            } else {
                lo = t;
            }
            let p = self.pdf(t);
            let mut next = if p > 0.0 { t - f / p } else { f64::NAN };
            if !(next > lo && next < hi) {
                next = 0.5 * (lo + hi);
            }
            if (next - t).abs() < 1e-15 || hi - lo < 1e-15 {
                return next;
            }
            t = next;
        }
        t
    }

    /// `∫_a^b t p(t) dt` (closed form: −(1 − t²)^((d+1)/2) / ((d+1) total)).
    pub fn first_moment(&self, a: f64, b: f64) -> f64 {
        let e = (f64::from(self.d) + 1.0) / 2.0;
        let g = |t: f64| -(1.0 - t * t).max(0.0).powf(e) / ((f64::from(self.d) + 1.0) * self.total);
        g(b) - g(a)
    }
}

/// The constants (γ, τ, ρ) of the ball → cylinder step in dimension `dim` ≥ 2.
fn cylinder_constants(dim: usize) -> (f64, f64, f64) {
    let k = dim as u32 - 1; // dimension of the x part
    let left = |g: f64| f64::from(k) * integrate_sin_power(0.0, (1.0 / g).atan(), k - 1);
    let right = |g: f64| integrate_cos_power(0.0, g.atan(), k - 1);
    let (mut lo, mut hi) = (1e-3f64, 1.0f64);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if left(mid) - right(mid) < 0.0 {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    let gamma = 0.5 * (lo + hi);
    let tau = left(gamma).powf(1.0 / f64::from(k));
    let rho = right(gamma);
    (gamma, tau, rho)
}

/// Precomputed constants of the ball → cube map up to a dimension.
#[derive(Debug, Clone)]
pub struct BallToCube {
    /// `consts[d]` for the d-ball (d ≥ 2).
    consts: Vec<(f64, f64, f64)>,
}

impl BallToCube {
    /// For balls of dimension up to `dim`.
    pub fn new(dim: usize) -> Self {
        let mut consts = vec![(1.0, 1.0, 1.0); dim.max(2) + 1];
        for (d, c) in consts.iter_mut().enumerate().skip(2) {
            *c = cylinder_constants(d);
        }
        BallToCube { consts }
    }

    /// Maps `p` (in the unit ball) in place to [−1, 1]^d.
    pub fn map(&self, p: &mut [f64]) {
        let d = p.len();
        if d < 2 {
            return;
        }
        let (gamma, tau, rho) = self.consts[d];
        let k = d - 1;
        let xn2: f64 = p[..k].iter().map(|v| v * v).sum();
        let y = p[k].abs();
        let sign = if p[k] < 0.0 { -1.0 } else { 1.0 };
        let r = (xn2 + y * y).sqrt();
        if r < 1e-300 {
            return;
        }
        let xn = xn2.sqrt();
        let (g, h) = if y >= gamma * xn {
            // Cap: the radius becomes the height; x is scaled.
            let g = if xn < 1e-300 {
                0.0
            } else {
                let phi = (xn / y).atan();
                (r / xn)
                    * (k as f64 * integrate_sin_power(0.0, phi, k as u32 - 1)).powf(1.0 / k as f64)
                    / tau
            };
            (g, r)
        } else {
            // Band: the radius becomes the horizontal radius.
            let psi = (y / xn).atan();
            (
                r / xn,
                r * integrate_cos_power(0.0, psi, k as u32 - 1) / rho,
            )
        };
        for v in &mut p[..k] {
            *v *= g;
        }
        p[k] = sign * h;
        self.map(&mut p[..k]);
    }
}
