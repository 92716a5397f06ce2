//! The packets file of the `quantized` engine (`--dump-packets`,
//! `--load-packets`): the quantized inputs of one view's packets, as text.
//! It is the contract of the RTL benches: they replay these files. Its
//! format is in `docs/eventor-quantization.md` ("The packets file");
//! [`replay_packets`] runs the engine ([`crate::quantized`]) on one.

use std::fmt::Write as _;
use std::path::Path;
use std::time::Instant;

use crate::config::{EmvsConfig, Spacing};
use crate::dsi::DsiShape;
use crate::quantized::{check_shape, QuantizedPacket};
use crate::quantized_views::QuantizedReconstruction;
use crate::reconstruct::{detect_view, DsiSetup, Progress, Reconstruction, ViewReconstruction};

/// The version of the `--dump-packets` file format.
pub const PACKETS_FORMAT_VERSION: u32 = 1;
/// The first line of a `--dump-packets` file (then the version).
pub const PACKETS_MAGIC: &str = "slamhdl-emvs-quantized-packets";

/// A `--dump-packets` file: the quantized inputs of one view's packets and
/// what detection needs besides the DSI (`Kv`'s focal length, the planes,
/// the reference time). Its format is in `docs/eventor-quantization.md`.
#[derive(Debug, Clone, PartialEq)]
pub struct PacketsFile {
    /// DSI dimensions.
    pub shape: DsiShape,
    /// `f` of `Kv` (pixels).
    pub kv_f: f64,
    /// Plane spacing.
    pub spacing: Spacing,
    /// `emvs.min_depth`.
    pub min_depth: f64,
    /// `emvs.max_depth`.
    pub max_depth: f64,
    /// The reference view's time (seconds).
    pub reference_time: f64,
    /// The packets, in order.
    pub packets: Vec<QuantizedPacket>,
}

fn spacing_str(s: Spacing) -> &'static str {
    match s {
        Spacing::Inverse => "inverse",
        Spacing::Linear => "linear",
    }
}

/// The text of a packets file; deterministic (`f64` values are written in
/// Rust's shortest round-trip form, so they read back exactly).
pub fn write_packets(f: &PacketsFile) -> String {
    let n_events: usize = f.packets.iter().map(|p| p.events.len()).sum();
    let mut s = String::with_capacity(n_events * 10 + f.packets.len() * (f.shape.dim_z * 34 + 120) + 256);
    let _ = writeln!(s, "{PACKETS_MAGIC} {PACKETS_FORMAT_VERSION}");
    let _ = writeln!(s, "# docs/eventor-quantization.md: H and phi sQ11.21, events sQ9.7, two's-complement hex");
    let _ = writeln!(s, "dsi {} {} {}", f.shape.dim_x, f.shape.dim_y, f.shape.dim_z);
    let _ = writeln!(s, "kv_f {}", f.kv_f);
    let _ = writeln!(s, "depths {} {} {}", spacing_str(f.spacing), f.min_depth, f.max_depth);
    let _ = writeln!(s, "reference_time {}", f.reference_time);
    let _ = writeln!(s, "packets {}", f.packets.len());
    for (i, p) in f.packets.iter().enumerate() {
        let _ = writeln!(s, "packet {i} h_scale_exp {}", p.h_scale_exp);
        s.push('h');
        for v in p.h {
            let _ = write!(s, " {:08x}", v as u32);
        }
        s.push('\n');
        for phi in &p.phi {
            match phi {
                Some([a, b, c]) => {
                    let _ = writeln!(s, "phi {:08x} {:08x} {:08x}", *a as u32, *b as u32, *c as u32);
                }
                None => s.push_str("phi skip\n"),
            }
        }
        let _ = writeln!(s, "events {}", p.events.len());
        for &(x, y) in &p.events {
            let _ = writeln!(s, "{:04x} {:04x}", x as u16, y as u16);
        }
    }
    s.push_str("end\n");
    s
}

/// Reads a packets file (`PATH:LINE: message` errors), checked against
/// `cfg` when given (see [`parse_packets`]).
pub fn read_packets(path: &Path, cfg: Option<&EmvsConfig>) -> Result<PacketsFile, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: cannot read: {e}", path.display()))?;
    parse_packets(path, &text, cfg)
}

/// Parses the text of a packets file; `path` names it in the errors
/// (`PATH:LINE: message`). Every line is checked: the header, one `phi`
/// line per plane (`dim_z`), exactly the announced numbers of packets and
/// events, hex fields of exactly 8 (H, phi) or 4 (events) digits, `end`.
/// With `cfg`, the DSI dimensions and the planes (`spacing`, `min_depth`,
/// `max_depth`) must be the config's, or the error names the header line.
pub fn parse_packets(path: &Path, text: &str, cfg: Option<&EmvsConfig>) -> Result<PacketsFile, String> {
    let mut lines = text.lines().enumerate().filter(|(_, l)| !l.starts_with('#'));
    let mut last = 0usize;
    let err = |n: usize, m: String| format!("{}:{}: {m}", path.display(), n + 1);
    let mut next = |what: &str| -> Result<(usize, Vec<&str>), String> {
        match lines.next() {
            Some((n, l)) => {
                last = n;
                Ok((n, l.split_ascii_whitespace().collect()))
            }
            None => Err(format!("{}:{}: unexpected end of file, expected {what}", path.display(), last + 2)),
        }
    };
    let keyword = |n: usize, t: &[&str], k: &str, fields: usize| -> Result<(), String> {
        if t.first() != Some(&k) || t.len() != fields + 1 {
            return Err(err(n, format!("expected `{k}` and {fields} field{}, found {:?}", if fields == 1 { "" } else { "s" }, t.join(" "))));
        }
        Ok(())
    };
    let int = |n: usize, v: &str, what: &str| -> Result<usize, String> {
        v.parse::<usize>().map_err(|_| err(n, format!("{what}: {v:?} is not a non-negative integer")))
    };
    let float = |n: usize, v: &str, what: &str| -> Result<f64, String> {
        v.parse::<f64>().ok().filter(|x| x.is_finite()).ok_or_else(|| err(n, format!("{what}: {v:?} is not a finite number")))
    };
    let hex32 = |n: usize, v: &str| -> Result<i32, String> {
        if v.len() != 8 || !v.bytes().all(|b| b.is_ascii_hexdigit()) {
            return Err(err(n, format!("{v:?} is not 8 hex digits")));
        }
        u32::from_str_radix(v, 16).map(|u| u as i32).map_err(|e| err(n, format!("{v:?}: {e}")))
    };
    let hex16 = |n: usize, v: &str| -> Result<i16, String> {
        if v.len() != 4 || !v.bytes().all(|b| b.is_ascii_hexdigit()) {
            return Err(err(n, format!("{v:?} is not 4 hex digits")));
        }
        u16::from_str_radix(v, 16).map(|u| u as i16).map_err(|e| err(n, format!("{v:?}: {e}")))
    };

    let (n, t) = next("the header")?;
    if t.len() != 2 || t[0] != PACKETS_MAGIC {
        return Err(err(n, format!("not a quantized packets file (expected `{PACKETS_MAGIC} {PACKETS_FORMAT_VERSION}`)")));
    }
    if t[1] != PACKETS_FORMAT_VERSION.to_string() {
        return Err(err(n, format!("format version {} is not supported (expected {PACKETS_FORMAT_VERSION})", t[1])));
    }
    let (n, t) = next("`dsi`")?;
    keyword(n, &t, "dsi", 3)?;
    let shape = DsiShape { dim_x: int(n, t[1], "dim_x")?, dim_y: int(n, t[2], "dim_y")?, dim_z: int(n, t[3], "dim_z")? };
    if shape.dim_x == 0 || shape.dim_y == 0 || shape.dim_z == 0 || shape.dim_z > 256 {
        return Err(err(n, "the DSI dimensions must be positive and dim_z at most 256".into()));
    }
    check_shape(&shape).map_err(|e| err(n, e))?;
    if let Some(c) = cfg {
        let want = DsiShape { dim_x: c.dim_x as usize, dim_y: c.dim_y as usize, dim_z: c.dim_z as usize };
        if shape != want {
            return Err(err(
                n,
                format!(
                    "the packets are for a {} x {} x {} DSI, but the config's is {} x {} x {} (emvs.dim_x, dim_y, dim_z)",
                    shape.dim_x, shape.dim_y, shape.dim_z, want.dim_x, want.dim_y, want.dim_z
                ),
            ));
        }
    }
    let (n, t) = next("`kv_f`")?;
    keyword(n, &t, "kv_f", 1)?;
    let kv_f = float(n, t[1], "kv_f")?;
    if kv_f <= 0.0 {
        return Err(err(n, format!("kv_f = {kv_f} is not positive")));
    }
    let (n, t) = next("`depths`")?;
    keyword(n, &t, "depths", 3)?;
    let spacing = match t[1] {
        "inverse" => Spacing::Inverse,
        "linear" => Spacing::Linear,
        s => return Err(err(n, format!("spacing {s:?} is not `inverse` or `linear`"))),
    };
    let (min_depth, max_depth) = (float(n, t[2], "min_depth")?, float(n, t[3], "max_depth")?);
    if let Some(c) = cfg {
        if (spacing, min_depth, max_depth) != (c.spacing, c.min_depth, c.max_depth) {
            return Err(err(
                n,
                format!(
                    "the packets' planes are {} {}..{} m, but the config's are {} {}..{} m (emvs.spacing, min_depth, max_depth)",
                    spacing_str(spacing),
                    min_depth,
                    max_depth,
                    spacing_str(c.spacing),
                    c.min_depth,
                    c.max_depth
                ),
            ));
        }
    }
    let (n, t) = next("`reference_time`")?;
    keyword(n, &t, "reference_time", 1)?;
    let reference_time = float(n, t[1], "reference_time")?;
    let (n, t) = next("`packets`")?;
    keyword(n, &t, "packets", 1)?;
    let n_packets = int(n, t[1], "packets")?;
    let mut packets = Vec::with_capacity(n_packets.min(1 << 20));
    for i in 0..n_packets {
        let (n, t) = next(&format!("`packet {i}`"))?;
        if t.len() != 4 || t[0] != "packet" || t[2] != "h_scale_exp" {
            return Err(err(n, format!("expected `packet {i} h_scale_exp K`, found {:?}", t.join(" "))));
        }
        if int(n, t[1], "packet index")? != i {
            return Err(err(n, format!("packet index {} out of order (expected {i})", t[1])));
        }
        let h_scale_exp = t[3].parse::<i32>().map_err(|_| err(n, format!("h_scale_exp {:?} is not an integer", t[3])))?;
        let (n, t) = next("`h` and 9 hex words")?;
        keyword(n, &t, "h", 9)?;
        let mut h = [0i32; 9];
        for (j, v) in t[1..].iter().enumerate() {
            h[j] = hex32(n, v)?;
        }
        let mut phi = Vec::with_capacity(shape.dim_z);
        for z in 0..shape.dim_z {
            let (n, t) = next(&format!("`phi` of plane {z}"))?;
            if t.len() == 2 && t[0] == "phi" && t[1] == "skip" {
                phi.push(None);
            } else if t.len() == 4 && t[0] == "phi" {
                phi.push(Some([hex32(n, t[1])?, hex32(n, t[2])?, hex32(n, t[3])?]));
            } else {
                return Err(err(n, format!("expected `phi A BX BY` or `phi skip` for plane {z} of packet {i}, found {:?}", t.join(" "))));
            }
        }
        let (n, t) = next("`events`")?;
        keyword(n, &t, "events", 1)?;
        let n_events = int(n, t[1], "events")?;
        let mut events = Vec::with_capacity(n_events.min(1 << 24));
        for _ in 0..n_events {
            let (n, t) = next("an event `XXXX YYYY`")?;
            if t.len() != 2 {
                return Err(err(n, format!("expected an event `XXXX YYYY` (packet {i}), found {:?}", t.join(" "))));
            }
            events.push((hex16(n, t[0])?, hex16(n, t[1])?));
        }
        packets.push(QuantizedPacket { h, h_scale_exp, phi, events });
    }
    let (n, t) = next("`end`")?;
    if t != ["end"] {
        return Err(err(n, format!("expected `end` after {n_packets} packets, found {:?}", t.join(" "))));
    }
    if let Some((n, _)) = lines.find(|(_, l)| !l.trim().is_empty()) {
        return Err(err(n, "text after `end`".into()));
    }
    Ok(PacketsFile { shape, kv_f, spacing, min_depth, max_depth, reference_time, packets })
}

/// Replays a packets file: the quantized DSI of its packets and the shared
/// detection, with `Kv` from the file and the planes from the config.
pub fn replay_packets(cfg: &EmvsConfig, f: &PacketsFile, threads: usize, progress: Progress<'_>) -> Result<QuantizedReconstruction, String> {
    replay_packets_with(cfg, f, threads, progress, &crate::vote_engine::Quantized)
}

/// [`replay_packets`] with the DSI from `engine` (see [`crate::vote_engine`]).
pub fn replay_packets_with(
    cfg: &EmvsConfig,
    f: &PacketsFile,
    threads: usize,
    progress: Progress<'_>,
    engine: &dyn crate::vote_engine::VoteEngine,
) -> Result<QuantizedReconstruction, String> {
    let Progress { on_view, tick } = progress;
    let setup = DsiSetup::new(cfg, f.kv_f);
    on_view(0, setup.shape.dim_z as u64);
    let t0 = Instant::now();
    let crate::vote_engine::ViewVotes { dsi, counts, hardware, .. } = engine.vote(setup.shape, &f.packets, threads, tick)?;
    let vote_seconds = t0.elapsed().as_secs_f64();
    let events: u64 = f.packets.iter().map(|p| p.events.len() as u64).sum();
    let votes = crate::reconstruct::VoteStats { packets: f.packets.len() as u64, events, ..Default::default() };
    let t1 = Instant::now();
    let (detection, points, n) = detect_view(cfg, &setup, &dsi);
    let detect_seconds = t1.elapsed().as_secs_f64();
    let view = ViewReconstruction {
        reference_time: f.reference_time,
        t_w_rv: nalgebra::Isometry3::identity(),
        dsi,
        detection,
        points,
        points_before_filter: n,
        votes,
        vote_seconds,
        detect_seconds,
    };
    Ok(QuantizedReconstruction {
        rec: Reconstruction { views: vec![view], skipped: Default::default(), packets: f.packets.len() as u64, setup },
        packets: vec![f.packets.clone()],
        counts: vec![counts],
        hardware: vec![hardware],
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample_file() -> PacketsFile {
        PacketsFile {
            shape: DsiShape { dim_x: 8, dim_y: 6, dim_z: 3 },
            kv_f: 200.5,
            spacing: Spacing::Inverse,
            min_depth: 0.5,
            max_depth: 5.0,
            reference_time: 0.75,
            packets: vec![
                QuantizedPacket {
                    h: [1 << 21, 0, -524288, 0, 1 << 21, 7, i32::MIN, i32::MAX, 1 << 21],
                    h_scale_exp: 9,
                    phi: vec![Some([1572864, 21181235, -1]), None, Some([0, 0, 0])],
                    events: vec![(12864, 896), (-1, i16::MIN), (i16::MAX, 0)],
                },
                QuantizedPacket { h: [0; 9], h_scale_exp: -3, phi: vec![None, None, None], events: vec![] },
            ],
        }
    }

    #[test]
    fn packets_file_format_and_round_trip() {
        let f = sample_file();
        let text = write_packets(&f);
        let want = "slamhdl-emvs-quantized-packets 1
# docs/eventor-quantization.md: H and phi sQ11.21, events sQ9.7, two's-complement hex
dsi 8 6 3
kv_f 200.5
depths inverse 0.5 5
reference_time 0.75
packets 2
packet 0 h_scale_exp 9
h 00200000 00000000 fff80000 00000000 00200000 00000007 80000000 7fffffff 00200000
phi 00180000 01433333 ffffffff
";
        assert!(text.starts_with(want), "{text}");
        assert!(text.contains("\nphi skip\nphi 00000000 00000000 00000000\nevents 3\n3240 0380\nffff 8000\n7fff 0000\npacket 1 h_scale_exp -3\n"), "{text}");
        assert!(text.ends_with("events 0\nend\n"), "{text}");
        let path = Path::new("p.txt");
        assert_eq!(parse_packets(path, &text, None).unwrap(), f);
        assert_eq!(write_packets(&parse_packets(path, &text, None).unwrap()), text);
    }

    #[test]
    fn packets_file_errors_name_the_line() {
        let text = write_packets(&sample_file());
        let path = Path::new("dir/p.txt");
        let bad = |from: &str, to: &str| {
            assert!(text.contains(from), "{from}");
            parse_packets(path, &text.replacen(from, to, 1), None).unwrap_err()
        };
        let e = bad("slamhdl-emvs-quantized-packets 1", "hello");
        assert!(e.starts_with("dir/p.txt:1: not a quantized packets file"), "{e}");
        let e = bad("quantized-packets 1", "quantized-packets 2");
        assert!(e.starts_with("dir/p.txt:1: format version 2"), "{e}");
        let e = bad("dsi 8 6 3", "dsi 8 6");
        assert!(e.starts_with("dir/p.txt:3: expected `dsi` and 3 fields"), "{e}");
        let e = bad("dsi 8 6 3", "dsi 300 6 3");
        assert!(e.starts_with("dir/p.txt:3:") && e.contains("8-bit"), "{e}");
        let e = bad("kv_f 200.5", "kv_f -1");
        assert!(e.starts_with("dir/p.txt:4: kv_f = -1 is not positive"), "{e}");
        let e = bad("depths inverse", "depths log");
        assert!(e.starts_with("dir/p.txt:5: spacing \"log\""), "{e}");
        let e = bad("packet 0 h_scale_exp 9", "packet 1 h_scale_exp 9");
        assert!(e.starts_with("dir/p.txt:8: packet index 1 out of order"), "{e}");
        let e = bad("h 00200000 00000000 fff80000", "h 0020000 00000000 fff80000");
        assert!(e.starts_with("dir/p.txt:9: \"0020000\" is not 8 hex digits"), "{e}");
        let e = bad("phi skip", "phi sk1p");
        assert!(e.starts_with("dir/p.txt:11: expected `phi A BX BY` or `phi skip` for plane 1 of packet 0"), "{e}");
        let e = bad("ffff 8000", "ffff 8000 1");
        assert!(e.starts_with("dir/p.txt:15: expected an event"), "{e}");
        let e = bad("ffff 8000", "fffg 8000");
        assert!(e.starts_with("dir/p.txt:15: \"fffg\" is not 4 hex digits"), "{e}");
        let e = bad("events 3", "events 4");
        assert!(e.starts_with("dir/p.txt:17: expected an event"), "{e}");
        let e = parse_packets(path, text.trim_end_matches("end\n"), None).unwrap_err();
        assert!(e.contains("unexpected end of file, expected `end`"), "{e}");
        let e = parse_packets(path, &format!("{text}more\n"), None).unwrap_err();
        assert!(e.contains("text after `end`"), "{e}");
        // the config must match: dims and planes
        let cfg = EmvsConfig { dim_x: 8, dim_y: 6, dim_z: 3, ..EmvsConfig::default() };
        assert!(parse_packets(path, &text, Some(&cfg)).is_ok());
        let e = parse_packets(path, &text, Some(&EmvsConfig { dim_z: 4, ..cfg.clone() })).unwrap_err();
        assert!(e.starts_with("dir/p.txt:3: the packets are for a 8 x 6 x 3 DSI, but the config's is 8 x 6 x 4"), "{e}");
        let e = parse_packets(path, &text, Some(&EmvsConfig { max_depth: 4.0, ..cfg })).unwrap_err();
        assert!(e.starts_with("dir/p.txt:5: the packets' planes are inverse 0.5..5 m, but the config's are inverse 0.5..4 m"), "{e}");
    }
}
