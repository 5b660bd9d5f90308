//! The closed loop of the paper's experiment (Sec. 5.2): controller and simulated rig
//! at T = 1 ms for a fixed duration, logged per sample, with the figure of merit —
//! the RMS of q̃l = q_ld − q_l (eq (14)) over 20–50 s — and divergence detection.
//!
//! Per sample k = 0, 1, …, n (n = duration/T, so both ends are logged): read the
//! sensors, evaluate the reference jet at kT, step the controller, log, and (for
//! k < n) advance the plant one period with the command held. The run stops at the
//! first divergence — the controller's latched fault, the plant failing (non-finite
//! state or torque, indefinite M), or a position beyond the bound — and records its
//! time; it never panics and never yields a NaN summary.

use std::io::Write;
use std::path::Path;

use fjr_core::{Controller, Fault, ReferenceTrajectory};
use fjr_robots::RigidDynamics;
use nalgebra::SVector;
use serde::Deserialize;

use crate::error::{positive, PlantError};
use crate::simulator::Simulator;

/// Options of [`run_closed_loop`].
#[derive(Clone, Copy, Debug, PartialEq, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RunConfig {
    /// The RMS window [t0, t1] \[s\], both ends included; default [20, 50] (docs/equations.md §5).
    pub rms_window: [f64; 2],
    /// Divergence when any |q_l,i| or |q_m,i| exceeds this \[rad or m\]; default 100.
    pub position_bound: f64,
}

impl Default for RunConfig {
    fn default() -> Self {
        Self { rms_window: [20.0, 50.0], position_bound: 100.0 }
    }
}

/// One logged sample: the true state at t, the command computed from the reading at
/// t, the torque applied over [t, t + T], and the reference.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample<const N: usize> {
    /// Time \[s\].
    pub t: f64,
    /// True link positions.
    pub ql: SVector<f64, N>,
    /// True link velocities.
    pub qld: SVector<f64, N>,
    /// True rotor positions.
    pub qm: SVector<f64, N>,
    /// True rotor velocities.
    pub qmd: SVector<f64, N>,
    /// The controller's command τm.
    pub tau_commanded: SVector<f64, N>,
    /// The torque applied (after saturation, if on).
    pub tau: SVector<f64, N>,
    /// Reference position q_ld.
    pub reference: SVector<f64, N>,
    /// Reference velocity q̇_ld.
    pub reference_velocity: SVector<f64, N>,
    /// Limit switches.
    pub limit_switches: [bool; N],
}

/// Why a run stopped early.
#[derive(Clone, Debug, PartialEq)]
pub enum DivergenceCause {
    /// The controller latched a fault.
    ControllerFault(Fault),
    /// A link or rotor position left the bound.
    PositionBound {
        /// The joint (0-based).
        joint: usize,
        /// The offending position.
        value: f64,
    },
    /// The plant could not advance (non-finite state or torque, indefinite M, …).
    Plant(PlantError),
}

/// A divergence and when it was detected.
#[derive(Clone, Debug, PartialEq)]
pub struct Divergence {
    /// Time of the sample at which it was detected \[s\].
    pub t: f64,
    /// What happened.
    pub cause: DivergenceCause,
}

/// The log of one closed-loop run.
#[derive(Clone, Debug, PartialEq)]
pub struct RunLog<const N: usize> {
    /// The controller's name.
    pub controller: &'static str,
    /// The sample period T \[s\].
    pub period: f64,
    /// Samples 0..=n, or up to the divergence.
    pub samples: Vec<Sample<N>>,
    /// The divergence that stopped the run, if any.
    pub divergence: Option<Divergence>,
    /// The RMS window used \[s\].
    pub rms_window: [f64; 2],
    /// Per-joint RMS of q̃l = q_ld − q_l over the window: `None` when the run does not
    /// cover the whole window (it was shorter, or diverged before the window's end).
    pub rms: Option<SVector<f64, N>>,
}

/// Runs `controller` on `plant` along `trajectory` for `duration_s` seconds from the
/// plant's current state (the controller is not reset).
///
/// Errors only for unusable arguments (negative or non-finite duration, an empty or
/// non-finite window, a non-positive bound); a diverging run is an `Ok` log with
/// [`RunLog::divergence`] set.
pub fn run_closed_loop<R, C, T, const N: usize, const P: usize>(
    plant: &mut Simulator<R, N, P>,
    controller: &mut C,
    trajectory: &T,
    duration_s: f64,
    config: &RunConfig,
) -> Result<RunLog<N>, PlantError>
where
    R: RigidDynamics<N, P>,
    C: Controller<N>,
    T: ReferenceTrajectory<N>,
{
    if !(duration_s.is_finite() && duration_s >= 0.0) {
        return Err(PlantError::Invalid { what: "duration", reason: "must be finite and non-negative" });
    }
    let [w0, w1] = config.rms_window;
    if !(w0.is_finite() && w1.is_finite() && w0 <= w1) {
        return Err(PlantError::Invalid { what: "rms_window", reason: "need finite t0 <= t1" });
    }
    let bound = positive("position_bound", config.position_bound)?;
    let period = plant.period();
    let n = (duration_s / period).round() as usize;
    let mut samples = Vec::with_capacity(n + 1);
    let mut divergence = None;
    for k in 0..=n {
        let t = plant.time();
        let state = *plant.state();
        if let Some(cause) = out_of_bound(&state.ql, &state.qm, bound) {
            divergence = Some(Divergence { t, cause });
            break;
        }
        let reading = *plant.reading();
        let jet = trajectory.jet(t);
        let tau_commanded = controller.step(&reading.measurement, &jet);
        if let Some(fault) = controller.fault() {
            divergence = Some(Divergence { t, cause: DivergenceCause::ControllerFault(fault) });
            break;
        }
        let tau = if k < n {
            match plant.step(&tau_commanded) {
                Ok(applied) => applied,
                Err(e) => {
                    divergence = Some(Divergence { t, cause: DivergenceCause::Plant(e) });
                    break;
                }
            }
        } else {
            plant.applied_torque(&tau_commanded)
        };
        samples.push(Sample {
            t,
            ql: state.ql,
            qld: state.qld,
            qm: state.qm,
            qmd: state.qmd,
            tau_commanded,
            tau,
            reference: jet[0],
            reference_velocity: jet[1],
            limit_switches: reading.limit_switches,
        });
    }
    let rms = window_rms(&samples, divergence.is_none(), period, config.rms_window);
    Ok(RunLog { controller: controller.name(), period, samples, divergence, rms_window: config.rms_window, rms })
}

/// The first joint whose link or rotor position is non-finite or beyond `bound`.
fn out_of_bound<const N: usize>(
    ql: &SVector<f64, N>,
    qm: &SVector<f64, N>,
    bound: f64,
) -> Option<DivergenceCause> {
    (0..N).find_map(|i| {
        [ql[i], qm[i]]
            .into_iter()
            .find(|q| !q.is_finite() || q.abs() > bound)
            .map(|value| DivergenceCause::PositionBound { joint: i, value })
    })
}

/// The RMS of q_ld − q_l over the samples in [w0, w1], if they cover it: the run
/// completed (`complete`) or reached past w1, and the window holds a sample.
fn window_rms<const N: usize>(
    samples: &[Sample<N>],
    complete: bool,
    period: f64,
    [w0, w1]: [f64; 2],
) -> Option<SVector<f64, N>> {
    let last = samples.last()?.t;
    // Half a period of slack so that sample times k·T compare as intended.
    let covered = last >= w1 - 0.5 * period && (complete || last > w1);
    if !covered {
        return None;
    }
    let (mut sum, mut count) = (SVector::<f64, N>::zeros(), 0usize);
    for s in samples.iter().filter(|s| s.t >= w0 - 0.5 * period && s.t <= w1 + 0.5 * period) {
        sum += (s.reference - s.ql).map(|e| e * e);
        count += 1;
    }
    (count > 0).then(|| (sum / count as f64).map(f64::sqrt))
}

impl<const N: usize> RunLog<N> {
    /// Writes the samples as CSV: `t`, then per joint i = 1..n the columns `ql_i`,
    /// `qld_i`, `qm_i`, `qmd_i`, `tau_cmd_i`, `tau_i`, `qref_i`, `qrefd_i`, `switch_i`
    /// (0/1), grouped by quantity.
    pub fn write_csv(&self, path: &Path) -> std::io::Result<()> {
        let file = std::fs::File::create(path)?;
        self.write_csv_to(std::io::BufWriter::new(file))
    }

    /// [`Self::write_csv`] to any writer.
    pub fn write_csv_to<W: Write>(&self, w: W) -> std::io::Result<()> {
        const NAMES: [&str; 9] = ["ql", "qld", "qm", "qmd", "tau_cmd", "tau", "qref", "qrefd", "switch"];
        let mut out = csv::Writer::from_writer(w);
        let header = std::iter::once("t".to_string()).chain(NAMES.iter().flat_map(|name| (1..=N).map(move |i| format!("{name}_{i}"))));
        out.write_record(header)?;
        for s in &self.samples {
            let values = [s.ql, s.qld, s.qm, s.qmd, s.tau_commanded, s.tau, s.reference, s.reference_velocity];
            let numbers = std::iter::once(s.t).chain(values.iter().flat_map(|v| v.iter().copied())).map(|x| x.to_string());
            let switches = s.limit_switches.iter().map(|&on| u8::from(on).to_string());
            out.write_record(numbers.chain(switches))?;
        }
        out.flush()
    }
}
