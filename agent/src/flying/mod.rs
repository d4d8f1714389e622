//! The flying layer: the one `Plan` type both planners return (`plan`), the `Vehicle` trait
//! every drone sits behind (`vehicle`: the twin, a real drone over MAVLink, a recorded
//! flight), the executive that flies a plan on any vehicle (`executive`), and the MAVLink
//! adapter for real autopilots (`mavlink`, feature `mavlink`). It knows no domain: the indoor
//! and outdoor sides build plans for it, never the other way round.

pub mod executive;
#[cfg(feature = "mavlink")]
pub mod mavlink;
pub mod plan;
pub mod vehicle;
