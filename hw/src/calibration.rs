//! Every unit conversion between raw board units and the controller's SI units, in one place.
//!
//! Conventions (the controller's model, paper eq. (1)–(2)):
//!
//! - `q_l`, the **link angle** (rad), from the link encoder, which turns
//!   `link_encoder_ratio` times per link revolution.
//! - `q_m`, the **motor angle expressed at the link side** (rad): the rotor angle divided
//!   by the motor's gear ratio. The motor encoder is on the motor shaft, before the
//!   harmonic drive.
//! - `τ_m`, the **motor torque expressed at the link side** (N·m), i.e. after the gearing,
//!   the input of eq. (2). Gearing is ideal (no efficiency loss):
//!   `τ_m = gear_ratio × torque_constant × current`, and with a current amplifier
//!   `current = amplifier_gain × volts`.
//!
//! One encoder count is `2π / (counts_per_rev × quadrature × ratio)` radians at the link.

use core::f64::consts::TAU;

use crate::validate::{all_positive, positive, InvalidValue, Reason};

/// The quadrature decoding factors a counter can apply.
pub const QUADRATURE_FACTORS: &[u32] = &[1, 2, 4];

/// Raw rig parameters, as written in a rig file; validate them with [`RigCalibration::new`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RigParams<const N: usize> {
    /// Encoder lines (counts per revolution before quadrature decoding); all four encoders.
    pub counts_per_rev: u32,
    /// Quadrature decoding factor: 1, 2 or 4.
    pub quadrature: u32,
    /// Link-encoder revolutions per link revolution, per joint.
    pub link_encoder_ratio: [f64; N],
    /// Motor revolutions per link-side rotor revolution (the harmonic drive), per joint.
    pub motor_gear_ratio: [f64; N],
    /// Motor torque constant at the motor shaft, N·m/A, per joint.
    pub torque_constant: [f64; N],
    /// Current-amplifier gain, A/V, per joint.
    pub amplifier_gain: [f64; N],
    /// Analog-output range: commands saturate at ±`max_volts` V.
    pub max_volts: f64,
    /// Largest allowed |τ_m| at the link side (after gearing), N·m, per joint.
    pub torque_limit: [f64; N],
}

/// Validated rig calibration: raw ↔ SI conversions for an `N`-joint rig.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RigCalibration<const N: usize> {
    params: RigParams<N>,
    link_rad_per_count: [f64; N],
    motor_rad_per_count: [f64; N],
    nm_per_volt: [f64; N],
}

impl<const N: usize> RigCalibration<N> {
    /// Validates `params`: counts per revolution positive, quadrature 1, 2 or 4, every
    /// ratio, constant, gain and limit finite and positive, and every torque limit
    /// reachable within the amplifier's voltage range.
    pub fn new(params: RigParams<N>) -> Result<Self, InvalidValue> {
        if params.counts_per_rev == 0 {
            return Err(InvalidValue {
                key: "encoder.counts_per_rev",
                joint: None,
                reason: Reason::NotPositive { value: 0.0 },
            });
        }
        if !QUADRATURE_FACTORS.contains(&params.quadrature) {
            return Err(InvalidValue {
                key: "encoder.quadrature",
                joint: None,
                reason: Reason::NotOneOf {
                    value: params.quadrature,
                    allowed: QUADRATURE_FACTORS,
                },
            });
        }
        all_positive("joints.link_encoder_ratio", &params.link_encoder_ratio)?;
        all_positive("joints.motor_gear_ratio", &params.motor_gear_ratio)?;
        all_positive("joints.torque_constant", &params.torque_constant)?;
        all_positive("amplifier.gain", &params.amplifier_gain)?;
        positive("amplifier.max_volts", None, params.max_volts)?;
        all_positive("joints.torque_limit", &params.torque_limit)?;

        let counts_per_turn = f64::from(params.counts_per_rev) * f64::from(params.quadrature);
        let link_rad_per_count =
            per_joint(|j| TAU / (counts_per_turn * params.link_encoder_ratio[j]));
        let motor_rad_per_count =
            per_joint(|j| TAU / (counts_per_turn * params.motor_gear_ratio[j]));
        let nm_per_volt = per_joint(|j| {
            params.amplifier_gain[j] * params.torque_constant[j] * params.motor_gear_ratio[j]
        });
        for (j, (&limit, &k)) in params.torque_limit.iter().zip(&nm_per_volt).enumerate() {
            let max = k * params.max_volts;
            if limit > max {
                return Err(InvalidValue {
                    key: "joints.torque_limit",
                    joint: Some(j),
                    reason: Reason::TooLarge { value: limit, max },
                });
            }
        }
        Ok(Self {
            params,
            link_rad_per_count,
            motor_rad_per_count,
            nm_per_volt,
        })
    }

    /// The validated parameters.
    pub const fn params(&self) -> &RigParams<N> {
        &self.params
    }

    /// Link angle resolution: radians per link-encoder count, per joint.
    pub const fn link_resolution(&self) -> [f64; N] {
        self.link_rad_per_count
    }

    /// Largest allowed |τ_m| at the link side, N·m, per joint.
    pub const fn torque_limit(&self) -> [f64; N] {
        self.params.torque_limit
    }

    /// Link angles `q_l` (rad) from link-encoder counts.
    pub fn link_angle(&self, counts: &[i32; N]) -> [f64; N] {
        per_joint(|j| f64::from(counts[j]) * self.link_rad_per_count[j])
    }

    /// Motor angles at the link side `q_m` (rad) from motor-encoder counts.
    pub fn motor_angle(&self, counts: &[i32; N]) -> [f64; N] {
        per_joint(|j| f64::from(counts[j]) * self.motor_rad_per_count[j])
    }

    /// The link-encoder counts nearest to link angles `q_l` (rad); saturates at the `i32`
    /// range, NaN gives 0. For simulated and emulated rigs.
    pub fn link_counts(&self, angle: &[f64; N]) -> [i32; N] {
        per_joint(|j| to_counts(angle[j], self.link_rad_per_count[j]))
    }

    /// The motor-encoder counts nearest to link-side motor angles `q_m` (rad); saturates
    /// at the `i32` range, NaN gives 0.
    pub fn motor_counts(&self, angle: &[f64; N]) -> [i32; N] {
        per_joint(|j| to_counts(angle[j], self.motor_rad_per_count[j]))
    }

    /// Output volts for link-side torques `τ_m` (N·m), saturated to ±`max_volts`.
    /// Non-finite torque gives non-finite volts: the safety layer refuses those first.
    pub fn torque_to_volts(&self, torque: &[f64; N]) -> [f32; N] {
        let v = self.params.max_volts;
        per_joint(|j| (torque[j] / self.nm_per_volt[j]).clamp(-v, v) as f32)
    }

    /// Link-side torques `τ_m` (N·m) that output volts produce.
    pub fn volts_to_torque(&self, volts: &[f32; N]) -> [f64; N] {
        per_joint(|j| f64::from(volts[j]) * self.nm_per_volt[j])
    }

    /// A 64-bit fingerprint of every parameter (FNV-1a over the joint count and each
    /// value's bits, in [`RigParams`] order): equal for the same calibration whatever
    /// the rig file's layout or comments, different when any value changes. A bring-up
    /// report carries it, so that `fjr run` can tell it was made for this calibration.
    pub fn fingerprint(&self) -> u64 {
        let p = &self.params;
        let mut hash = Fnv1a::new();
        hash.u64(N as u64);
        hash.u64(u64::from(p.counts_per_rev));
        hash.u64(u64::from(p.quadrature));
        for list in [&p.link_encoder_ratio, &p.motor_gear_ratio, &p.torque_constant, &p.amplifier_gain] {
            list.iter().for_each(|v| hash.u64(v.to_bits()));
        }
        hash.u64(p.max_volts.to_bits());
        p.torque_limit.iter().for_each(|v| hash.u64(v.to_bits()));
        hash.0
    }
}

/// FNV-1a, 64 bits (Fowler–Noll–Vo: offset basis 0xcbf29ce484222325, prime
/// 0x100000001b3), over little-endian words.
struct Fnv1a(u64);

impl Fnv1a {
    const fn new() -> Self {
        Self(0xcbf2_9ce4_8422_2325)
    }

    fn u64(&mut self, word: u64) {
        for byte in word.to_le_bytes() {
            self.0 = (self.0 ^ u64::from(byte)).wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
}

fn per_joint<const N: usize, T>(f: impl FnMut(usize) -> T) -> [T; N] {
    core::array::from_fn(f)
}

fn to_counts(angle: f64, rad_per_count: f64) -> i32 {
    // `as` saturates at the i32 range and maps NaN to 0.
    libm::round(angle / rad_per_count) as i32
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use core::f64::consts::FRAC_PI_2;
    use proptest::prelude::*;

    /// The paper's rig, as shipped in `rigs/quanser_2dof.toml`.
    pub(crate) fn quanser() -> RigParams<2> {
        RigParams {
            counts_per_rev: 4096,
            quadrature: 4,
            link_encoder_ratio: [6.4, 6.4],
            motor_gear_ratio: [100.0, 50.0],
            torque_constant: [0.0603, 0.0235],
            amplifier_gain: [0.5, 0.5],
            max_volts: 10.0,
            torque_limit: [10.0, 1.5],
        }
    }

    pub(crate) fn cal() -> RigCalibration<2> {
        RigCalibration::new(quanser()).unwrap()
    }

    #[test]
    fn link_resolution_is_two_pi_over_counts_times_quadrature_times_ratio() {
        let expected = TAU / (4096.0 * 4.0 * 6.4);
        for r in cal().link_resolution() {
            assert!((r - expected).abs() < 1e-18);
        }
        assert_eq!(cal().link_angle(&[1, -1]), [expected, -expected]);
    }

    #[test]
    fn motor_angle_is_expressed_at_the_link_side() {
        let turn = 4096 * 4;
        let q = cal().motor_angle(&[100 * turn, 50 * turn]);
        assert!((q[0] - TAU).abs() < 1e-12 && (q[1] - TAU).abs() < 1e-12);
    }

    #[test]
    fn ninety_degrees_is_a_quarter_of_the_geared_encoder_turn() {
        let c = cal().link_counts(&[FRAC_PI_2, -FRAC_PI_2]);
        assert_eq!(c, [26214, -26214]); // 4096·4·6.4 / 4 = 26214.4
    }

    #[test]
    fn volts_saturate_at_the_amplifier_range() {
        let c = cal();
        assert_eq!(c.torque_to_volts(&[1e6, -1e6]), [10.0, -10.0]);
        // 1 N·m at the shoulder: 1 / (0.5 A/V · 0.0603 N·m/A · 100) V.
        let v = c.torque_to_volts(&[1.0, 0.0]);
        assert!((f64::from(v[0]) - 1.0 / 3.015).abs() < 1e-6);
        assert!(c.torque_to_volts(&[f64::NAN, 0.0])[0].is_nan());
    }

    #[test]
    fn the_fingerprint_changes_with_any_value_and_only_with_one() {
        let base = cal().fingerprint();
        assert_eq!(base, cal().fingerprint());
        let mut hash = Fnv1a::new();
        hash.u64(0);
        assert_eq!(Fnv1a::new().0, 0xcbf2_9ce4_8422_2325);
        assert_ne!(hash.0, Fnv1a::new().0);
        let changes: [fn(&mut RigParams<2>); 8] = [
            |p| p.counts_per_rev = 1024,
            |p| p.quadrature = 2,
            |p| p.link_encoder_ratio[1] = 6.5,
            |p| p.motor_gear_ratio[0] = 101.0,
            |p| p.torque_constant[1] = 0.0236,
            |p| p.amplifier_gain[0] = 0.49,
            |p| p.max_volts = 9.0,
            |p| p.torque_limit[1] = 1.4,
        ];
        for (k, change) in changes.iter().enumerate() {
            let mut p = quanser();
            change(&mut p);
            assert_ne!(RigCalibration::new(p).unwrap().fingerprint(), base, "change {k}");
        }
        let swapped = RigParams { torque_constant: [0.0235, 0.0603], torque_limit: [1.5, 1.5], ..quanser() };
        let unswapped = RigParams { torque_limit: [1.5, 1.5], ..quanser() };
        let [a, b] = [swapped, unswapped].map(|p| RigCalibration::new(p).unwrap().fingerprint());
        assert_ne!(a, b, "the joints' order matters");
    }

    #[test]
    fn invalid_parameters_name_the_key() {
        let mut p = quanser();
        p.quadrature = 3;
        assert_eq!(
            RigCalibration::new(p).unwrap_err().key,
            "encoder.quadrature"
        );
        let mut p = quanser();
        p.motor_gear_ratio[1] = f64::NAN;
        let e = RigCalibration::new(p).unwrap_err();
        assert_eq!(
            (e.key, e.joint, e.reason),
            ("joints.motor_gear_ratio", Some(1), Reason::NotFinite)
        );
        let mut p = quanser();
        p.torque_limit[1] = 100.0;
        let e = RigCalibration::new(p).unwrap_err();
        assert_eq!(e.key, "joints.torque_limit");
        assert!(matches!(e.reason, Reason::TooLarge { .. }));
        let mut p = quanser();
        p.counts_per_rev = 0;
        assert_eq!(
            RigCalibration::new(p).unwrap_err().key,
            "encoder.counts_per_rev"
        );
    }

    proptest! {
        #[test]
        fn counts_round_trip_through_angles(l in any::<[i32; 2]>(), m in any::<[i32; 2]>()) {
            let c = cal();
            prop_assert_eq!(c.link_counts(&c.link_angle(&l)), l);
            prop_assert_eq!(c.motor_counts(&c.motor_angle(&m)), m);
        }

        #[test]
        fn angles_round_trip_within_half_a_count(q in prop::array::uniform2(-10.0f64..10.0)) {
            let c = cal();
            let back = c.link_angle(&c.link_counts(&q));
            for j in 0..2 {
                prop_assert!((back[j] - q[j]).abs() <= c.link_resolution()[j] / 2.0 + 1e-15);
            }
        }

        #[test]
        fn torque_volts_round_trip_inside_the_range(t in prop::array::uniform2(-1.5f64..1.5)) {
            let c = cal();
            let back = c.volts_to_torque(&c.torque_to_volts(&t));
            for j in 0..2 {
                prop_assert!((back[j] - t[j]).abs() <= 1e-6 * (1.0 + t[j].abs()));
            }
        }
    }
}
