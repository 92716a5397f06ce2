//! Packets of events, each with one camera pose.

use nalgebra::Isometry3;

use crate::pose::Trajectory;
use crate::Event;

/// How events are grouped into packets.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PacketOptions {
    /// Events per packet (1024 in EMVS and Eventor). 0 is treated as 1.
    pub size: usize,
    /// The index, within a packet, of the event whose timestamp gives the
    /// packet's pose (512). Clamped to `size - 1`.
    pub pose_index: usize,
    /// Keep only events with `start <= t <= end`, if given.
    pub window: Option<(f64, f64)>,
}

impl Default for PacketOptions {
    fn default() -> Self {
        PacketOptions { size: 1024, pose_index: 512, window: None }
    }
}

/// A packet: `size` consecutive events and the pose of the camera at
/// `pose_time`, the timestamp of its event `pose_index`.
#[derive(Debug, Clone, PartialEq)]
pub struct Packet {
    /// The events, in input order.
    pub events: Vec<Event>,
    /// The timestamp of event `pose_index`.
    pub pose_time: f64,
    /// T_w_c at `pose_time`.
    pub t_w_c: Isometry3<f64>,
}

/// Events that were not put into packets, by reason. Each event is counted
/// once, under the first reason that applies, in this order.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct SkipStats {
    /// Events outside the trajectory's time span (no pose for them).
    pub outside_trajectory: u64,
    /// Events outside the time window of [`PacketOptions::window`].
    pub outside_window: u64,
    /// Events of the last, incomplete packet (fewer than `size`), dropped.
    pub partial_packet: u64,
}

impl SkipStats {
    /// All events skipped.
    pub fn total(&self) -> u64 {
        self.outside_trajectory + self.outside_window + self.partial_packet
    }
}

/// Groups `events` (sorted by time) into packets of `opts.size`: events
/// outside the time window, then those outside the trajectory's span, are
/// dropped and counted, then consecutive runs of `size` events form packets,
/// each with the pose at the timestamp of its event `pose_index`. A last
/// partial packet is dropped and its events counted.
pub fn make_packets(events: &[Event], traj: &Trajectory, opts: &PacketOptions) -> (Vec<Packet>, SkipStats) {
    let size = opts.size.max(1);
    let pose_index = opts.pose_index.min(size - 1);
    let mut stats = SkipStats::default();
    let (t0, t1) = traj.time_span();
    let mut kept: Vec<Event> = Vec::with_capacity(events.len());
    for e in events {
        if let Some((a, b)) = opts.window {
            if !(e.t >= a && e.t <= b) {
                stats.outside_window += 1;
                continue;
            }
        }
        if !(e.t >= t0 && e.t <= t1) {
            stats.outside_trajectory += 1;
            continue;
        }
        kept.push(*e);
    }
    let n_full = kept.len() / size;
    stats.partial_packet = (kept.len() - n_full * size) as u64;
    let mut packets = Vec::with_capacity(n_full);
    for chunk in kept.chunks_exact(size) {
        let pose_time = chunk[pose_index].t;
        // Inside the span by construction.
        let Some(t_w_c) = traj.pose_at(pose_time) else {
            stats.outside_trajectory += size as u64;
            continue;
        };
        packets.push(Packet { events: chunk.to_vec(), pose_time, t_w_c });
    }
    (packets, stats)
}
