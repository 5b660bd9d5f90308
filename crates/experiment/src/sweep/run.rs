//! A sweep's runs: every configuration the axes and draws ask for, built and checked
//! before the first run starts, then run in parallel (rayon), each exactly as
//! `fjr simulate` runs that configuration ([`crate::runner::run_configured`]), and
//! judged by the same verdict ([`crate::runner::Outcome::converged`]).
//!
//! The runs are listed in a fixed order and every run's seeds are in its own
//! configuration, so the results do not depend on the number of threads or on which
//! thread ran what.

use std::sync::atomic::{AtomicBool, Ordering};

use anyhow::{anyhow, bail, Context, Result};
use fjr_robots::ScaledRegressor;
use indicatif::ProgressBar;
use rayon::prelude::*;
use toml::{Table, Value};

use super::spec::{Axis, Draw, SweepTable};
use crate::controllers::Kind;
use crate::runner::{check_configured, run_configured, samples_per_run, DerivativePolicy, Env, Outcome, SensingMode};
use crate::settings::{self, Config};
use crate::robot;

/// The configuration tables that belong to one controller each.
const CONTROLLER_TABLES: [&str; 5] = ["mb", "nac", "dcbd", "ajtf", "ann"];

/// One planned run: where it sits on the axes, its draw, its configuration.
#[derive(Debug, Clone)]
pub struct Planned<const N: usize, const P: usize> {
    /// Index of its value on each axis.
    pub cell: Vec<usize>,
    /// Index of its Monte Carlo draw.
    pub draw: Option<usize>,
    /// The configuration it runs with.
    pub config: Config,
    /// Its environment (plant, sensing, reference).
    pub env: Env<N, P>,
}

/// A checked sweep: its axes, draws and runs.
#[derive(Debug, Clone)]
pub struct Plan<const N: usize, const P: usize> {
    /// The axes (zero to two).
    pub axes: Vec<Axis>,
    /// The Monte Carlo draws (empty without `[sweep.monte_carlo]`).
    pub draws: Vec<Draw>,
    /// Every run, axis by axis (the first outermost), draw by draw.
    pub runs: Vec<Planned<N, P>>,
}

impl<const N: usize, const P: usize> Plan<N, P> {
    /// Number of cells (points of the axes).
    pub fn cells(&self) -> usize {
        self.axes.iter().map(|a| a.values.len()).product()
    }

    /// The linear index of a run's cell (first axis outermost).
    pub fn cell_index(&self, cell: &[usize]) -> usize {
        cell.iter().zip(&self.axes).fold(0, |acc, (&i, a)| acc * a.values.len() + i)
    }
}

/// The outcome of one run, as the sweep keeps it.
#[derive(Debug, Clone, PartialEq)]
pub struct RunResult {
    /// The verdict.
    pub verdict: Verdict,
    /// [`Outcome::status`]'s text.
    pub status: String,
    /// Time of the divergence \[s\].
    pub divergence_t: Option<f64>,
    /// Per-joint RMS of q̃l over the window, when the run covers it.
    pub rms: Option<Vec<f64>>,
    /// Per-joint largest |τm| applied over the run.
    pub peak_torque: Vec<f64>,
}

/// The verdict of [`Outcome::converged`] and [`Outcome::status`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Verdict {
    /// Completed and tracking.
    Converged,
    /// Completed without divergence but farther from the reference than the tolerance.
    Bounded,
    /// Diverged.
    Diverged,
}

impl Verdict {
    /// As written in the CSV.
    pub fn label(self) -> &'static str {
        match self {
            Verdict::Converged => "converged",
            Verdict::Bounded => "bounded",
            Verdict::Diverged => "diverged",
        }
    }
}

impl<const N: usize> From<&Outcome<N>> for RunResult {
    fn from(o: &Outcome<N>) -> Self {
        let verdict = match (o.converged(), &o.log.divergence) {
            (true, _) => Verdict::Converged,
            (false, Some(_)) => Verdict::Diverged,
            (false, None) => Verdict::Bounded,
        };
        let peak = o.log.samples.iter().fold(vec![0.0; N], |mut m, s| {
            m.iter_mut().zip(s.tau.iter()).for_each(|(m, t)| *m = f64::max(*m, t.abs()));
            m
        });
        Self {
            verdict,
            status: o.status(),
            divergence_t: o.log.divergence.as_ref().map(|d| d.t),
            rms: o.log.rms.map(|r| r.iter().copied().collect()),
            peak_torque: peak,
        }
    }
}

/// The configuration without the sweep with every default a run of `K` would take
/// written out (its gains, V's seed, the derivative filters): what a scale axis
/// multiplies and where the configuration's own setting is marked.
pub fn effective<K, R, const N: usize, const P: usize, const S: usize>(base: &Table, config: &Config) -> Result<Table>
where
    K: Kind<R, N, P, S>,
    R: ScaledRegressor<N, P, S>,
{
    let ctx = robot::context::<R, N, P, S>(config)?;
    let mut table = base.clone();
    settings::overlay(&mut table, &K::configuration(&K::gains(config, &ctx)?)?);
    let filter = Value::try_from(config.filter.unwrap_or_default()).map_err(|e| anyhow!("the filter settings: {e}"))?;
    table.insert("filter".into(), filter);
    Ok(table)
}

/// Plans the sweep of `K` on `R`: `own` is the configuration file without `[sweep]`
/// (over `R`'s default configuration).
/// Every run's configuration is built and checked here (axis keys, ranges, indices,
/// the controller's and the plant's validation), so that a bad specification fails
/// before anything runs, naming the key.
pub fn plan<K, R, const N: usize, const P: usize, const S: usize>(spec: &SweepTable, own: &Table) -> Result<Plan<N, P>>
where
    K: Kind<R, N, P, S>,
    R: ScaledRegressor<N, P, S>,
{
    let base = settings::layered::<R, N, P>(own)?;
    let config = settings::from_table(base.clone()).context("the configuration without [sweep]")?;
    let effective = effective::<K, R, N, P, S>(&base, &config)?;
    if spec.axis.len() > 2 || (spec.axis.is_empty() && spec.monte_carlo.is_none()) {
        bail!("[sweep]: give one or two [[sweep.axis]] (or none with [sweep.monte_carlo]), got {}", spec.axis.len());
    }
    let axes = spec.axis.iter().map(|a| Axis::new(a, &effective, N)).collect::<Result<Vec<_>>>()?;
    if let [a, b] = &axes[..] {
        if a.key == b.key {
            bail!("[sweep]: both axes are over `{}`", a.key.text);
        }
    }
    for a in &axes {
        let head = a.key.head();
        if CONTROLLER_TABLES.contains(&head) && head != K::SLUG {
            bail!("sweep axis `{}`: [{head}] is not read by {} (its table is [{}])", a.key.text, K::NAME, K::SLUG);
        }
    }
    let (monte_carlo, draws) = match &spec.monte_carlo {
        Some(mc) => {
            if mc.v && K::SLUG != "nac" {
                bail!("sweep.monte_carlo: v = true draws the NAC's V, which {} does not have", K::NAME);
            }
            (Some(mc), mc.draws()?)
        }
        None => (None, Vec::new()),
    };
    let build = |table: Table, what: &dyn Fn() -> String| -> Result<(Config, Env<N, P>)> {
        let config = settings::from_table(table).with_context(what)?;
        let ctx = robot::context::<R, N, P, S>(&config).with_context(what)?;
        let trajectory = robot::trajectory::<R, N, P>();
        let env = Env::from_config(&config, ctx, trajectory, SensingMode::Ideal, DerivativePolicy::Configured).with_context(what)?;
        check_configured::<K, R, N, P, S>(&config, &env).with_context(what)?;
        Ok((config, env))
    };
    // Each axis alone first, so that an error names the one key at fault.
    for a in &axes {
        for (i, v) in a.values.iter().enumerate() {
            let mut t = effective.clone();
            a.apply(i, &mut t, N)?;
            build(t, &|| format!("sweep axis `{}` = {}", a.key.text, v.label))?;
        }
    }
    let cells = cartesian(&axes);
    let draw_indices: Vec<Option<usize>> = if draws.is_empty() { vec![None] } else { (0..draws.len()).map(Some).collect() };
    let mut runs = Vec::with_capacity(cells.len() * draw_indices.len());
    for cell in cells {
        for &draw in &draw_indices {
            let mut t = effective.clone();
            if let (Some(mc), Some(d)) = (monte_carlo, draw) {
                mc.apply(&draws[d], &mut t);
            }
            for (a, &i) in axes.iter().zip(&cell) {
                a.apply(i, &mut t, N)?;
            }
            let what = || point_text(&axes, &cell, draw);
            let (config, env) = build(t, &what)?;
            runs.push(Planned { cell: cell.clone(), draw, config, env });
        }
    }
    Ok(Plan { axes, draws, runs })
}

/// Every combination of axis value indices, the first axis outermost.
fn cartesian(axes: &[Axis]) -> Vec<Vec<usize>> {
    axes.iter().fold(vec![Vec::new()], |acc, a| {
        acc.into_iter().flat_map(|c| (0..a.values.len()).map(move |i| [c.clone(), vec![i]].concat())).collect()
    })
}

/// "sweep point `key` = value, …, draw d" for error messages.
pub fn point_text(axes: &[Axis], cell: &[usize], draw: Option<usize>) -> String {
    let mut parts: Vec<String> = axes.iter().zip(cell).map(|(a, &i)| format!("`{}` = {}", a.key.text, a.values[i].label)).collect();
    if let Some(d) = draw {
        parts.push(format!("draw {d}"));
    }
    format!("sweep point {}", parts.join(", "))
}

/// The total progress of a plan: every run's samples.
pub fn total_samples<const N: usize, const P: usize>(plan: &Plan<N, P>) -> u64 {
    plan.runs.iter().map(|r| samples_per_run(&r.env)).sum()
}

/// Runs every planned run of `K` on `threads` threads (0: one per core), in
/// parallel; once `stop` is set no further run starts (those running finish).
/// The results are in plan order, `None` for a run that did not start.
pub fn execute<K, R, const N: usize, const P: usize, const S: usize>(
    plan: &Plan<N, P>,
    threads: usize,
    progress: &ProgressBar,
    stop: &AtomicBool,
) -> Result<Vec<Option<RunResult>>>
where
    K: Kind<R, N, P, S>,
    R: ScaledRegressor<N, P, S>,
{
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().context("starting the sweep's threads")?;
    pool.install(|| {
        plan.runs
            .par_iter()
            .map(|r| {
                if stop.load(Ordering::SeqCst) {
                    return Ok(None);
                }
                let outcome = run_configured::<K, R, N, P, S>(&r.config, &r.env, progress)
                    .with_context(|| point_text(&plan.axes, &r.cell, r.draw))?;
                Ok(Some(RunResult::from(&outcome)))
            })
            .collect()
    })
}

#[cfg(test)]
mod tests {
    use super::effective;
    use crate::controllers::{AjtfKind, AnnKind, DcbdKind, Kind, MbKind, NacKind};
    use crate::settings::{self, Config};
    use crate::robot;
    use fjr_robots::generated::{Quanser2dof, ScaraRrpr};
    use fjr_robots::ScaledRegressor;

    /// The effective configuration gives kind `K` on robot `R` the gains of the
    /// configuration it was made from: every gain `Kind::configuration` writes is
    /// under its configuration key.
    fn round_trip<K, R, const N: usize, const P: usize, const S: usize>(config_text: &str)
    where
        K: Kind<R, N, P, S>,
        R: ScaledRegressor<N, P, S>,
        K::Gains: std::fmt::Debug,
    {
        let base = settings::layered::<R, N, P>(&config_text.parse().unwrap()).unwrap();
        let config: Config = base.clone().try_into().unwrap();
        let ctx = robot::context::<R, N, P, S>(&config).unwrap();
        let table = effective::<K, R, N, P, S>(&base, &config).unwrap();
        let written: Config = table.clone().try_into().unwrap_or_else(|e| panic!("{} on {}: {e}\n{table}", K::NAME, R::NAME));
        assert_eq!(K::gains(&written, &ctx).unwrap(), K::gains(&config, &ctx).unwrap(), "{} on {}", K::NAME, R::NAME);
        assert_eq!(written.filter, Some(config.filter.unwrap_or_default()));
    }

    #[test]
    fn every_controllers_gains_survive_being_written_into_the_configuration() {
        round_trip::<MbKind, Quanser2dof, 2, 5, 7>("");
        // Seven different output gains: a key written under another gain's name shows.
        const OUTPUT: &str = "kp0 = 1.0\nkp = 2.0\nkd = 3.0\nalpha1 = 4.0\nalpha2 = 5.0\nbeta1 = 6.0\nbeta2 = 7.0\n";
        round_trip::<MbKind, Quanser2dof, 2, 5, 7>(&format!("[mb.output]\n{OUTPUT}"));
        round_trip::<NacKind<13>, Quanser2dof, 2, 5, 7>(&format!("[nac.output]\n{OUTPUT}"));
        round_trip::<NacKind<13>, Quanser2dof, 2, 5, 7>("[nac.v]\nseed = 4\nscale = 0.05\ndistribution = 'normal'\n");
        round_trip::<DcbdKind, Quanser2dof, 2, 5, 7>("[dcbd]\nkp_zeta = 3.0\n");
        round_trip::<AjtfKind, Quanser2dof, 2, 5, 7>("");
        round_trip::<AnnKind, Quanser2dof, 2, 5, 7>("");
        // Off the rig: the designed defaults, and a full Γψ that is not symmetric.
        const SCARA: &str = "[flexible]\nstiffness = 100.0\nrotor_inertia = 0.01\nrotor_friction = 0.1\n";
        round_trip::<AnnKind, ScaraRrpr, 4, 12, 23>(&format!("{SCARA}[ann]\ngamma_psi = [1,2,3,4,5,6,7,8,9,10,11,12,13,14,15,16]\n"));
        round_trip::<NacKind<25>, ScaraRrpr, 4, 12, 23>(SCARA);
    }
}
