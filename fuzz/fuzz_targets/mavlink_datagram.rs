//! Datagrams off a MAVLink link, as `MavlinkVehicle` reads them: every byte is a frame or
//! counted garbage, and each frame, whatever it claims, goes into the telemetry without a
//! panic (the link test feeds noise and truncated frames; this feeds everything else).
#![no_main]
use aerie_agent::mavlink::link::{decode_datagram, LinkCounters};
use aerie_agent::mavlink::telemetry::Telemetry;
use libfuzzer_sys::fuzz_target;
use std::sync::atomic::Ordering;

fuzz_target!(|data: &[u8]| {
    let counters = LinkCounters::default();
    let frames = decode_datagram(data, None, &counters);
    let garbage = counters.garbage_bytes.load(Ordering::Relaxed) as usize;
    assert!(garbage <= data.len());
    // A MAVLink 1 frame is at least 8 bytes: the frames found cannot claim more than the rest.
    assert!(frames.len() * 8 <= data.len() - garbage);
    let mut telemetry = Telemetry::default();
    for (i, f) in frames.iter().enumerate() {
        let system_id = u8::try_from(f.header.system_id).unwrap_or(0);
        telemetry.apply(system_id, f.header.component_id, None, &f.message, i as f64, None);
    }
    let _ = telemetry.on_ground();
});
