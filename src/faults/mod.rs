//! Sensor and actuator fault channels (SPEC §2) and the fault signals φ(t) a user can inject.
//!
//! A fault is always expressed as a signal φ = [φp; φv; φa] entering through fixed channel matrices:
//! `q̄ = q + Fp·φp`, `q̄' = q' + Fv·φv`, `u_applied = u + Fa·φa`. The scenarios of [`scenario`]
//! produce φ(t); [`table`] reads and writes φ(t) as an fmpy input CSV.

pub mod channel;
pub mod noise;
pub mod scenario;
pub mod table;

pub use channel::{Channel, ChannelGroup, FaultChannels, FaultVector};
pub use scenario::{FaultProcess, FaultSpec};
pub use table::FaultTable;
