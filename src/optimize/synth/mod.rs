//! Synthesis: N optimizer runs in lockstep on the object (or a simplified proxy of
//! it); every local optimum found closed ([`crate::optimize::close`], on the proxy when there is
//! one, pressing shallower by its deviation) and scored on the full object with every
//! reading; grasps with a contact outside the area of
//! interest dropped; the N best distinct sound grasps kept. While fewer than N are
//! sound, another round of N runs searches (at most [`MAX_ROUNDS`]).
//!
//! In stages over plain rows: [`rounds`] drives; [`closing`] closes and scores a
//! round's optima into the pool; [`selection`] ranks the pool and picks; [`types`]
//! holds what goes in and comes out.

mod closing;
mod rounds;
mod selection;
mod types;

pub use rounds::synthesize;
pub use types::{
    CLOSED_PER_GRASP, HoldTest, MAX_ROUNDS, MIN_CHOICE, NO_FORCE_CLOSURE, NO_HOLD, Proxy, Require, SynthConfig,
    SynthInput, SynthResult, Synthesized, Tally, UNSETTLED_NO_FORCE_CLOSURE, UNSOUND, UNSTABLE, evaluate_points,
    is_sound, run_seed,
};
