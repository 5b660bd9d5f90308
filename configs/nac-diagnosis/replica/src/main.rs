//! A diagnostic replica of fjr's NAC step (`crates/controller/src/nac.rs`, `compute`)
//! with what `fjr`'s settings cannot reach: the derivative filter's λ and
//! discretization, and the q̇md, q̈md source (filtered (74)–(75) or analytic) chosen
//! separately for the output y (through q̃̇m = q̇md − q̇m) and for the network input
//! x̄f (q̃̇m and q̈md). With `f f 10 zoh` it is the rig's NAC and reproduces `fjr`'s
//! divergence times and RMS to the printed digits (see ../README.md).
//!
//! Usage: nac-replica SENSING Y NET LAMBDA DISCRETIZATION [V_SCALE [DURATION [SEED]]]
//!   SENSING: ideal | rig (quantization + average filter) | quant | avg
//!   Y, NET:  f (filtered) | a (analytic)
//!   DISCRETIZATION: zoh | tustin; V_SCALE default 0.1, DURATION 50 s, SEED 1.

use fjr_controller::{
    paper_rig, Controller, DerivativeFilter, Discretization, Fault, FlexibleParameters, Jet, Measurement, NacGains,
    RobotModel, TrackingErrors,
};
use fjr_plant::{
    run_closed_loop, EncoderConfig, FlexibleJointModel, PlantEffects, PlantParameters, PlantState, RunConfig, Sensing,
    Simulator, SimulatorConfig,
};
use fjr_robots::generated::Quanser2dof;
use fjr_robots::{JointJet, RigidDynamics, ScaledRegressor, SignalJet};
use nalgebra::{SMatrix, SVector};

type V2 = SVector<f64, 2>;

struct Rep {
    g: NacGains<2, 7, 10>,
    v: SMatrix<f64, 13, 10>,
    model: RobotModel<Quanser2dof, 2, 5>,
    first: DerivativeFilter<2, 1>,
    second: DerivativeFilter<2, 2>,
    theta: SVector<f64, 7>,
    w: SMatrix<f64, 10, 2>,
    y_filtered: bool,
    net_filtered: bool,
    fault: Option<Fault>,
}

fn sign(x: f64) -> f64 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else {
        0.0
    }
}

impl Controller<2> for Rep {
    fn name(&self) -> &'static str {
        "NACrep"
    }
    fn step(&mut self, m: &Measurement<2>, r: &Jet<2>) -> V2 {
        if self.fault.is_some() {
            return V2::zeros();
        }
        let g = &self.g;
        let o = &g.output;
        let (e, ed) = (r.q - m.ql, r.qd - m.qld);
        let phi = Quanser2dof::scaled_regressor(&m.ql, &m.qld, &r.qdd);
        let adapt = g.k_theta * (e * g.gamma + ed);
        let theta_d = g.gamma_theta.component_mul(&(phi.transpose() * adapt));
        let qmd = phi * self.theta + m.ql + o.kp * e + o.kd * ed;
        // analytic
        let Some(lj): Option<JointJet<2>> = self.model.link_jet(m) else {
            self.fault = Some(Fault::NonFiniteState);
            return V2::zeros();
        };
        let (edd, eddd) = (r.qdd - lj.qdd, r.qddd - lj.qddd);
        let a = SignalJet { value: r.qdd, d1: r.qddd, d2: r.qdddd };
        let pj = Quanser2dof::scaled_regressor_jet(&lj, &a);
        let theta_dd = g
            .gamma_theta
            .component_mul(&(pj.d1.transpose() * adapt + phi.transpose() * (g.k_theta * (ed * g.gamma + edd))));
        let qmd_d_a = phi * theta_d + pj.d1 * self.theta + m.qld + o.kp * ed + o.kd * edd;
        let qmd_dd_a =
            phi * theta_dd + pj.d1 * theta_d * 2.0 + pj.d2 * self.theta + lj.qdd + o.kp * edd + o.kd * eddd;
        // filtered
        let qmd_d_f = self.first.update(qmd);
        let qmd_dd_f = self.second.update(qmd);
        let qmd_d_y = if self.y_filtered { qmd_d_f } else { qmd_d_a };
        let (qmd_d_n, qmd_dd_n) = if self.net_filtered { (qmd_d_f, qmd_dd_f) } else { (qmd_d_a, qmd_dd_a) };
        let errors = TrackingErrors { ql: e, qm: qmd - m.qm, qld: ed, qmd: qmd_d_y - m.qmd };
        let y = o.output(&errors);
        let mut xf = SVector::<f64, 13>::zeros();
        for i in 0..2 {
            xf[i] = e[i];
            xf[2 + i] = qmd[i] - m.qm[i];
            xf[4 + i] = ed[i];
            xf[6 + i] = qmd_d_n[i] - m.qmd[i];
            xf[8 + i] = r.qdd[i];
            xf[10 + i] = qmd_dd_n[i];
        }
        xf[12] = 1.0;
        let sigma = (self.v.transpose() * xf).map(libm::tanh);
        let tau = self.w.transpose() * sigma + o.kp0 * y + g.delta * y.map(sign);
        let w_dot = SMatrix::<f64, 10, 10>::from_diagonal(&g.n)
            * (sigma * (g.alpha * y).transpose() - self.w * (g.kappa * y.norm()));
        self.theta += theta_d * 1e-3;
        self.w += w_dot * 1e-3;
        if !(tau.iter().all(|x| x.is_finite()) && self.w.iter().all(|x| x.is_finite())) {
            self.fault = Some(Fault::NonFiniteState);
            return V2::zeros();
        }
        tau
    }
    fn fault(&self) -> Option<Fault> {
        self.fault
    }
    fn reset(&mut self) {}
}

fn main() {
    let a: Vec<String> = std::env::args().collect();
    if a.len() < 6 {
        eprintln!("usage: nac-replica ideal|rig|quant|avg f|a f|a LAMBDA zoh|tustin [V_SCALE [DURATION [SEED]]]");
        std::process::exit(2);
    }
    let sensing = a[1].as_str();
    let y_f = a[2] == "f";
    let n_f = a[3] == "f";
    let lambda: f64 = a[4].parse().unwrap();
    let method = if a[5] == "tustin" { Discretization::Tustin } else { Discretization::Zoh };
    let vscale: f64 = a.get(6).map_or(0.1, |s| s.parse().unwrap());
    let dur: f64 = a.get(7).map_or(50.0, |s| s.parse().unwrap());
    let seed: u64 = a.get(8).map_or(1, |s| s.parse().unwrap());
    let mut g = NacGains::paper_rig();
    g.weights.scale = vscale;
    g.weights.seed = seed;
    let beta = Quanser2dof::nominal_base_parameters();
    let flex = FlexibleParameters::paper_rig();
    let mut rep = Rep {
        g,
        v: g.weights.draw(),
        model: RobotModel::new(beta, flex).unwrap(),
        first: DerivativeFilter::new(lambda, 1e-3, method).unwrap(),
        second: DerivativeFilter::new(lambda, 1e-3, method).unwrap(),
        theta: SVector::zeros(),
        w: SMatrix::zeros(),
        y_filtered: y_f,
        net_filtered: n_f,
        fault: None,
    };
    let quant = || Some(EncoderConfig::default());
    let effects = match sensing {
        "ideal" => PlantEffects::default(),
        "rig" => PlantEffects { quantization: quant(), sensing: Sensing::Rig, ..PlantEffects::default() },
        "quant" => PlantEffects { quantization: quant(), ..PlantEffects::default() },
        "avg" => PlantEffects { sensing: Sensing::Rig, ..PlantEffects::default() },
        _ => panic!("sensing"),
    };
    let sim = SimulatorConfig { effects, ..SimulatorConfig::default() };
    let plant_params = PlantParameters::<2, 5>::new(beta, flex).unwrap();
    let model = FlexibleJointModel::<Quanser2dof, 2, 5>::new(plant_params);
    let mut plant = Simulator::new(model, PlantState::at_rest(SVector::zeros()), &sim).unwrap();
    let log = run_closed_loop(&mut plant, &mut rep, &paper_rig(), dur, &RunConfig::default()).unwrap();
    let res = match (&log.divergence, &log.rms) {
        (Some(d), _) => format!("diverged at t = {:.3} s", d.t),
        (None, Some(r)) => format!("RMS {:.4} / {:.4}", r[0], r[1]),
        _ => "n/a".into(),
    };
    println!("{sensing} y:{} net:{} λ={lambda} {method:?} v_scale={vscale} seed={seed}: {res}", a[2], a[3]);
}
