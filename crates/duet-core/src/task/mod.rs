//! The protocol: trials and their outcomes, sequences of trials with the placement rules, and
//! per-cycle traces. The only module that knows both the world and the controllers.

pub mod record;
pub mod scripted;
pub mod sequence;
pub mod trial;

pub use record::{Trace, TraceRow};
pub use sequence::Sequence;
pub use trial::{Outcome, TrialRules, TrialState};
