//! Fixed-step RK4 and error-controlled Dormand–Prince 5(4) on preallocated buffers: no
//! allocation per step, so the ideal engine runs millions of ticks per second.

/// Scratch vectors for the integrators: one per state dimension, reused every step.
#[derive(Clone, Debug)]
pub struct Workspace {
    k: [Vec<f64>; 7],
    tmp: Vec<f64>,
    y_new: Vec<f64>,
    pub(crate) accepted: u64,
    pub(crate) rejected: u64,
}

// Dormand–Prince 5(4) tableau (Hairer, Nørsett & Wanner, Solving ODEs I, table II.5.2).
const A21: f64 = 1.0 / 5.0;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
const B1: f64 = 35.0 / 384.0;
const B3: f64 = 500.0 / 1113.0;
const B4: f64 = 125.0 / 192.0;
const B5: f64 = -2187.0 / 6784.0;
const B6: f64 = 11.0 / 84.0;
// Error weights: 5th-order minus embedded 4th-order solution.
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;

/// Steps per control period after which the continuous integrator gives up (stiff or singular).
const MAX_STEPS_PER_SPAN: u32 = 1_000_000;

impl Workspace {
    /// Buffers for a state of `dim` values.
    #[must_use]
    pub fn new(dim: usize) -> Self {
        Self {
            k: std::array::from_fn(|_| vec![0.0; dim]),
            tmp: vec![0.0; dim],
            y_new: vec![0.0; dim],
            accepted: 0,
            rejected: 0,
        }
    }

    /// One classical RK4 step of size `h` for an autonomous right-hand side.
    pub fn rk4(&mut self, y: &mut [f64], h: f64, mut f: impl FnMut(&[f64], &mut [f64])) {
        let [k1, k2, k3, k4, ..] = &mut self.k;
        let tmp = &mut self.tmp;
        f(y, k1);
        for i in 0..y.len() {
            tmp[i] = y[i] + 0.5 * h * k1[i];
        }
        f(tmp, k2);
        for i in 0..y.len() {
            tmp[i] = y[i] + 0.5 * h * k2[i];
        }
        f(tmp, k3);
        for i in 0..y.len() {
            tmp[i] = y[i] + h * k3[i];
        }
        f(tmp, k4);
        for i in 0..y.len() {
            y[i] += h / 6.0 * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i]);
        }
    }

    /// Integrates `y` over exactly `span` with error control; returns the proposed next step.
    pub(crate) fn dopri45(
        &mut self,
        y: &mut [f64],
        span: f64,
        h_start: f64,
        rtol: f64,
        atol: f64,
        f: &mut dyn FnMut(&[f64], &mut [f64]),
    ) -> Result<f64, String> {
        let n = y.len();
        let mut t = 0.0;
        let mut h = h_start.min(span);
        let mut h_proposed = h;
        f(y, &mut self.k[0]);
        for _ in 0..MAX_STEPS_PER_SPAN {
            let remaining = span - t;
            if remaining <= span * 1e-12 {
                return Ok(h_proposed);
            }
            let last = h >= remaining;
            let hs = if last { remaining } else { h };
            let [k1, k2, k3, k4, k5, k6, k7] = &mut self.k;
            let (tmp, y_new) = (&mut self.tmp, &mut self.y_new);
            for i in 0..n {
                tmp[i] = y[i] + hs * A21 * k1[i];
            }
            f(tmp, k2);
            for i in 0..n {
                tmp[i] = y[i] + hs * (A31 * k1[i] + A32 * k2[i]);
            }
            f(tmp, k3);
            for i in 0..n {
                tmp[i] = y[i] + hs * (A41 * k1[i] + A42 * k2[i] + A43 * k3[i]);
            }
            f(tmp, k4);
            for i in 0..n {
                tmp[i] = y[i] + hs * (A51 * k1[i] + A52 * k2[i] + A53 * k3[i] + A54 * k4[i]);
            }
            f(tmp, k5);
            for i in 0..n {
                tmp[i] = y[i]
                    + hs * (A61 * k1[i] + A62 * k2[i] + A63 * k3[i] + A64 * k4[i] + A65 * k5[i]);
            }
            f(tmp, k6);
            for i in 0..n {
                y_new[i] =
                    y[i] + hs * (B1 * k1[i] + B3 * k3[i] + B4 * k4[i] + B5 * k5[i] + B6 * k6[i]);
            }
            f(y_new, k7);
            let mut err2 = 0.0;
            for i in 0..n {
                let e = hs
                    * (E1 * k1[i] + E3 * k3[i] + E4 * k4[i] + E5 * k5[i] + E6 * k6[i] + E7 * k7[i]);
                let scale = atol + rtol * y[i].abs().max(y_new[i].abs());
                err2 += (e / scale) * (e / scale);
            }
            let err = (err2 / n as f64).sqrt();
            if !err.is_finite() {
                h = hs * 0.1;
                self.rejected += 1;
                if h < 1e-14 {
                    return Err("non-finite derivative".to_owned());
                }
                continue;
            }
            // Standard controller h·0.9·err^(−1/5), through exp/ln since powf is disallowed.
            let factor = if err == 0.0 {
                5.0
            } else {
                (0.9 * (-err.ln() / 5.0).exp()).clamp(0.2, 5.0)
            };
            if err <= 1.0 {
                t += hs;
                y.copy_from_slice(y_new);
                std::mem::swap(k1, k7); // first same as last
                self.accepted += 1;
                h_proposed = hs * factor;
                if !last {
                    h = h_proposed;
                }
            } else {
                self.rejected += 1;
                h = hs * factor.min(1.0);
                if h <= 1e-14 * span.max(1.0) {
                    return Err(format!("step size underflow (error estimate {err:.3e})"));
                }
            }
        }
        Err(format!(
            "more than {MAX_STEPS_PER_SPAN} steps in one control period"
        ))
    }
}
