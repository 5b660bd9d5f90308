//! The gain conditions of Sec. 4.3 and the constants of the robot's model they use,
//! for any generated robot:
//!
//! * [`conditions`]: the conditions (52)–(54), (61), (67)–(69) as rows (left, right,
//!   holds) for a NAC's gains and a robot's [`conditions::Constants`];
//! * [`constants`]: Property 1 (λmin, λmax of M), Property 2 (kC1, eq (9)) and the
//!   reference-speed bound ‖q̇ld‖, computed from the generated dynamics;
//! * [`search`]: dense-grid + golden-section extremization on an interval.

pub mod conditions;
pub mod constants;
pub mod search;
