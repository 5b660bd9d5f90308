//! Property 3 (eqs (10)–(11)), the Christoffel structure of C and Assumption 1
//! (eq (12); Φθ = K⁻¹Yβ) on the compiled generated code of every shipped robot.

use fjr_verification::identities::worst_residuals;

#[test]
fn property3_and_assumption1_on_every_generated_robot() {
    macro_rules! each {
        ($m:ident, $t:ident, $n:literal, $p:literal, $s:literal) => {
            let worst = worst_residuals::<fjr_robots::generated::$t, $n, $p, $s>(48, 1);
            println!(
                "{:<14} worst relative residuals over 48 states: skew (10) {:.1e}, split (11) {:.1e}, Christoffel {:.1e}, Yβ {:.1e}, Φθ (12) {:.1e}",
                stringify!($m), worst.skew, worst.split, worst.christoffel, worst.regressor, worst.scaled
            );
            assert!(worst.worst() < 1e-9, "{}: {worst:?}", stringify!($m));
        };
    }
    fjr_robots::for_each_robot!(each);
}
