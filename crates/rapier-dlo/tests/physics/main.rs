//! The rope as a physical object, through the library's own API: stretch and the taut rope,
//! end conditions, friction, nails, grippers, obstacle shapes, a light cable, blow-ups, and
//! scenes refused.
//!
//! One test binary per group, so the tests link the crates once per group rather than once per
//! file; each module is one behaviour.

#[path = "../common/mod.rs"]
mod common;

mod bad_scenes;
mod blow_up;
mod driven_ends;
mod end_conditions;
mod friction;
mod grippers;
mod light_cable;
mod nail;
mod obstacle_shapes;
mod other_rods;
mod stretch;
mod taut_rope;
mod twist_buckling;
