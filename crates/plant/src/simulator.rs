//! The simulated rig: eqs (1)–(2) advanced one control period at a time with the motor
//! torque held (zero-order hold), the optional effects of [`PlantEffects`], and the
//! sensor model producing the controller's measurement at every sample.
//!
//! One period [kT, (k+1)T]: clip τm(k) to the torque limits (if saturation is on),
//! integrate with τm held by [`Integrator::Rk4Auto`] (the default: as many RK4 steps
//! as the plant's fastest rate needs, one on the smooth rig), [`Integrator::Rk4`]
//! (`substeps` equal steps) or the adaptive [`Integrator::Dopri5`] reference, then
//! sample the sensors at (k+1)T. Time is k·T from the step count, never accumulated.

use fjr_robots::RigidDynamics;
use nalgebra::{SMatrix, SVector};
use serde::Deserialize;

use crate::effects::{torque_limits, PlantEffects};
use crate::error::{nonnegative, positive, PlantError};
use crate::integrate::{dopri5, integrate_fixed, Dopri5Options, IntegrateError};
use crate::model::FlexibleJointModel;
use fjr_core::JointState;
use crate::sensor::{SensorReading, Sensors};
use crate::stops::HardStops;

/// How each control period is integrated.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum Integrator {
    /// Classical RK4 with `substeps` equal steps per period (0 is taken as 1).
    Rk4 {
        /// Steps per control period.
        substeps: usize,
    },
    /// Classical RK4 with, in each period, the fewest equal steps h such that
    /// h · λ̄ ≤ `h_lambda`, λ̄ the plant's fastest rate at the period's start
    /// ([`crate::FlexibleJointModel::fastest_rate`], with the hard stops' stiffness
    /// when a link may reach one within the period; its bound on λmax(M⁻¹) refreshed
    /// every [`MASS_BOUND_REFRESH`] periods): one step on the smooth rig, more
    /// where Coulomb friction's steep tanh or a stop contact needs them.
    Rk4Auto {
        /// The largest h·λ̄ (RK4 is stable to 2.78; accurate well below 1).
        h_lambda: f64,
    },
    /// Adaptive Dormand–Prince 5(4) to the given tolerances (the reference).
    Dopri5 {
        /// Relative tolerance.
        rtol: f64,
        /// Absolute tolerance.
        atol: f64,
    },
}

/// The most steps [`Integrator::Rk4Auto`] takes in one period.
pub const MAX_AUTO_SUBSTEPS: usize = 1000;
/// [`Integrator::Rk4Auto`] refreshes its bound on λmax(M⁻¹) every this many periods
/// (M changes by a few per cent at most in 10 ms of motion; the h·λ̄ margin covers it).
pub const MASS_BOUND_REFRESH: u64 = 10;

impl Default for Integrator {
    /// RK4 with h · λ̄ ≤ 1 (see [`Integrator::Rk4Auto`]): on the rig one step per 1 ms
    /// period (4e-10 from the DP45 reference over 3 s), six with Coulomb friction (1e-7).
    fn default() -> Self {
        Self::Rk4Auto { h_lambda: 1.0 }
    }
}

/// Everything about a simulation except the robot: period, integrator, effects.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SimulatorConfig {
    /// Control (sample) period T \[s\]; default 1 ms (docs/equations.md §3).
    pub period: f64,
    /// Integrator; default [`Integrator::Rk4Auto`] with h·λ̄ ≤ 1.
    pub integrator: Integrator,
    /// Optional effects; default none.
    pub effects: PlantEffects,
}

impl Default for SimulatorConfig {
    fn default() -> Self {
        Self { period: 1e-3, integrator: Integrator::default(), effects: PlantEffects::default() }
    }
}

/// The simulated flexible-joint robot: state, effects and sensors.
#[derive(Clone, Debug)]
pub struct Simulator<R, const N: usize, const P: usize> {
    model: FlexibleJointModel<R, N, P>,
    integrator: Integrator,
    period: f64,
    saturation: Option<SVector<f64, N>>,
    stops: Option<HardStops<N>>,
    sensors: Sensors<N>,
    state: JointState<N>,
    steps: u64,
    reading: SensorReading<N>,
    /// λ̄ = trace(M⁻¹) for [`Integrator::Rk4Auto`] and the step it was computed at.
    mass_bound: Option<(u64, f64)>,
}

impl<R: RigidDynamics<N, P>, const N: usize, const P: usize> Simulator<R, N, P> {
    /// A simulator at t = 0 in state `initial`, with the first reading taken.
    /// The effects' Coulomb friction, when configured, replaces the model's.
    pub fn new(
        model: FlexibleJointModel<R, N, P>,
        initial: JointState<N>,
        config: &SimulatorConfig,
    ) -> Result<Self, PlantError> {
        let period = positive("period", config.period)?;
        match config.integrator {
            Integrator::Dopri5 { rtol, atol } => {
                nonnegative("dopri5 rtol", rtol)?;
                nonnegative("dopri5 atol", atol)?;
                positive("dopri5 rtol + atol", rtol + atol)?;
            }
            Integrator::Rk4Auto { h_lambda } => {
                positive("rk4_auto h_lambda", h_lambda)?;
            }
            Integrator::Rk4 { .. } => {}
        }
        if !initial.is_finite() {
            return Err(PlantError::NonFiniteState { t: 0.0 });
        }
        let fx = &config.effects;
        let model = match &fx.coulomb {
            Some(c) => model.with_coulomb(c.resolve()?),
            None => model,
        };
        let saturation = fx.saturation.as_ref().map(torque_limits).transpose()?;
        let stops = fx.joint_limits.as_ref().map(HardStops::new).transpose()?;
        let mut sensors = Sensors::new::<R, P>(fx.quantization.as_ref(), fx.noise.as_ref(), fx.sensing, period)?;
        let switches = stops.map_or([false; N], |s| s.switches(&initial.ql));
        let reading = sensors.read(0.0, &initial, switches);
        Ok(Self {
            model,
            integrator: config.integrator,
            period,
            saturation,
            stops,
            sensors,
            state: initial,
            steps: 0,
            reading,
            mass_bound: None,
        })
    }

    /// The current time k·T \[s\].
    pub fn time(&self) -> f64 {
        self.steps as f64 * self.period
    }

    /// The control period T \[s\].
    pub fn period(&self) -> f64 {
        self.period
    }

    /// The true state.
    pub fn state(&self) -> &JointState<N> {
        &self.state
    }

    /// The model (with the Coulomb friction in effect).
    pub fn model(&self) -> &FlexibleJointModel<R, N, P> {
        &self.model
    }

    /// The hard stops, if joint limits are on.
    pub fn stops(&self) -> Option<&HardStops<N>> {
        self.stops.as_ref()
    }

    /// The reading taken at the current time (what a controller gets at this sample).
    pub fn reading(&self) -> &SensorReading<N> {
        &self.reading
    }

    /// The torque the motors apply for a command: clipped to ±limit if saturation is on.
    pub fn applied_torque(&self, tau: &SVector<f64, N>) -> SVector<f64, N> {
        match &self.saturation {
            Some(limit) => tau.zip_map(limit, |t, l| t.clamp(-l, l)),
            None => *tau,
        }
    }

    /// The RK4 steps [`Integrator::Rk4Auto`] takes from the current state with M's
    /// bound taken now: ⌈T λ̄ / h_lambda⌉, at least 1 and at most [`MAX_AUTO_SUBSTEPS`].
    /// `None` when M is not positive definite.
    pub fn auto_substeps(&self, h_lambda: f64) -> Option<usize> {
        Some(self.substeps_for(h_lambda, self.model.inverse_mass_bound(&self.state.ql)?))
    }

    /// ⌈T λ̄ / h_lambda⌉ with λmax(M⁻¹) ≤ `inverse_mass_bound` and the stops' contact
    /// terms from the current state.
    fn substeps_for(&self, h_lambda: f64, inverse_mass_bound: f64) -> usize {
        let s = &self.state;
        let reach = s.qld.abs() * self.period;
        let (stiffness, damping) = self.stops.map_or((0.0, 0.0), |st| st.contact(&s.ql, &reach));
        let rate = self.model.fastest_rate(inverse_mass_bound, stiffness, damping);
        let steps = (self.period * rate / h_lambda).ceil();
        if steps.is_finite() {
            (steps as usize).clamp(1, MAX_AUTO_SUBSTEPS)
        } else {
            MAX_AUTO_SUBSTEPS
        }
    }

    /// Advances one period with the command `tau` held, takes the next reading, and
    /// returns the applied torque. On error the state and time are unchanged.
    pub fn step(&mut self, tau: &SVector<f64, N>) -> Result<SVector<f64, N>, PlantError> {
        let t0 = self.time();
        if !tau.iter().all(|x| x.is_finite()) {
            return Err(PlantError::NonFiniteTorque { t: t0 });
        }
        let applied = self.applied_torque(tau);
        let t1 = (self.steps + 1) as f64 * self.period;
        let (model, stops) = (&self.model, self.stops);
        let mut indefinite = None;
        let mut rhs = |_t: f64, x: &SMatrix<f64, N, 4>| {
            let s = JointState::from_columns(x);
            let external = stops.map_or_else(SVector::zeros, |st| st.torque(&s.ql, &s.qld));
            match model.accelerations(&s, &applied, &external) {
                Ok(a) => SMatrix::from_columns(&[s.qld, a.qldd, s.qmd, a.qmdd]),
                Err(e) => {
                    indefinite.get_or_insert(e.ql);
                    SMatrix::repeat(f64::NAN)
                }
            }
        };
        let x0 = self.state.columns();
        let result = match self.integrator {
            Integrator::Rk4 { substeps } => Ok(integrate_fixed(&mut rhs, t0, x0, t1, substeps)),
            Integrator::Rk4Auto { h_lambda } => {
                let fresh = self.mass_bound.filter(|&(at, _)| self.steps - at < MASS_BOUND_REFRESH);
                let bound = match fresh {
                    Some((_, bound)) => bound,
                    None => {
                        let bound = model.inverse_mass_bound(&self.state.ql).ok_or_else(|| {
                            PlantError::MassMatrixNotPositiveDefinite { t: t0, ql: self.state.ql.iter().copied().collect() }
                        })?;
                        self.mass_bound = Some((self.steps, bound));
                        bound
                    }
                };
                Ok(integrate_fixed(&mut rhs, t0, x0, t1, self.substeps_for(h_lambda, bound)))
            }
            Integrator::Dopri5 { rtol, atol } => {
                let opts = Dopri5Options { rtol, atol, ..Dopri5Options::default() };
                dopri5(&mut rhs, t0, x0, t1, &opts).map(|(x, _)| x)
            }
        };
        if let Some(ql) = indefinite {
            return Err(PlantError::MassMatrixNotPositiveDefinite { t: t0, ql: ql.iter().copied().collect() });
        }
        let next = match result {
            Ok(x) => JointState::from_columns(&x),
            Err(IntegrateError::NonFinite { .. }) => return Err(PlantError::NonFiniteState { t: t0 }),
            Err(e) => return Err(e.into()),
        };
        if !next.is_finite() {
            return Err(PlantError::NonFiniteState { t: t0 });
        }
        self.state = next;
        self.steps += 1;
        let switches = self.stops.map_or([false; N], |s| s.switches(&next.ql));
        self.reading = self.sensors.read(t1, &next, switches);
        Ok(applied)
    }
}
