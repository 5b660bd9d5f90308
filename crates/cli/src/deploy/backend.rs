//! The backends of `fjr run` and `fjr bring-up`: their options (`--link-timeout-ms`,
//! `--watchdog-ms`, `--buffer-ms`, `--limit-inputs`), the backend a `--daq` names built
//! with them, and the identity of the rig they make for a bring-up report.

use std::time::Duration;

use anyhow::{anyhow, bail, Result};
use clap::Args;
use fjr_hw::bring_up::RigIdentity;
use fjr_hw::daq_url::DaqUrl;
use fjr_hw::sim::SimDaq;
use fjr_hw::udp::{UdpConfig, UdpDaq};
use fjr_hw::{Daq, RigCalibration};

use fjr_experiment::rig_adapter::PlantRig;
use fjr_robots::generated::Quanser2dof;

/// Why `--daq quanser://…` cannot run in a build without the `quanser` feature.
#[cfg(not(feature = "quanser"))]
const NO_QUANSER: &str = "--daq quanser://…: this fjr was built without the quanser feature (rebuild with `--features quanser`)";

/// Options of the `udp` and `quanser` backends, shared by `fjr run` and `fjr bring-up`.
#[derive(Args)]
pub struct BackendArgs {
    /// udp: declare the link lost after this long without a sensor frame (default 8
    /// ms; the rig's own watchdog still cuts its outputs after its timeout).
    #[arg(long, value_name = "MS")]
    link_timeout_ms: Option<u64>,
    /// quanser: the board's watchdog, which cuts every output if the loop stalls
    /// (default 10 ms).
    #[arg(long, value_name = "MS")]
    watchdog_ms: Option<u64>,
    /// quanser: the reader task's buffer, which overflows if the loop falls this far
    /// behind the board's clock (default 100 ms).
    #[arg(long, value_name = "MS")]
    buffer_ms: Option<u64>,
    /// quanser: the limit switches' digital inputs, negative then positive end per
    /// joint, e.g. `0,1,2,3` or `0,1,2,3:active-low` (default: not read; bring-up
    /// then refuses to drive onto them). Part of the rig's identity in the bring-up report.
    #[arg(long, value_name = "NEG0,POS0,NEG1,POS1[:active-low]")]
    limit_inputs: Option<String>,
}

/// The identity of the rig `fjr run` or `fjr bring-up` is about to drive.
pub(super) fn identity(daq: &DaqUrl, calibration: &RigCalibration<2>, backend: &BackendArgs) -> Result<RigIdentity> {
    let switches = match (daq, backend.limit_inputs()?) {
        (DaqUrl::Quanser { .. }, Some(inputs)) => format!("digital inputs {inputs}"),
        (DaqUrl::Quanser { .. }, None) => "not read".to_string(),
        _ => String::new(),
    };
    Ok(RigIdentity::new(&daq.to_string(), calibration, &switches))
}

impl BackendArgs {
    /// `--limit-inputs` as the quanser backend takes them.
    #[cfg(feature = "quanser")]
    fn parsed_limit_inputs(&self) -> Result<Option<fjr_hw::quanser::LimitInputs<2>>> {
        let parse = |text: &str| fjr_hw::quanser::LimitInputs::parse(text).map_err(|e| anyhow!("--limit-inputs {text}: {e}"));
        self.limit_inputs.as_deref().map(parse).transpose()
    }

    /// `--limit-inputs` as a bring-up report names them: parsed and printed back in
    /// one form (without the quanser feature, as given: no quanser rig runs then).
    #[cfg_attr(not(feature = "quanser"), allow(clippy::unnecessary_wraps))]
    pub(super) fn limit_inputs(&self) -> Result<Option<String>> {
        #[cfg(feature = "quanser")]
        return Ok(self.parsed_limit_inputs()?.map(|inputs| inputs.to_string()));
        #[cfg(not(feature = "quanser"))]
        Ok(self.limit_inputs.clone())
    }

    /// Refuses the options that `daq` does not take (and `quanser` in a build without
    /// it, before anything else is checked).
    pub(super) fn check_for(&self, daq: &DaqUrl) -> Result<()> {
        let udp = matches!(daq, DaqUrl::Udp(_));
        let quanser = matches!(daq, DaqUrl::Quanser { .. });
        #[cfg(not(feature = "quanser"))]
        if quanser {
            bail!(NO_QUANSER);
        }
        if self.link_timeout_ms.is_some() && !udp {
            bail!("--link-timeout-ms is an option of udp://HOST:PORT, not of {daq}");
        }
        if (self.watchdog_ms.is_some() || self.buffer_ms.is_some() || self.limit_inputs.is_some()) && !quanser {
            bail!("--watchdog-ms, --buffer-ms and --limit-inputs are options of quanser://CARD_TYPE/ID, not of {daq}");
        }
        if [self.link_timeout_ms, self.watchdog_ms, self.buffer_ms].contains(&Some(0)) {
            bail!("--link-timeout-ms, --watchdog-ms and --buffer-ms must be positive");
        }
        self.limit_inputs().map(drop)
    }

    /// The command line of these options, for a message.
    pub(super) fn command_line(&self) -> String {
        let mut s = String::new();
        if let Some(ms) = self.link_timeout_ms {
            s.push_str(&format!(" --link-timeout-ms {ms}"));
        }
        if let Some(ms) = self.watchdog_ms {
            s.push_str(&format!(" --watchdog-ms {ms}"));
        }
        if let Some(ms) = self.buffer_ms {
            s.push_str(&format!(" --buffer-ms {ms}"));
        }
        if let Some(inputs) = &self.limit_inputs {
            s.push_str(&format!(" --limit-inputs {inputs}"));
        }
        s
    }
}

/// The backend `url` names (the simulated plant at `period` for `sim`) with the
/// `backend` options, handed to `f`.
pub(super) fn with_daq<T>(
    url: &DaqUrl,
    calibration: &RigCalibration<2>,
    period: Duration,
    backend: &BackendArgs,
    f: impl FnOnce(&mut dyn Daq<2>) -> Result<T>,
) -> Result<T> {
    match url {
        DaqUrl::Sim => {
            let period_us = u64::try_from(period.as_micros()).unwrap_or(u64::MAX);
            let rig = PlantRig::<Quanser2dof, 5>::new(*calibration, period.as_secs_f64())?;
            let mut daq = SimDaq::new(rig, period_us).ok_or_else(|| anyhow!("the control period must be positive"))?;
            f(&mut daq)
        }
        DaqUrl::Udp(addr) => {
            let mut config = UdpConfig::default();
            if let Some(ms) = backend.link_timeout_ms {
                config.link_timeout = Duration::from_millis(ms);
            }
            f(&mut UdpDaq::<2>::new(*addr, config))
        }
        #[cfg(feature = "quanser")]
        DaqUrl::Quanser { card_type, card_id } => {
            use fjr_hw::quanser::{QuanserConfig, QuanserDaq};
            let mut config = QuanserConfig::new(card_type, card_id);
            if let Some(ms) = backend.watchdog_ms {
                config.watchdog_timeout = Duration::from_millis(ms);
            }
            if let Some(ms) = backend.buffer_ms {
                config.buffer = Duration::from_millis(ms);
            }
            config.limit_inputs = backend.parsed_limit_inputs()?;
            f(&mut QuanserDaq::<2>::new(config))
        }
        #[cfg(not(feature = "quanser"))]
        DaqUrl::Quanser { .. } => bail!(NO_QUANSER),
    }
}
