//! A PD-on-motor test controller with constant gravity compensation (Tomei 1991):
//! τm = g_d + Kp (q_ld + K⁻¹g_d − q_m) + Kd (q̇_ld − q̇_m), with g_d = g(q_d) for a
//! setpoint q_d (zero on the horizontal rig). At a setpoint its equilibrium is
//! q_l = q_d, q_m = q_d + K⁻¹ g_d. Shared by the tests and the benchmark.

use fjr_controller::{Controller, Fault, Jet, Measurement};
use nalgebra::SVector;

/// PD on the rotor positions with a constant bias.
#[derive(Clone, Debug)]
pub struct PdMotor<const N: usize> {
    /// Proportional gains.
    pub kp: SVector<f64, N>,
    /// Derivative gains.
    pub kd: SVector<f64, N>,
    /// Feed-forward torque g_d.
    pub bias_torque: SVector<f64, N>,
    /// Rotor-position offset K⁻¹ g_d.
    pub bias_position: SVector<f64, N>,
    fault: Option<Fault>,
}

impl<const N: usize> PdMotor<N> {
    /// Gains `kp`, `kd` on every joint, no gravity compensation.
    pub fn new(kp: f64, kd: f64) -> Self {
        Self {
            kp: SVector::repeat(kp),
            kd: SVector::repeat(kd),
            bias_torque: SVector::zeros(),
            bias_position: SVector::zeros(),
            fault: None,
        }
    }
}

impl<const N: usize> Controller<N> for PdMotor<N> {
    fn name(&self) -> &'static str {
        "PD-motor"
    }

    fn step(&mut self, m: &Measurement<N>, r: &Jet<SVector<f64, N>, 5>) -> SVector<f64, N> {
        if !m.is_finite() {
            self.fault.get_or_insert(Fault::NonFiniteMeasurement);
        }
        if self.fault.is_some() {
            return SVector::zeros();
        }
        self.bias_torque
            + self.kp.component_mul(&(r[0] + self.bias_position - m.state.qm))
            + self.kd.component_mul(&(r[1] - m.state.qmd))
    }

    fn fault(&self) -> Option<Fault> {
        self.fault
    }

    fn reset(&mut self) {
        self.fault = None;
    }
}
