//! Property 3 (eqs (10)–(11)), the Christoffel structure of C and Assumption 1
//! (eq (12); Φθ = K⁻¹Yβ) on the compiled generated code of every shipped robot.

use fjr_robots::visit_every_robot;
use fjr_verification::identities::WorstResiduals;

#[test]
fn property3_and_assumption1_on_every_generated_robot() {
    for (robot, worst) in visit_every_robot(&mut WorstResiduals { cases: 48, seed: 1 }) {
        println!(
            "{robot:<14} worst relative residuals over 48 states: skew (10) {:.1e}, split (11) {:.1e}, Christoffel {:.1e}, Yβ {:.1e}, Φθ (12) {:.1e}",
            worst.skew, worst.split, worst.christoffel, worst.regressor, worst.scaled
        );
        assert!(worst.worst() < 1e-9, "{robot}: {worst:?}");
    }
}
