//! A bring-up report on disk ([`ReportFile`]), naming the rig it was made for
//! ([`RigIdentity`]), and why `fjr run` refuses one ([`Refusal`]).

use core::fmt;
use std::string::{String, ToString};
use std::vec::Vec;

use serde::{Deserialize, Serialize};

use super::{BringUpReport, CheckResult};
use crate::calibration::RigCalibration;

/// What a bring-up report was made for. `fjr run` on a rig accepts only a passing
/// report whose identity is the one it is about to drive.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RigIdentity {
    /// The backend as `--daq` names it, e.g. `udp://127.0.0.1:9000`, `quanser://q8_usb/0`.
    pub daq: String,
    /// [`RigCalibration::fingerprint`], as 16 hex digits.
    pub calibration: String,
    /// How the backend reads the limit switches, where that is configurable (the
    /// quanser backend's digital inputs); empty where the backend fixes it.
    pub limit_switches: String,
}

impl RigIdentity {
    /// The identity of backend `daq` with `calibration` and limit-switch wiring
    /// `limit_switches` (empty if fixed).
    pub fn new<const N: usize>(daq: &str, calibration: &RigCalibration<N>, limit_switches: &str) -> Self {
        Self {
            daq: daq.into(),
            calibration: std::format!("{:016x}", calibration.fingerprint()),
            limit_switches: limit_switches.into(),
        }
    }
}

/// A bring-up report on disk (TOML): the identity of the rig it was made for, the
/// verdict and every check. Written by `fjr bring-up`, required by `fjr run` on a rig.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReportFile {
    /// [`ReportFile::FORMAT`].
    pub format: u32,
    /// Whether every check passed.
    pub passed: bool,
    /// The rig file the calibration came from (for people; the fingerprint decides).
    pub rig_file: String,
    /// When it was written, seconds since the Unix epoch.
    pub written_unix_s: u64,
    /// The rig it was made for.
    pub rig: RigIdentity,
    /// Every check, in order.
    #[serde(rename = "check", default)]
    pub checks: Vec<CheckResult>,
}

/// Why `fjr run` refuses a bring-up report for a rig.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Refusal {
    /// The file is not a bring-up report this version reads.
    Unreadable(String),
    /// It is for another backend (another rig).
    OtherRig {
        /// The one it names.
        report: String,
        /// The one about to be driven.
        now: String,
    },
    /// It was made with another calibration (the rig file changed since).
    OtherCalibration {
        /// The fingerprint it names.
        report: String,
        /// The calibration's now.
        now: String,
    },
    /// It was made with the limit switches read elsewhere.
    OtherLimitSwitches {
        /// The wiring it names.
        report: String,
        /// The wiring now.
        now: String,
    },
    /// Bring-up failed: these checks.
    Failed(Vec<String>),
}

impl fmt::Display for Refusal {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Unreadable(why) => write!(f, "it is not a bring-up report: {why}"),
            Self::OtherRig { report, now } => write!(f, "it was made for {report}, not {now}"),
            Self::OtherCalibration { report, now } => write!(
                f,
                "it was made with another calibration (fingerprint {report}; this rig file's is {now}): the rig file changed \
                 since bring-up"
            ),
            Self::OtherLimitSwitches { report, now } => {
                write!(f, "it was made with the limit switches on {report:?}, not {now:?}")
            }
            Self::Failed(checks) => write!(f, "bring-up FAILED there ({})", checks.join(", ")),
        }
    }
}

impl ReportFile {
    /// The file format this version writes and reads.
    pub const FORMAT: u32 = 1;

    /// `report` as made for `rig` from `rig_file`, written at `written_unix_s`.
    pub fn new(report: &BringUpReport, rig: RigIdentity, rig_file: &str, written_unix_s: u64) -> Self {
        Self {
            format: Self::FORMAT,
            passed: report.passed(),
            rig_file: rig_file.into(),
            written_unix_s,
            rig,
            checks: report.checks.clone(),
        }
    }

    /// The file's text: a comment saying what it is, then the TOML.
    pub fn to_toml(&self) -> String {
        let body = toml::to_string(self).unwrap_or_else(|e| std::format!("# not serialisable: {e}\n"));
        std::format!(
            "# fjr bring-up report ({}). `fjr run` on this rig requires it: passed, for this\n# backend and this calibration. Written by `fjr bring-up`; do not edit.\n{body}",
            if self.passed { "PASSED" } else { "FAILED" }
        )
    }

    /// Parses a report file's text.
    pub fn parse(text: &str) -> Result<Self, Refusal> {
        let file: Self = toml::from_str(text).map_err(|e| Refusal::Unreadable(e.to_string().trim().into()))?;
        if file.format != Self::FORMAT {
            return Err(Refusal::Unreadable(std::format!("format {} (this fjr reads {})", file.format, Self::FORMAT)));
        }
        Ok(file)
    }

    /// `Ok` if this report lets `rig` run: the same backend, calibration and switch
    /// wiring, and every check (at least one) passed.
    pub fn accept_for(&self, rig: &RigIdentity) -> Result<(), Refusal> {
        if self.rig.daq != rig.daq {
            return Err(Refusal::OtherRig {
                report: self.rig.daq.clone(),
                now: rig.daq.clone(),
            });
        }
        if self.rig.calibration != rig.calibration {
            return Err(Refusal::OtherCalibration {
                report: self.rig.calibration.clone(),
                now: rig.calibration.clone(),
            });
        }
        if self.rig.limit_switches != rig.limit_switches {
            return Err(Refusal::OtherLimitSwitches {
                report: self.rig.limit_switches.clone(),
                now: rig.limit_switches.clone(),
            });
        }
        let failed: Vec<String> = self.checks.iter().filter(|c| !c.passed).map(|c| c.name.clone()).collect();
        if !self.passed || self.checks.is_empty() || !failed.is_empty() {
            return Err(Refusal::Failed(if failed.is_empty() { std::vec!["no check passed".into()] } else { failed }));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::calibration::tests::cal;

    fn passing() -> BringUpReport {
        let mut r = BringUpReport::default();
        r.push("at rest", true, "still".into());
        r.push("watchdog", true, "tripped".into());
        r
    }

    fn rig() -> RigIdentity {
        RigIdentity::new("udp://127.0.0.1:9000", &cal(), "")
    }

    #[test]
    fn a_report_file_round_trips_and_names_its_rig() {
        let file = ReportFile::new(&passing(), rig(), "hw/rigs/quanser_2dof.toml", 1_700_000_000);
        let text = file.to_toml();
        assert!(text.starts_with("# fjr bring-up report (PASSED)"), "{text}");
        assert!(text.contains(&std::format!("calibration = \"{:016x}\"", cal().fingerprint())), "{text}");
        assert_eq!(ReportFile::parse(&text).unwrap(), file);
        assert_eq!(file.accept_for(&rig()), Ok(()));
    }

    #[test]
    fn another_rig_another_calibration_or_a_failure_is_refused() {
        let file = ReportFile::new(&passing(), rig(), "rig.toml", 0);
        let other = RigIdentity::new("udp://127.0.0.1:9001", &cal(), "");
        assert!(matches!(file.accept_for(&other), Err(Refusal::OtherRig { .. })));
        let mut params = *cal().params();
        params.torque_limit[1] = 1.4;
        let changed = RigIdentity::new("udp://127.0.0.1:9000", &RigCalibration::new(params).unwrap(), "");
        let refusal = file.accept_for(&changed).unwrap_err();
        assert!(matches!(refusal, Refusal::OtherCalibration { .. }) && refusal.to_string().contains("rig file changed"), "{refusal}");
        let rewired = RigIdentity::new("udp://127.0.0.1:9000", &cal(), "digital inputs 0,1,2,3");
        assert!(matches!(file.accept_for(&rewired), Err(Refusal::OtherLimitSwitches { .. })));

        let mut failing = passing();
        failing.push("limit switch joint 1 positive", false, "NO TRIP".into());
        let file = ReportFile::new(&failing, rig(), "rig.toml", 0);
        assert_eq!(file.accept_for(&rig()), Err(Refusal::Failed(std::vec!["limit switch joint 1 positive".into()])));
        // A verdict edited to "passed" does not hide the failed check.
        let edited = ReportFile { passed: true, ..file };
        assert!(matches!(edited.accept_for(&rig()), Err(Refusal::Failed(_))));
        let empty = ReportFile::new(&BringUpReport::default(), rig(), "rig.toml", 0);
        assert!(matches!(empty.accept_for(&rig()), Err(Refusal::Failed(_))));
    }

    #[test]
    fn other_files_are_unreadable_not_accepted() {
        for text in ["PASS at rest: still\nbring-up PASSED\n", "format = 2\npassed = true\n", ""] {
            assert!(matches!(ReportFile::parse(text), Err(Refusal::Unreadable(_))), "{text:?}");
        }
        let future = ReportFile { format: 9, ..ReportFile::new(&passing(), rig(), "r", 0) };
        assert!(matches!(ReportFile::parse(&future.to_toml()), Err(Refusal::Unreadable(why)) if why.contains("format 9")));
    }
}
