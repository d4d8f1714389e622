//! Asks wgpu for an adapter the way bevy's renderer will, before bevy starts: bevy panics when
//! it finds none, and a panic caught with a process-wide hook swapped in is a race under
//! parallel tests. The answer also gives the largest texture the adapter takes, which bounds
//! image sizes and the floor texture.

use bevy::tasks::block_on;
use std::sync::OnceLock;
use wgpu::{Backends, Instance, InstanceDescriptor, PowerPreference, RequestAdapterOptions};

/// What the renderer needs to know about the adapter bevy will pick.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct AdapterFacts {
    pub name: String,
    /// The largest width or height of a 2D texture (and so of a rendered image).
    pub max_texture_side: u32,
}

/// The adapter, found once per process (creating a Vulkan instance takes a while); the error
/// says why there is none.
pub fn adapter() -> Result<&'static AdapterFacts, String> {
    static FACTS: OnceLock<Result<AdapterFacts, String>> = OnceLock::new();
    FACTS.get_or_init(probe).as_ref().map_err(Clone::clone)
}

fn probe() -> Result<AdapterFacts, String> {
    // The same environment overrides bevy's `WgpuSettings` honours.
    let mut desc = InstanceDescriptor::new_without_display_handle_from_env();
    desc.backends = Backends::from_env().unwrap_or(Backends::all());
    let instance = Instance::new(desc);
    let force_fallback_adapter = std::env::var("WGPU_FORCE_FALLBACK_ADAPTER")
        .is_ok_and(|v| !(v.is_empty() || v == "0" || v == "false"));
    let adapter = block_on(instance.request_adapter(&RequestAdapterOptions {
        power_preference: PowerPreference::from_env().unwrap_or(PowerPreference::HighPerformance),
        compatible_surface: None,
        force_fallback_adapter,
    }))
    .map_err(|e| e.to_string())?;
    Ok(AdapterFacts {
        name: adapter.get_info().name,
        max_texture_side: adapter.limits().max_texture_dimension_2d,
    })
}
