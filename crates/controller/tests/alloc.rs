//! `step` allocates nothing, for every controller: a counting global allocator
//! (its own test binary, since the allocator is process-wide).

use fjr_controller::JointState;
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

use fjr_controller::{
    paper_rig, Ajtf, AjtfGains, Ann, AnnGains, Controller, Dcbd, DcbdGains, DerivativeSource,
    FlexibleParameters, Mb, MbGains, Measurement, Nac, NacGains, ReferenceTrajectory, Setup,
};
use fjr_robots::generated::Quanser2dof;
use fjr_robots::RigidDynamics;
use nalgebra::SVector;

struct Counting;
static ALLOCS: AtomicUsize = AtomicUsize::new(0);

#[allow(unsafe_code)]
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCS.fetch_add(1, Ordering::SeqCst);
        // SAFETY: forwarded unchanged to the system allocator.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: forwarded unchanged to the system allocator.
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn allocations_in_steps<C: Controller<2>>(mut c: C) -> usize {
    let traj = paper_rig();
    let before = ALLOCS.load(Ordering::SeqCst);
    for k in 0..200 {
        let t = k as f64 * 1e-3;
        let q = SVector::from([0.01 * t, -0.02 * t]);
        let m = Measurement { t, state: JointState { ql: q, qld: q, qm: q * 1.01, qmd: q } };
        std::hint::black_box(c.step(&m, &traj.jet(t)));
    }
    ALLOCS.load(Ordering::SeqCst) - before
}

#[test]
fn no_controller_allocates_in_step() {
    let beta = Quanser2dof::nominal_base_parameters();
    for source in [DerivativeSource::Analytic, DerivativeSource::Filtered] {
        let s = Setup::nominal::<Quanser2dof>(FlexibleParameters::described::<Quanser2dof, 5>().unwrap()).with_derivatives(source);
        let counts = [
            allocations_in_steps(Mb::<Quanser2dof, 2, 5>::new(MbGains::paper_rig(), s).unwrap()),
            allocations_in_steps(Nac::<Quanser2dof, 2, 5, 7, 10, 13>::new(NacGains::paper_rig(), s).unwrap()),
            allocations_in_steps(Dcbd::<Quanser2dof, 2, 5>::new(DcbdGains::paper_rig(), s).unwrap()),
            allocations_in_steps(Ajtf::<Quanser2dof, 2, 5>::new(AjtfGains::paper_rig(&beta), s).unwrap()),
            allocations_in_steps(Ann::<Quanser2dof, 2, 5, 10>::new(AnnGains::paper_rig(), s).unwrap()),
        ];
        assert_eq!(counts, [0; 5], "{source:?}: MB, NAC, DC-BD, AJTF, ANN");
    }
}
