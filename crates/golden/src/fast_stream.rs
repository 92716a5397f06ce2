//! Beat-level model of the FAST detector's AXI4-Stream behaviour
//! (`docs/fast.md`, "Stream behaviour").
//!
//! # Rules
//!
//! The input is a stream of 8-bit pixels in raster order; the frame size
//! `W x H` is fixed. Each input beat is handled as follows.
//!
//! * A beat with `tuser = 1` **opens** a frame. If a frame was open, that frame
//!   is **aborted** first (a framing error: `tuser` on a beat that is not the
//!   first of a frame). The threshold port is sampled on the opening beat; 0
//!   selects the configured default threshold.
//! * While a frame is open, the beat is its next pixel `k` (at `x = k mod W`).
//!   If `tlast` differs from "`x == W - 1`" (early `tlast` or missing `tlast`),
//!   the frame is aborted (a framing error) and the beat is discarded; otherwise
//!   the pixel is **accepted**. When `W * H` pixels have been accepted the
//!   frame **ends cleanly**.
//! * While no frame is open, beats without `tuser` are discarded. The first
//!   one discarded after a frame that ended cleanly counts as a framing error;
//!   beats discarded after an abort do not count again.
//! * After reset no frame is open and discarded beats are **not** counted until
//!   a frame has ended cleanly. (`docs/fast.md` names only the two cases above;
//!   this model treats reset like an abort, i.e. a stream joined mid-frame is
//!   silently skipped up to its first `tuser`.)
//! * One beat can hold two framing errors: a `tuser` beat mid-frame aborts the
//!   open frame (one error) and, if its `tlast` is wrong for pixel `(0, 0)`,
//!   also aborts the frame it opens (a second error).
//! * `framing_errors` counts framing errors, saturating at 65535.
//!
//! Outputs: a frame that ends cleanly produces all its `W * H` output beats
//! ([`crate::fast::detect`] with its sampled threshold). A frame aborted after
//! `j` accepted pixels produces exactly its first `max(0, j - (3W + 3))` output
//! beats. A frame still open when the input ends has produced the same number
//! so far, and they are included. The output beat of pixel `(0, 0)` has
//! `tuser = 1`, that of every pixel `(W - 1, y)` has `tlast = 1`. Output beats of
//! successive frames follow each other in frame order.

use crate::fast::{pixel_result, FastParams};
use crate::pgm::GrayImage;

/// One input beat.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct InBeat {
    /// The pixel intensity (`tdata[7:0]`).
    pub pixel: u8,
    /// Start of frame.
    pub tuser: bool,
    /// End of line.
    pub tlast: bool,
    /// The value of the `threshold[7:0]` input port while this beat is
    /// presented; only meaningful on the beat that opens a frame.
    pub threshold_port: u8,
}

/// One output beat.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct OutBeat {
    pub corner: bool,
    /// 12-bit score (`V` when `corner`, else 0).
    pub score: u16,
    /// Set on the beat of pixel `(0, 0)`.
    pub tuser: bool,
    /// Set on the beats of pixels `(W - 1, y)`.
    pub tlast: bool,
}

impl OutBeat {
    /// `m_axis_corners_tdata[15:0]`: bits 11..0 `score`, bit 12 `corner`,
    /// bits 15..13 zero.
    pub fn tdata(&self) -> u16 {
        (self.score & 0x0FFF) | (u16::from(self.corner) << 12)
    }
}

/// Everything the stream produces for a sequence of input beats.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct StreamResult {
    /// The output beats, in order.
    pub out: Vec<OutBeat>,
    /// The framing error counter at the end (saturates at 65535).
    pub framing_errors: u16,
}

/// The number of input pixels the detector needs beyond pixel `k` before it
/// can emit pixel `k`'s output: `3W + 3` (the 7x7 window around `k` ends at
/// raster index `k + 3W + 3`).
pub fn lookahead(width: usize) -> usize {
    3 * width + 3
}

/// Where the model is between beats.
enum State {
    /// No frame open; the next discarded beat is not counted (after reset,
    /// after an abort).
    Discarding,
    /// No frame open after a frame ended cleanly; the next discarded beat is
    /// counted.
    IdleAfterCleanEnd,
    /// A frame is open: its accepted pixels so far and its threshold.
    Open { pixels: Vec<u8>, threshold: u8 },
}

struct Model {
    width: usize,
    height: usize,
    arc_length: u32,
    default_threshold: u8,
    state: State,
    result: StreamResult,
}

impl Model {
    fn count_error(&mut self) {
        self.result.framing_errors = self.result.framing_errors.saturating_add(1);
    }

    /// Appends the output beats of the first `count` pixels of a frame whose
    /// accepted pixels are `pixels`.
    ///
    /// Pixels not yet accepted are set to 0 in the image handed to the
    /// per-pixel function. They never influence the beats emitted: a pixel
    /// `k = y * W + x` depends only on the pixels of its circle (if it is a
    /// candidate, rows `y - 3 ..= y + 3`, columns `x - 3 ..= x + 3`), whose
    /// largest raster index is at most `(y + 3) * W + (x + 3) = k + 3W + 3`;
    /// beats are emitted only for `k < count <= pixels.len() - (3W + 3)`, so
    /// every pixel they need is among those accepted.
    fn emit(&mut self, pixels: &[u8], threshold: u8, count: usize) {
        if count == 0 {
            return;
        }
        assert!(count == self.width * self.height || count + lookahead(self.width) <= pixels.len());
        let mut full = pixels.to_vec();
        full.resize(self.width * self.height, 0);
        let img = GrayImage::new(self.width, self.height, full);
        let params = FastParams {
            arc_length: self.arc_length,
            threshold,
        };
        for k in 0..count {
            let (x, y) = (k % self.width, k / self.width);
            let r = pixel_result(&img, x, y, &params);
            self.result.out.push(OutBeat {
                corner: r.corner,
                score: r.score,
                tuser: k == 0,
                tlast: x == self.width - 1,
            });
        }
    }

    /// Emits what a frame with `pixels` accepted produces when it is aborted
    /// (or still open at the end of the input).
    fn emit_partial(&mut self, pixels: &[u8], threshold: u8) {
        let count = pixels.len().saturating_sub(lookahead(self.width));
        self.emit(pixels, threshold, count);
    }

    /// Aborts the open frame, if any: emits its partial output and counts the
    /// framing error. Leaves the state `Discarding`.
    fn abort(&mut self) {
        if let State::Open { pixels, threshold } =
            std::mem::replace(&mut self.state, State::Discarding)
        {
            self.emit_partial(&pixels, threshold);
            self.count_error();
        }
    }

    fn beat(&mut self, b: &InBeat) {
        if b.tuser {
            // tuser on a beat that is not the first of the open frame.
            if matches!(self.state, State::Open { .. }) {
                self.abort();
            }
            let threshold = if b.threshold_port == 0 {
                self.default_threshold
            } else {
                b.threshold_port
            };
            self.state = State::Open {
                pixels: Vec::with_capacity(self.width * self.height),
                threshold,
            };
            // The beat is now the first pixel of the new frame: checked below.
        }
        match &mut self.state {
            State::Discarding => {}
            State::IdleAfterCleanEnd => {
                self.count_error();
                self.state = State::Discarding;
            }
            State::Open { pixels, threshold } => {
                let x = pixels.len() % self.width;
                let last_of_line = x == self.width - 1;
                if b.tlast != last_of_line {
                    self.abort(); // the beat is discarded
                } else {
                    pixels.push(b.pixel);
                    if pixels.len() == self.width * self.height {
                        let (pixels, threshold) = (std::mem::take(pixels), *threshold);
                        self.emit(&pixels, threshold, self.width * self.height);
                        self.state = State::IdleAfterCleanEnd;
                    }
                }
            }
        }
    }
}

/// Runs the stream model from reset over `beats`, for a detector generated
/// with frame size `width x height`, arc length `arc_length` and default
/// threshold `default_threshold`.
///
/// # Panics
/// If `width` or `height` is 0, or `arc_length` / `default_threshold` are out
/// of range (see [`FastParams::validate`]). Sizes below 7 are accepted (such
/// frames have no candidate pixels).
pub fn run(
    width: usize,
    height: usize,
    arc_length: u32,
    default_threshold: u8,
    beats: &[InBeat],
) -> StreamResult {
    assert!(
        width >= 1 && height >= 1,
        "fast_stream::run: frame size {width}x{height} must be at least 1x1"
    );
    let params = FastParams {
        arc_length,
        threshold: default_threshold,
    };
    if let Err(e) = params.validate() {
        panic!("fast_stream::run: {e}");
    }
    let mut m = Model {
        width,
        height,
        arc_length,
        default_threshold,
        state: State::Discarding,
        result: StreamResult::default(),
    };
    for b in beats {
        m.beat(b);
    }
    // A frame still open has produced the beats whose window is complete.
    if let State::Open { pixels, threshold } = std::mem::replace(&mut m.state, State::Discarding) {
        m.emit_partial(&pixels, threshold);
    }
    m.result
}

/// The clean beat sequence of one frame: `img`'s pixels in raster order,
/// `tuser` on pixel `(0, 0)`, `tlast` on every `(W - 1, y)`, and
/// `threshold_port` presented on every beat.
pub fn frame_beats(img: &GrayImage, threshold_port: u8) -> Vec<InBeat> {
    img.pixels
        .iter()
        .enumerate()
        .map(|(k, &pixel)| InBeat {
            pixel,
            tuser: k == 0,
            tlast: k % img.width == img.width - 1,
            threshold_port,
        })
        .collect()
}

/// The output beats of a frame that ends cleanly: [`crate::fast::detect`] with
/// the given parameters, with `tuser` on `(0, 0)` and `tlast` on `(W - 1, y)`.
pub fn frame_outputs(img: &GrayImage, params: &FastParams) -> Vec<OutBeat> {
    crate::fast::detect(img, params)
        .iter()
        .enumerate()
        .map(|(k, r)| OutBeat {
            corner: r.corner,
            score: r.score,
            tuser: k == 0,
            tlast: k % img.width == img.width - 1,
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fast::detect;
    use crate::pgm::read_pgm;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;
    use std::path::Path;

    fn params(n: u32, t: u8) -> FastParams {
        FastParams {
            arc_length: n,
            threshold: t,
        }
    }

    /// A `w x h` image with dark and bright dots (single pixels or 2x2 blocks)
    /// on a jittered grid of pitch 4 over a noisy background: many corners of
    /// both polarities, scattered over the whole frame.
    fn test_image(seed: u64, w: usize, h: usize) -> GrayImage {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut img = GrayImage::from_fn(w, h, |_, _| rng.gen_range(140..170));
        for gy in (0..h).step_by(4) {
            for gx in (0..w).step_by(4) {
                if rng.gen_bool(0.3) {
                    continue;
                }
                let (x, y) = (
                    (gx + rng.gen_range(0..2)).min(w - 1),
                    (gy + rng.gen_range(0..2)).min(h - 1),
                );
                let v = if rng.gen_bool(0.5) {
                    rng.gen_range(0..60)
                } else {
                    rng.gen_range(230..=255)
                };
                img.set(x, y, v);
                if rng.gen_bool(0.3) && x + 1 < w && y + 1 < h {
                    img.set(x + 1, y, v);
                    img.set(x, y + 1, v);
                    img.set(x + 1, y + 1, v);
                }
            }
        }
        img
    }

    fn corner_count(out: &[OutBeat]) -> usize {
        out.iter().filter(|b| b.corner).count()
    }

    /// A stray beat with no `tuser`.
    fn stray(tlast: bool) -> InBeat {
        InBeat {
            pixel: 77,
            tuser: false,
            tlast,
            threshold_port: 0,
        }
    }

    #[test]
    fn tdata_layout() {
        let b = OutBeat {
            corner: true,
            score: 4064,
            tuser: true,
            tlast: false,
        };
        assert_eq!(b.tdata(), 0x1000 | 4064);
        assert_eq!(
            OutBeat {
                corner: false,
                score: 0,
                tuser: false,
                tlast: true
            }
            .tdata(),
            0
        );
        assert_eq!(
            OutBeat {
                corner: true,
                score: 0,
                tuser: false,
                tlast: false
            }
            .tdata(),
            0x1000
        );
        assert_eq!(
            OutBeat {
                corner: true,
                score: 0xFFFF,
                tuser: false,
                tlast: false
            }
            .tdata()
                >> 13,
            0
        );
    }

    #[test]
    fn frame_beats_marks_tuser_and_tlast() {
        let img = GrayImage::from_fn(3, 2, |x, y| (x + 3 * y) as u8);
        let beats = frame_beats(&img, 9);
        let flags: Vec<(u8, bool, bool, u8)> = beats
            .iter()
            .map(|b| (b.pixel, b.tuser, b.tlast, b.threshold_port))
            .collect();
        assert_eq!(
            flags,
            vec![
                (0, true, false, 9),
                (1, false, false, 9),
                (2, false, true, 9),
                (3, false, false, 9),
                (4, false, false, 9),
                (5, false, true, 9)
            ]
        );
    }

    #[test]
    fn clean_frame_equals_detect() {
        let (w, h) = (24, 18);
        let img = test_image(1, w, h);
        let p = params(9, 20);
        let r = run(w, h, 9, 20, &frame_beats(&img, 0));
        assert_eq!(r.framing_errors, 0);
        assert_eq!(r.out.len(), w * h);
        let expected = detect(&img, &p);
        for (k, (b, e)) in r.out.iter().zip(&expected).enumerate() {
            assert_eq!((b.corner, b.score), (e.corner, e.score), "pixel {k}");
            assert_eq!(b.tuser, k == 0);
            assert_eq!(b.tlast, k % w == w - 1);
        }
        assert_eq!(r.out, frame_outputs(&img, &p));
        assert!(
            corner_count(&r.out) > 5,
            "test image has corners: {}",
            corner_count(&r.out)
        );
    }

    #[test]
    fn clean_real_image_equals_detect() {
        let img = read_pgm(
            &Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/images/coffee_davis.pgm"),
        )
        .unwrap();
        let r = run(img.width, img.height, 9, 20, &frame_beats(&img, 0));
        assert_eq!(r.framing_errors, 0);
        assert_eq!(r.out, frame_outputs(&img, &params(9, 20)));
        assert_eq!(corner_count(&r.out), 1084);
    }

    #[test]
    fn threshold_port_zero_selects_default_else_overrides() {
        let img = test_image(2, 20, 16);
        for (default, port, used) in [
            (20u8, 0u8, 20u8),
            (20, 5, 5),
            (5, 0, 5),
            (5, 40, 40),
            (1, 255, 255),
        ] {
            let r = run(20, 16, 9, default, &frame_beats(&img, port));
            assert_eq!(
                r.out,
                frame_outputs(&img, &params(9, used)),
                "default {default} port {port}"
            );
        }
        // Sampled on the opening beat only: changing it later has no effect.
        let mut beats = frame_beats(&img, 5);
        for b in beats.iter_mut().skip(1) {
            b.threshold_port = 60;
        }
        assert_eq!(
            run(20, 16, 9, 20, &beats).out,
            frame_outputs(&img, &params(9, 5))
        );
        assert_ne!(
            frame_outputs(&img, &params(9, 5)),
            frame_outputs(&img, &params(9, 60))
        );
    }

    #[test]
    fn two_frames_back_to_back_with_different_thresholds() {
        let a = test_image(3, 20, 16);
        let b = test_image(4, 20, 16);
        let mut beats = frame_beats(&a, 10);
        beats.extend(frame_beats(&b, 0));
        beats.extend(frame_beats(&a, 50));
        let r = run(20, 16, 10, 30, &beats);
        assert_eq!(r.framing_errors, 0);
        let mut expected = frame_outputs(&a, &params(10, 10));
        expected.extend(frame_outputs(&b, &params(10, 30)));
        expected.extend(frame_outputs(&a, &params(10, 50)));
        assert_eq!(r.out, expected);
        assert_ne!(expected[..320], expected[640..], "thresholds matter");
    }

    #[test]
    fn aborted_frame_emits_exactly_j_minus_3w_plus_3_beats() {
        let (w, h) = (20, 16);
        let img = test_image(5, w, h);
        let full = frame_outputs(&img, &params(9, 20));
        let beats = frame_beats(&img, 0);
        let next = test_image(6, w, h);
        for j in 0..w * h {
            // j accepted pixels, then a tuser beat opening a clean new frame.
            let mut seq = beats[..j].to_vec();
            seq.extend(frame_beats(&next, 0));
            let r = run(w, h, 9, 20, &seq);
            let emitted = j.saturating_sub(3 * w + 3);
            assert_eq!(r.out.len(), emitted + w * h, "j = {j}");
            // The emitted beats are those of the whole frame: pixels that had
            // not arrived cannot have influenced them.
            assert_eq!(r.out[..emitted], full[..emitted], "j = {j}");
            assert_eq!(
                r.out[emitted..],
                frame_outputs(&next, &params(9, 20)),
                "j = {j}"
            );
            assert_eq!(r.framing_errors, u16::from(j > 0), "j = {j}");
        }
        assert!(
            corner_count(&full[..w * h - 3 * w - 4]) > 3,
            "the prefix check is not vacuous"
        );
    }

    #[test]
    fn tuser_mid_frame_aborts_and_opens_a_new_frame() {
        let (w, h) = (10, 9);
        let a = test_image(7, w, h);
        let b = test_image(8, w, h);
        let j = 50;
        let mut seq = frame_beats(&a, 0)[..j].to_vec();
        seq.extend(frame_beats(&b, 25));
        let r = run(w, h, 9, 20, &seq);
        assert_eq!(r.framing_errors, 1);
        let mut expected = frame_outputs(&a, &params(9, 20))[..j - 33].to_vec();
        expected.extend(frame_outputs(&b, &params(9, 25)));
        assert_eq!(r.out, expected);
        assert!(r.out[j - 33].tuser, "new frame's first output");
    }

    #[test]
    fn early_tlast_aborts_and_discards() {
        let (w, h) = (10, 9);
        let a = test_image(9, w, h);
        let mut seq = frame_beats(&a, 0);
        seq[55].tlast = true; // x = 5 of line 5
        let r = run(w, h, 9, 20, &seq);
        // 55 pixels accepted, beat 55 discarded with the error, the rest of the
        // frame (34 beats) discarded without counting.
        assert_eq!(r.framing_errors, 1);
        assert_eq!(r.out, frame_outputs(&a, &params(9, 20))[..55 - 33].to_vec());
    }

    #[test]
    fn missing_tlast_aborts_and_discards() {
        let (w, h) = (10, 9);
        let a = test_image(10, w, h);
        let mut seq = frame_beats(&a, 0);
        seq[69].tlast = false; // x = 9, last of line 6
        seq.extend(frame_beats(&a, 0));
        let r = run(w, h, 9, 20, &seq);
        assert_eq!(r.framing_errors, 1);
        let mut expected = frame_outputs(&a, &params(9, 20))[..69 - 33].to_vec();
        expected.extend(frame_outputs(&a, &params(9, 20)));
        assert_eq!(r.out, expected);
    }

    #[test]
    fn bad_tlast_on_the_opening_beat() {
        let (w, h) = (8, 8);
        let a = test_image(11, w, h);
        // From idle: one error; the frame never really opens, nothing is emitted.
        let mut seq = frame_beats(&a, 0);
        seq[0].tlast = true;
        let r = run(w, h, 9, 20, &seq);
        assert_eq!((r.out.len(), r.framing_errors), (0, 1));
        // Mid-frame: the tuser beat aborts the open frame (1) and then the frame
        // it opens (2).
        let mut seq = frame_beats(&a, 0)[..40].to_vec();
        let mut second = frame_beats(&a, 0);
        second[0].tlast = true;
        seq.extend(second);
        seq.extend(frame_beats(&a, 0));
        let r = run(w, h, 9, 20, &seq);
        assert_eq!(r.framing_errors, 2);
        let mut expected = frame_outputs(&a, &params(9, 20))[..40 - 27].to_vec();
        expected.extend(frame_outputs(&a, &params(9, 20)));
        assert_eq!(r.out, expected);
    }

    #[test]
    fn stray_beats_count_once_after_a_clean_end_never_after_an_abort() {
        let (w, h) = (8, 7);
        let a = test_image(12, w, h);
        let clean = frame_outputs(&a, &params(9, 20));

        // Clean frame, then 5 stray beats: 1 error.
        let mut seq = frame_beats(&a, 0);
        seq.extend((0..5).map(|i| stray(i % 2 == 0)));
        seq.extend(frame_beats(&a, 0));
        // Clean frame, 3 stray beats: 1 more error.
        seq.extend((0..3).map(|_| stray(false)));
        let r = run(w, h, 9, 20, &seq);
        assert_eq!(r.framing_errors, 2);
        assert_eq!(r.out, [clean.clone(), clean.clone()].concat());

        // Abort (early tlast), then 5 stray beats: only the abort counts.
        let mut seq = frame_beats(&a, 0)[..30].to_vec();
        seq.push(stray(true));
        seq.extend((0..5).map(|_| stray(false)));
        seq.extend(frame_beats(&a, 0));
        let r = run(w, h, 9, 20, &seq);
        assert_eq!(r.framing_errors, 1);
        assert_eq!(r.out, [clean[..30 - 27].to_vec(), clean.clone()].concat());
    }

    #[test]
    fn stray_beats_after_reset_are_not_counted() {
        let (w, h) = (8, 7);
        let a = test_image(13, w, h);
        let mut seq: Vec<InBeat> = (0..20).map(|i| stray(i % 8 == 7)).collect();
        seq.extend(frame_beats(&a, 0));
        let r = run(w, h, 9, 20, &seq);
        assert_eq!(r.framing_errors, 0);
        assert_eq!(r.out, frame_outputs(&a, &params(9, 20)));
        assert_eq!(run(w, h, 9, 20, &[]), StreamResult::default());
    }

    #[test]
    fn frame_open_at_end_of_input_has_emitted_its_complete_windows() {
        let (w, h) = (9, 8);
        let a = test_image(14, w, h);
        let beats = frame_beats(&a, 0);
        let r = run(w, h, 9, 20, &beats[..60]);
        assert_eq!(r.framing_errors, 0);
        assert_eq!(r.out, frame_outputs(&a, &params(9, 20))[..60 - 30].to_vec());
    }

    #[test]
    fn error_counter_saturates_at_65535() {
        // Every tuser beat after the first aborts the frame opened by the one
        // before it (1 pixel accepted, nothing emitted): 70_000 beats give
        // 69_999 errors, saturated.
        let b = InBeat {
            pixel: 1,
            tuser: true,
            tlast: false,
            threshold_port: 0,
        };
        let r = run(8, 8, 9, 20, &vec![b; 70_000]);
        assert_eq!(r.framing_errors, 65_535);
        assert!(r.out.is_empty());
        let r = run(8, 8, 9, 20, &vec![b; 65_535]);
        assert_eq!(r.framing_errors, 65_534);
        // Still counting correctly right at the edge, and frames still work.
        let mut seq = vec![b; 65_536];
        let a = test_image(15, 8, 8);
        seq.extend(frame_beats(&a, 0));
        seq.push(stray(false));
        let r = run(8, 8, 9, 20, &seq);
        assert_eq!(r.framing_errors, 65_535);
        assert_eq!(r.out, frame_outputs(&a, &params(9, 20)));
    }

    #[test]
    fn random_framing_faults_keep_the_invariants() {
        // Each frame is either clean or cut/corrupted at a random place; the
        // outputs are predicted frame by frame from the rules.
        let (w, h) = (9, 8);
        let mut rng = ChaCha8Rng::seed_from_u64(99);
        for _ in 0..200 {
            let mut seq = Vec::new();
            let mut expected = Vec::new();
            let mut errors = 0u16;
            for f in 0..4 {
                let img = test_image(rng.gen(), w, h);
                let port = if rng.gen_bool(0.5) {
                    0
                } else {
                    rng.gen_range(1..=255)
                };
                let used = if port == 0 { 20 } else { port };
                let outs = frame_outputs(&img, &params(9, used));
                let mut beats = frame_beats(&img, port);
                match rng.gen_range(0..3) {
                    0 => expected.extend(outs), // clean
                    1 => {
                        // cut after j pixels (the next frame's tuser aborts it)
                        let j = rng.gen_range(1..w * h);
                        beats.truncate(j);
                        expected.extend_from_slice(&outs[..j.saturating_sub(3 * w + 3)]);
                        if f < 3 {
                            errors += 1;
                        }
                    }
                    _ => {
                        // flip tlast at beat j (not the first)
                        let j = rng.gen_range(1..w * h);
                        beats[j].tlast = !beats[j].tlast;
                        expected.extend_from_slice(&outs[..j.saturating_sub(3 * w + 3)]);
                        errors += 1;
                    }
                }
                seq.extend(beats);
            }
            let r = run(w, h, 9, 20, &seq);
            assert_eq!(r.out, expected);
            assert_eq!(r.framing_errors, errors);
        }
    }

    #[test]
    #[should_panic(expected = "threshold 0")]
    fn run_rejects_a_zero_default_threshold() {
        run(8, 8, 9, 0, &[]);
    }
}
