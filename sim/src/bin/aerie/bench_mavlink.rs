//! `aerie bench mavlink`: the agent's `MavlinkVehicle` flying `aerie sitl` on loopback UDP, in
//! one process. It hovers in offboard for `--seconds` and prints one `name: value` line per
//! figure: the setpoint stream's rate and interval jitter, command-to-ACK latency (DO_SET_MODE
//! OFFBOARD while already in it, `--commands` times) and telemetry-to-state latency
//! (LOCAL_POSITION_NED from the twin's send, stamped in wall milliseconds, to the adapter's
//! state; the stamp is truncated to the millisecond, so the figure is high by up to 1 ms).

use aerie_agent::flying::mavlink::modes::px4;
use aerie_agent::flying::mavlink::{MavlinkConfig, MavlinkVehicle};
use aerie_agent::flying::vehicle::Vehicle;
use aerie_agent::flying::vehicle::VehicleError;
use aerie_agent::indoor::world::World;
use aerie_sim::sitl::proxy::DroppingProxy;
use aerie_sim::sitl::{px4::LAND_AFTER_LOSS_HOLD_S, SitlConfig, SitlThread};
use anyhow::Context;
use clap::Args;
use mavlink::dialects::ardupilotmega::MavCmd;
use std::time::{Duration, Instant};

#[derive(Args)]
pub struct MavlinkBenchArgs {
    /// Wall seconds of offboard hover to measure the stream and telemetry over.
    #[arg(long, default_value_t = 10.0)]
    seconds: f64,
    /// Acknowledged commands to time.
    #[arg(long, default_value_t = 200)]
    commands: usize,
    /// Setpoints per second.
    #[arg(long, default_value_t = 30.0)]
    rate: f64,
    /// Flights whose link is cut for 3 s in hover (each about 12 s): the recovery figures.
    #[arg(long, default_value_t = 3)]
    cut_runs: usize,
}

fn percentile(sorted: &[f64], q: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    sorted[((sorted.len() - 1) as f64 * q).round() as usize]
}

fn sorted(mut v: Vec<f64>) -> Vec<f64> {
    v.sort_by(f64::total_cmp);
    v
}

pub fn run(a: MavlinkBenchArgs) -> anyhow::Result<()> {
    anyhow::ensure!(
        a.seconds.is_finite() && (1.0..=600.0).contains(&a.seconds),
        "--seconds must be from 1 to 600"
    );
    let world = World::demo_room();
    let epoch = Instant::now();
    let config = SitlConfig {
        stamp_epoch: Some(epoch),
        ..SitlConfig::default()
    };
    let twin = SitlThread::spawn(world, "udpin:127.0.0.1:0", config)?;
    let at = twin.local_addr.context("the twin's UDP address")?;
    let frame = twin.frame;

    let result = (|| -> anyhow::Result<()> {
        let config = MavlinkConfig {
            frame,
            setpoint_rate_hz: a.rate,
            ..MavlinkConfig::default()
        };
        let mut v = MavlinkVehicle::connect(&format!("udpout:{at}"), config)?;
        hover(&mut v)?;

        // The stream and the telemetry, while the agent only waits.
        let from_s = v.stats().setpoint_sent_s.back().copied().unwrap_or(0.0);
        let mut telemetry_ms = Vec::new();
        let mut last_boot_ms = None;
        let end = Instant::now() + Duration::from_secs_f64(a.seconds);
        while Instant::now() < end {
            if let Some((arrived, boot_ms)) = v.last_position_probe() {
                if last_boot_ms != Some(boot_ms) {
                    last_boot_ms = Some(boot_ms);
                    let sent = epoch + Duration::from_millis(u64::from(boot_ms));
                    telemetry_ms.push(arrived.saturating_duration_since(sent).as_secs_f64() * 1e3);
                }
            }
            std::thread::sleep(Duration::from_micros(500));
        }
        let stats = v.stats();
        let sends: Vec<f64> = stats
            .setpoint_sent_s
            .iter()
            .copied()
            .filter(|t| *t > from_s)
            .collect();
        let nominal_ms = 1e3 / a.rate;
        let intervals: Vec<f64> = sends.windows(2).map(|w| (w[1] - w[0]) * 1e3).collect();
        let jitter = sorted(intervals.iter().map(|i| (i - nominal_ms).abs()).collect());
        let span_s = sends.last().unwrap_or(&0.0) - sends.first().unwrap_or(&0.0);

        // Command to ACK.
        let mut ack_ms = Vec::new();
        for _ in 0..a.commands {
            let latency_s = v.command_long(
                "set mode OFFBOARD",
                MavCmd::MAV_CMD_DO_SET_MODE,
                [1.0, 6.0, 0.0, 0.0, 0.0, 0.0, 0.0],
            )?;
            ack_ms.push(latency_s * 1e3);
        }
        let ack_ms = sorted(ack_ms);
        let telemetry_ms = sorted(telemetry_ms);
        v.land()?;

        println!(
            "setpoint_rate_hz: {:.2}",
            (sends.len().max(1) - 1) as f64 / span_s.max(1e-9)
        );
        println!("setpoint_interval_nominal_ms: {nominal_ms:.2}");
        println!("setpoint_jitter_p50_ms: {:.3}", percentile(&jitter, 0.5));
        println!("setpoint_jitter_p99_ms: {:.3}", percentile(&jitter, 0.99));
        println!(
            "setpoint_jitter_max_ms: {:.3}",
            jitter.last().unwrap_or(&f64::NAN)
        );
        println!("setpoints_measured: {}", sends.len());
        println!("command_to_ack_p50_ms: {:.3}", percentile(&ack_ms, 0.5));
        println!("command_to_ack_p99_ms: {:.3}", percentile(&ack_ms, 0.99));
        println!("commands_measured: {}", ack_ms.len());
        println!(
            "telemetry_to_state_p50_ms: {:.3}",
            percentile(&telemetry_ms, 0.5)
        );
        println!(
            "telemetry_to_state_p99_ms: {:.3}",
            percentile(&telemetry_ms, 0.99)
        );
        println!("telemetry_frames_measured: {}", telemetry_ms.len());
        Ok(())
    })();
    twin.stop()?;
    result?;
    if a.cut_runs > 0 {
        recovery(a.cut_runs)?;
    }
    Ok(())
}

/// Arms, climbs to 0.8 m and holds in offboard where it took off.
fn hover(v: &mut MavlinkVehicle) -> anyhow::Result<()> {
    while v.state().is_err() {
        v.advance(0.01)?;
    }
    let home = v.state()?.position_m;
    v.arm()?;
    v.take_off(0.8)?;
    let climb_until = Instant::now() + Duration::from_secs(20);
    while (v.state()?.position_m[2] - 0.8).abs() > 0.1 {
        anyhow::ensure!(Instant::now() < climb_until, "the twin did not climb");
        v.advance(0.02)?;
    }
    v.go_to([home[0], home[1], 0.8])?;
    v.advance(0.5)?;
    Ok(())
}

/// Cuts the link for 3 s in hover, `runs` times: when the agent reported the loss, when the
/// twin held and when it landed (seen by the proxy, which reads what it drops).
fn recovery(runs: usize) -> anyhow::Result<()> {
    let hold_mode = px4::custom_mode(px4::MAIN_AUTO, px4::AUTO_LOITER);
    let land_mode = px4::custom_mode(px4::MAIN_AUTO, px4::AUTO_LAND);
    let (mut lost_s, mut hold_s, mut land_s) = (Vec::new(), Vec::new(), Vec::new());
    let mut ok = 0;
    for _ in 0..runs {
        let twin = SitlThread::spawn(
            World::demo_room(),
            "udpin:127.0.0.1:0",
            SitlConfig::default(),
        )?;
        let proxy = DroppingProxy::new(twin.local_addr.context("the twin's UDP address")?)?;
        let config = MavlinkConfig {
            frame: twin.frame,
            ..MavlinkConfig::default()
        };
        let mut v = MavlinkVehicle::connect(&format!("udpout:127.0.0.1:{}", proxy.port), config)?;
        hover(&mut v)?;
        let cut_at = Instant::now();
        proxy.set_cut(true);
        let lost = loop {
            match v.advance(0.01) {
                Ok(_) if cut_at.elapsed() < Duration::from_secs(3) => {}
                Ok(_) => break None,
                Err(VehicleError::LinkLost { .. }) => break Some(cut_at.elapsed().as_secs_f64()),
                Err(e) => return Err(e.into()),
            }
        };
        std::thread::sleep(Duration::from_secs(3).saturating_sub(cut_at.elapsed()));
        proxy.set_cut(false);
        let deadline = Instant::now() + Duration::from_secs(10);
        let landed = loop {
            let s = v.state()?;
            if s.on_ground && !s.armed {
                break true;
            }
            if Instant::now() > deadline {
                break false;
            }
            std::thread::sleep(Duration::from_millis(20));
        };
        let after = |mode: u32| {
            proxy
                .modes_seen()
                .iter()
                .find(|(t, m)| *t > cut_at && *m == mode)
                .map(|(t, _)| t.duration_since(cut_at).as_secs_f64())
        };
        let (hold, land) = (after(hold_mode), after(land_mode));
        if let (Some(l), Some(h), Some(d)) = (lost, hold, land) {
            lost_s.push(l);
            hold_s.push(h);
            land_s.push(d - h);
            // The target: a hold within 1.5 s of the cut (the twin beats at once on a
            // mode change), then a landing.
            if landed && h <= 1.5 {
                ok += 1;
            }
        }
        drop(v);
        drop(proxy);
        twin.stop()?;
    }
    let max = |v: &[f64]| v.iter().copied().fold(f64::NAN, f64::max);
    let min = |v: &[f64]| v.iter().copied().fold(f64::NAN, f64::min);
    println!("link_cut_runs: {runs}");
    println!("link_cut_runs_held_and_landed: {ok}");
    println!("link_lost_reported_max_s: {:.3}", max(&lost_s));
    println!("link_cut_to_hold_heartbeat_max_s: {:.3}", max(&hold_s));
    println!("link_cut_hold_to_land_heartbeat_min_s: {:.3}", min(&land_s));
    println!("link_cut_hold_to_land_heartbeat_max_s: {:.3}", max(&land_s));
    println!("link_cut_documented_land_after_hold_s: {LAND_AFTER_LOSS_HOLD_S:.1}");
    Ok(())
}
