//! The quantized engine's reconstruction of a whole run: the float
//! engine's packets, reference views and geometry, then, per view, the
//! quantized packets ([`crate::quantized::quantize_packets`]), their DSI from
//! a [`VoteEngine`] (the quantized engine's [`crate::quantized::quantized_dsi`]
//! by default, or the RTL in `slamhdl-engines`) and the shared detection.
//! Apart from `quantized.rs` (the arithmetic) and `vote_engine.rs` (where a
//! DSI comes from), so that neither imports the other's user.

use std::time::Instant;

use slamhdl_events::{Event, Trajectory};

use crate::config::EmvsConfig;
use crate::quantized::{check_shape, quantize_packets, quantize_rect, QuantCounts, QuantizedPacket};
use crate::reconstruct::{
    detect_view, packets_and_views, prepare_packets, Camera, DsiSetup, Progress, Reconstruction, ReconstructError,
    ViewReconstruction,
};
use crate::vote_engine::{HardwareRun, Quantized, ViewVotes, VoteEngine};

/// The quantized engine's reconstruction: the shared [`Reconstruction`]
/// (`u16` DSIs) and, per view, the quantized packets (for
/// `--dump-packets`) and the counters.
#[derive(Debug, Clone)]
pub struct QuantizedReconstruction {
    /// Views, skips, setup (as the float engine's).
    pub rec: Reconstruction<u16>,
    /// Per view, its quantized packets.
    pub packets: Vec<Vec<QuantizedPacket>>,
    /// Per view, its counters.
    pub counts: Vec<QuantCounts>,
    /// Per view, the hardware engine's cycle counts (`None` on the host).
    pub hardware: Vec<Option<HardwareRun>>,
}

/// The full quantized-engine reconstruction: the float engine's packets,
/// reference views and geometry ([`prepare_packets`]), then
/// [`quantize_packets`], [`crate::quantized::quantized_dsi`] and the shared detection.
pub fn reconstruct_quantized(
    cfg: &EmvsConfig,
    threads: usize,
    cam: &Camera,
    traj: &Trajectory,
    events: &[Event],
    progress: Progress<'_>,
) -> Result<QuantizedReconstruction, ReconstructError> {
    reconstruct_quantized_with(cfg, threads, cam, traj, events, progress, &Quantized)
}

/// [`reconstruct_quantized`] with the DSI of each view from `engine`
/// instead of [`crate::quantized::quantized_dsi`] (the hardware engines; see
/// [`crate::vote_engine`]).
pub fn reconstruct_quantized_with(
    cfg: &EmvsConfig,
    threads: usize,
    cam: &Camera,
    traj: &Trajectory,
    events: &[Event],
    progress: Progress<'_>,
    engine: &dyn VoteEngine,
) -> Result<QuantizedReconstruction, ReconstructError> {
    let Progress { on_view, tick } = progress;
    let setup = DsiSetup::new(cfg, cam.fx());
    check_shape(&setup.shape).map_err(ReconstructError::Quantized)?;
    let (packets, skipped, segments) = packets_and_views(cfg, traj, events)?;
    let lut_q = quantize_rect(&cam.rect);
    let mut views = Vec::with_capacity(segments.len());
    let mut all_packets = Vec::with_capacity(segments.len());
    let mut all_counts = Vec::with_capacity(segments.len());
    let mut all_hardware = Vec::with_capacity(segments.len());
    for (i, (t, t_w_rv, range)) in segments.into_iter().enumerate() {
        on_view(i, setup.shape.dim_z as u64);
        let t0 = Instant::now();
        let (prepared, mut votes) = prepare_packets(&setup, cam, &t_w_rv, &packets[range]);
        let geometry_degenerate = votes.degenerate_packets;
        let (qp, mut counts, deg_events, outside) = quantize_packets(&lut_q, cam.width, cam.height, &prepared);
        let ViewVotes { dsi, counts: c2, hardware, .. } =
            engine.vote(setup.shape, &qp, threads, tick).map_err(ReconstructError::Quantized)?;
        let vote_seconds = t0.elapsed().as_secs_f64();
        counts.degenerate_packet += geometry_degenerate;
        counts.plane_overflow = c2.plane_overflow;
        counts.nonpositive_w = c2.nonpositive_w;
        counts.canonical_out_of_range = c2.canonical_out_of_range;
        counts.votes = c2.votes;
        counts.saturated_voxels = c2.saturated_voxels;
        let quantize_degenerate = counts.degenerate_packet - geometry_degenerate;
        votes.packets -= quantize_degenerate;
        votes.events -= deg_events;
        votes.degenerate_packets += quantize_degenerate;
        votes.degenerate_events += deg_events;
        votes.outside_sensor = outside;
        let t1 = Instant::now();
        let (detection, points, n) = detect_view(cfg, &setup, &dsi);
        let detect_seconds = t1.elapsed().as_secs_f64();
        views.push(ViewReconstruction {
            reference_time: t,
            t_w_rv,
            dsi,
            detection,
            points,
            points_before_filter: n,
            votes,
            vote_seconds,
            detect_seconds,
        });
        all_packets.push(qp);
        all_counts.push(counts);
        all_hardware.push(hardware);
    }
    Ok(QuantizedReconstruction {
        rec: Reconstruction { views, skipped, packets: packets.len() as u64, setup },
        packets: all_packets,
        counts: all_counts,
        hardware: all_hardware,
    })
}
