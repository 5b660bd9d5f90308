//! The output dynamics (49)–(50) of the NAC and V1 of (51), on a synthetic plant for
//! which an ideal W exists exactly.
//!
//! The synthetic plant is (37) with F replaced by F(t) = Wᵀ tanh(Vᵀ x̄(t)), x̄(t) a
//! bounded exogenous input with a constant last entry 1 (as x̄f): Jβ2⁻¹ẏ = F − τm.
//! With τm of (38) and Ŵ̇ of (39) this is exactly (49)–(50) with ε ≡ 0 and
//! W̃ = W − Ŵ. Re-derived (the printed steps after (51) lose W in
//! "Tr(W̃ᵀ(W − Ŵ))" and square (‖W̃‖ − ‖W‖) instead of (‖W̃‖ − ‖W‖/2)):
//!
//! V̇1 = −yᵀαKp0y − yᵀαΔ sign(y) + yᵀαε + κ‖y‖ Tr(W̃ᵀŴ),
//! Tr(W̃ᵀŴ) = ⟨W̃, W⟩ − ‖W̃‖²_F ≤ ‖W‖²_F/4 − (‖W̃‖_F − ‖W‖_F/2)².

use fjr_controller::NacGains;
use nalgebra::{SMatrix, SVector};

/// Network inputs 6n + 1 for n = 2.
pub const INPUTS: usize = 13;
/// Neurons (Sec. 5.1).
pub const NEURONS: usize = 10;

type V2d = SVector<f64, 2>;
/// Output weights, L × n.
pub type Weights = SMatrix<f64, NEURONS, 2>;

/// sign of (38), componentwise: 1, 0 or −1.
pub fn sign(y: &V2d) -> V2d {
    y.map(|v| if v > 0.0 { 1.0 } else if v < 0.0 { -1.0 } else { 0.0 })
}

/// The synthetic output loop: NAC gains, J, the ideal W and constant V.
#[derive(Debug, Clone, Copy)]
pub struct OutputLoop {
    /// α, Δ, κ, N, Kp0, β2.
    pub gains: NacGains<2, 7, NEURONS>,
    /// Diagonal of J.
    pub j: V2d,
    /// The ideal W (exact: ε ≡ 0).
    pub ideal: Weights,
    /// The constant input weights V.
    pub v: SMatrix<f64, INPUTS, NEURONS>,
}

/// (y, Ŵ).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OutputState {
    /// The output y.
    pub y: V2d,
    /// The estimate Ŵ.
    pub w: Weights,
}

/// What V1 did along a synthetic run ([`OutputLoop::simulate`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SyntheticRun {
    /// V1 at the start and at the end.
    pub v1_first_last: (f64, f64),
    /// The largest increase of V1 over one step.
    pub worst_increase: f64,
    /// The largest closed-form V̇1 at a step.
    pub worst_rate: f64,
    /// ‖y‖ at the start, half-way and at the end.
    pub y_norms: (f64, f64, f64),
}

impl OutputLoop {
    /// The paper's gains and J (Sec. 5.1), an ideal W of Frobenius norm `norm` (normal
    /// entries, seed 7, rescaled) and V uniform on (−1, 1) (seed 3).
    pub fn example(norm: f64) -> Self {
        use fjr_controller::{RandomWeights, WeightDistribution};
        let raw: Weights = RandomWeights { seed: 7, distribution: WeightDistribution::Normal, scale: 1.0 }.draw();
        Self {
            gains: NacGains::paper_rig(),
            j: crate::rig::flexible().j,
            ideal: raw * (norm / raw.norm()),
            v: RandomWeights { seed: 3, distribution: WeightDistribution::Uniform, scale: 1.0 }.draw(),
        }
    }

    /// Integrates (49)–(50) (RK4, step h, `steps` steps) from `x0` and records V1.
    pub fn simulate(&self, x0: &OutputState, h: f64, steps: usize) -> SyntheticRun {
        let mut x = *x0;
        let v0 = self.v1(&x);
        let (mut prev, mut worst_increase, mut worst_rate, mut y_half) = (v0, f64::NEG_INFINITY, f64::NEG_INFINITY, f64::NAN);
        for k in 0..steps {
            if k == steps / 2 {
                y_half = x.y.norm();
            }
            worst_rate = worst_rate.max(self.v1_rate(&x));
            x = self.step(k as f64 * h, &x, h);
            let v = self.v1(&x);
            worst_increase = worst_increase.max(v - prev);
            prev = v;
        }
        SyntheticRun { v1_first_last: (v0, prev), worst_increase, worst_rate, y_norms: (x0.y.norm(), y_half, x.y.norm()) }
    }

    /// The exogenous network input x̄(t): sinusoids of amplitude 1 and a constant 1.
    pub fn input(t: f64) -> SVector<f64, INPUTS> {
        SVector::from_fn(|i, _| if i + 1 == INPUTS { 1.0 } else { (0.7 * (i + 1) as f64 * t + i as f64).sin() })
    }

    /// σ = tanh(Vᵀ x̄(t)).
    pub fn sigma(&self, t: f64) -> SVector<f64, NEURONS> {
        (self.v.transpose() * Self::input(t)).map(f64::tanh)
    }

    fn jb(&self) -> V2d {
        self.j.component_div(&self.gains.output.beta2.diagonal())
    }

    /// (ẏ, Ŵ̇) of the plant Jβ2⁻¹ẏ = Wᵀσ − τm under (38) as read (Kp0 on y) and (39).
    pub fn rate(&self, t: f64, x: &OutputState) -> OutputState {
        let g = &self.gains;
        let s = self.sigma(t);
        let tau = x.w.transpose() * s + g.output.kp0 * x.y + g.delta * sign(&x.y);
        let y_rate = (self.ideal.transpose() * s - tau).component_div(&self.jb());
        let w_rate = SMatrix::<f64, NEURONS, NEURONS>::from_diagonal(&g.n)
            * (s * (g.alpha * x.y).transpose() - x.w * (g.kappa * x.y.norm()));
        OutputState { y: y_rate, w: w_rate }
    }

    /// The right side of (49): W̃ᵀσ − Kp0y − Δ sign(y), divided by Jβ2⁻¹.
    pub fn rate_eq49(&self, t: f64, x: &OutputState) -> V2d {
        let g = &self.gains;
        ((self.ideal - x.w).transpose() * self.sigma(t) - g.output.kp0 * x.y - g.delta * sign(&x.y))
            .component_div(&self.jb())
    }

    /// V1 of (51).
    pub fn v1(&self, x: &OutputState) -> f64 {
        let wt = self.ideal - x.w;
        let a = self.gains.alpha.diagonal().component_mul(&self.jb());
        0.5 * x.y.dot(&a.component_mul(&x.y))
            + 0.5 * (0..NEURONS).map(|l| wt.row(l).norm_squared() / self.gains.n[l]).sum::<f64>()
    }

    /// The re-derived V̇1 (module docs) with ε ≡ 0.
    pub fn v1_rate(&self, x: &OutputState) -> f64 {
        self.v1_rate_with_error(x, &V2d::zeros())
    }

    /// The re-derived V̇1 (module docs) with the approximation error ε of (49).
    pub fn v1_rate_with_error(&self, x: &OutputState, epsilon: &V2d) -> f64 {
        let g = &self.gains;
        let wt = self.ideal - x.w;
        -x.y.dot(&(g.alpha * g.output.kp0 * x.y)) - x.y.dot(&(g.alpha * g.delta * sign(&x.y)))
            + x.y.dot(&(g.alpha * epsilon))
            + g.kappa * x.y.norm() * wt.dot(&x.w)
    }

    /// The upper bound on V̇1 as printed after (51) (ε ≡ 0):
    /// −λmax{α}λmax{Kp0}‖y‖² − κ‖y‖(‖W̃‖_F − ‖W‖_F)²
    /// − (λmax{α}λmax{Δ} − κ‖W‖_F²/4)‖y‖ — not an upper bound
    /// (`MISPRINTS.md`, "After (51)").
    pub fn v1_rate_bound_printed(&self, x: &OutputState) -> f64 {
        let g = &self.gains;
        let a_max = g.alpha.diagonal().max();
        let (w, wt, y) = (self.ideal.norm(), (self.ideal - x.w).norm(), x.y.norm());
        -a_max * g.output.kp0.diagonal().max() * y * y
            - g.kappa * y * (wt - w).powi(2)
            - (a_max * g.delta.diagonal().max() - g.kappa * w * w / 4.0) * y
    }

    /// The re-derived upper bound on V̇1 given ‖ε‖ ≤ `epsilon` (module docs of
    /// [`crate::conditions`]): −λmin{α}λmin{Kp0}‖y‖² − κ‖y‖(‖W̃‖_F − ‖W‖_F/2)²
    /// − (λmin{α}λmin{Δ} − λmax{α}ε − κ‖W‖_F²/4)‖y‖.
    pub fn v1_rate_bound(&self, x: &OutputState, epsilon: f64) -> f64 {
        let g = &self.gains;
        let (a_min, a_max) = (g.alpha.diagonal().min(), g.alpha.diagonal().max());
        let (w, wt, y) = (self.ideal.norm(), (self.ideal - x.w).norm(), x.y.norm());
        -a_min * g.output.kp0.diagonal().min() * y * y
            - g.kappa * y * (wt - w / 2.0).powi(2)
            - (a_min * g.delta.diagonal().min() - a_max * epsilon - g.kappa * w * w / 4.0) * y
    }

    /// One RK4 step of size h.
    pub fn step(&self, t: f64, x: &OutputState, h: f64) -> OutputState {
        let add = |a: &OutputState, b: &OutputState, s: f64| OutputState { y: a.y + b.y * s, w: a.w + b.w * s };
        let k1 = self.rate(t, x);
        let k2 = self.rate(t + h / 2.0, &add(x, &k1, h / 2.0));
        let k3 = self.rate(t + h / 2.0, &add(x, &k2, h / 2.0));
        let k4 = self.rate(t + h, &add(x, &k3, h));
        let sum = OutputState { y: k1.y + k2.y * 2.0 + k3.y * 2.0 + k4.y, w: k1.w + k2.w * 2.0 + k3.w * 2.0 + k4.w };
        add(x, &sum, h / 6.0)
    }
}
