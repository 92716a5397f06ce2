//! The Event Camera Dataset's text formats: `events.txt`, `groundtruth.txt`
//! and `calib.txt`, their readers and writers.
//!
//! Common rules: fields are separated by ASCII whitespace; blank lines and
//! lines whose first field starts with `#` are skipped, and a field starting
//! with `#` ends a line (a trailing comment); `\r\n` line ends and a UTF-8
//! byte-order mark are accepted. Numbers are parsed with Rust's `f64` and
//! integer parsers; NaN and infinities are refused. Errors name the file, the
//! 1-based line, what was expected and what was found.
//!
//! Writers print each `f64` with Rust's shortest representation that parses
//! back to the same value, so writer -> reader round trips are exact.

use std::fs;
use std::io::{self, Write};
use std::path::Path;

use nalgebra::Vector3;

use crate::calib::Calib;
use crate::error::{InputError, InputErrorKind};
use crate::pose::{check_quaternion, PoseSample, Trajectory};
use crate::Event;

/// The largest sensor dimension: event coordinates are `u16`.
pub const MAX_SENSOR_DIM: u32 = 65_535;

/// Reads a whole file as UTF-8 text.
pub(crate) fn read_text(path: &Path) -> Result<String, InputError> {
    let bytes = fs::read(path).map_err(|e| InputError::io(path, "cannot read the file", e))?;
    match String::from_utf8(bytes) {
        Ok(s) => Ok(s),
        Err(e) => {
            let at = e.utf8_error().valid_up_to();
            let line = e.as_bytes()[..at].iter().filter(|&&b| b == b'\n').count() + 1;
            Err(InputError::line(
                path,
                line,
                InputErrorKind::Utf8,
                format!("the file is not valid UTF-8 text (invalid byte 0x{:02x})", e.as_bytes()[at]),
            ))
        }
    }
}

/// A field for messages, shortened.
fn show(s: &str) -> String {
    const MAX: usize = 40;
    if s.chars().count() <= MAX {
        format!("`{s}`")
    } else {
        let head: String = s.chars().take(MAX).collect();
        format!("`{head}...`")
    }
}

/// The data lines of `text`: (1-based line number, fields up to `N`, total
/// field count). Comment and blank lines are skipped.
struct Lines<'a> {
    inner: std::iter::Enumerate<std::str::Split<'a, char>>,
}

impl<'a> Lines<'a> {
    fn new(text: &'a str) -> Self {
        let text = text.strip_prefix('\u{feff}').unwrap_or(text);
        Lines { inner: text.split('\n').enumerate() }
    }

    /// The next data line: its number, its first `N` fields and how many it has.
    fn next_fields<const N: usize>(&mut self) -> Option<(usize, [&'a str; N], usize)> {
        for (i, raw) in self.inner.by_ref() {
            let mut fields = [""; N];
            let mut n = 0;
            for tok in raw.split_ascii_whitespace() {
                if tok.starts_with('#') {
                    break;
                }
                if n < N {
                    fields[n] = tok;
                }
                n += 1;
            }
            if n == 0 {
                continue;
            }
            return Some((i + 1, fields, n));
        }
        None
    }
}

fn field_count_error(path: &Path, line: usize, expected: &str, n_expected: usize, found: usize) -> InputError {
    InputError::line(
        path,
        line,
        InputErrorKind::FieldCount,
        format!("expected {n_expected} fields `{expected}`, found {found}"),
    )
}

/// A finite `f64`, or an error naming the field.
fn parse_f64(path: &Path, line: usize, tok: &str, what: &str) -> Result<f64, InputError> {
    match tok.parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        Ok(_) => Err(InputError::line(
            path,
            line,
            InputErrorKind::NonFinite,
            format!("expected {what} as a finite number, found {}", show(tok)),
        )),
        Err(_) => Err(InputError::line(
            path,
            line,
            InputErrorKind::Malformed,
            format!("expected {what} as a number, found {}", show(tok)),
        )),
    }
}

/// Reads `events.txt`: one event `t x y p` per line (see [`parse_events`]).
pub fn read_events(path: &Path, width: u32, height: u32) -> Result<Vec<Event>, InputError> {
    let text = read_text(path)?;
    parse_events(path, &text, width, height)
}

/// Parses events, `t x y p` per line: `t` in seconds (finite, non-decreasing
/// from line to line), `x` and `y` non-negative integers inside the
/// `width` x `height` sensor, `p` the polarity: `1` or `+1` for an increase
/// of brightness (ON), `0` or `-1` for a decrease (OFF). An empty file (no
/// data lines) is an error. `path_for_messages` only names the file in errors.
pub fn parse_events(path_for_messages: &Path, text: &str, width: u32, height: u32) -> Result<Vec<Event>, InputError> {
    let path = path_for_messages;
    check_sensor_size(path, width, height)?;
    let mut events = Vec::with_capacity(text.len() / 24 + 1);
    let mut prev_t = f64::NEG_INFINITY;
    let mut prev_line = 0;
    let mut lines = Lines::new(text);
    while let Some((line, [ft, fx, fy, fp], n)) = lines.next_fields::<4>() {
        if n != 4 {
            return Err(field_count_error(path, line, "t x y p", 4, n));
        }
        let t = parse_f64(path, line, ft, "the timestamp `t` (field 1, seconds)")?;
        let coord = |tok: &str, name: &str, field: usize, limit: u32| -> Result<u32, InputError> {
            match tok.parse::<u64>() {
                Ok(v) if v < limit as u64 => Ok(v as u32),
                Ok(_) => Err(InputError::line(
                    path,
                    line,
                    InputErrorKind::OutsideSensor,
                    format!(
                        "event at (x, y) = ({fx}, {fy}) is outside the {width}x{height} sensor \
                         ({name} must be below {limit})"
                    ),
                )),
                Err(_) => Err(InputError::line(
                    path,
                    line,
                    InputErrorKind::Malformed,
                    format!(
                        "expected the pixel {name} (field {field}) as a non-negative integer, found {}",
                        show(tok)
                    ),
                )),
            }
        };
        let x = coord(fx, "column `x`", 2, width)?;
        let y = coord(fy, "row `y`", 3, height)?;
        let polarity = match fp {
            "1" | "+1" => true,
            "0" | "-1" => false,
            _ => {
                return Err(InputError::line(
                    path,
                    line,
                    InputErrorKind::Polarity,
                    format!("expected the polarity `p` (field 4) as 0 or 1 (or -1 or +1), found {}", show(fp)),
                ))
            }
        };
        if t < prev_t {
            return Err(InputError::line(
                path,
                line,
                InputErrorKind::Unsorted,
                format!(
                    "timestamp {t} is before the previous event's {prev_t} (line {prev_line}); \
                     events must be sorted by time (non-decreasing)"
                ),
            ));
        }
        prev_t = t;
        prev_line = line;
        events.push(Event { t, x: x as u16, y: y as u16, polarity });
    }
    if events.is_empty() {
        return Err(InputError::file(
            path,
            InputErrorKind::Empty,
            "no events found (expected lines `t x y p`)",
        ));
    }
    Ok(events)
}

fn check_sensor_size(path: &Path, width: u32, height: u32) -> Result<(), InputError> {
    if width == 0 || height == 0 || width > MAX_SENSOR_DIM || height > MAX_SENSOR_DIM {
        return Err(InputError::file(
            path,
            InputErrorKind::InvalidValue,
            format!("sensor size {width}x{height} is not allowed (each side 1..={MAX_SENSOR_DIM})"),
        ));
    }
    Ok(())
}

/// Reads `groundtruth.txt` (see [`parse_trajectory`]).
pub fn read_trajectory(path: &Path) -> Result<Trajectory, InputError> {
    let text = read_text(path)?;
    parse_trajectory(path, &text)
}

/// Parses a trajectory, `t px py pz qx qy qz qw` per line: the pose T_w_c
/// (camera position in the world, then the camera-to-world rotation as a
/// quaternion, Hamilton convention, scalar last). Times must be finite and
/// strictly increasing; at least two samples; quaternions within 0.1 of unit
/// norm are normalised, others refused.
pub fn parse_trajectory(path_for_messages: &Path, text: &str) -> Result<Trajectory, InputError> {
    let path = path_for_messages;
    let mut samples = Vec::new();
    let mut line_numbers = Vec::new();
    let names = ["t", "px", "py", "pz", "qx", "qy", "qz", "qw"];
    let mut lines = Lines::new(text);
    let mut prev_t: Option<(f64, usize)> = None;
    while let Some((line, f, n)) = lines.next_fields::<8>() {
        if n != 8 {
            return Err(field_count_error(path, line, "t px py pz qx qy qz qw", 8, n));
        }
        let mut v = [0.0; 8];
        for k in 0..8 {
            v[k] = parse_f64(path, line, f[k], &format!("`{}` (field {})", names[k], k + 1))?;
        }
        let q = check_quaternion(v[4], v[5], v[6], v[7]).map_err(|(k, m)| InputError::line(path, line, k, m))?;
        if let Some((pt, pl)) = prev_t {
            if v[0] <= pt {
                return Err(InputError::line(
                    path,
                    line,
                    InputErrorKind::Unsorted,
                    format!(
                        "timestamp {} is not after the previous sample's {pt} (line {pl}); \
                         trajectory timestamps must be strictly increasing",
                        v[0]
                    ),
                ));
            }
        }
        prev_t = Some((v[0], line));
        samples.push(PoseSample { t: v[0], position: Vector3::new(v[1], v[2], v[3]), orientation: q });
        line_numbers.push(line);
    }
    Trajectory::from_lines(path, samples, Some(&line_numbers))
}

/// Reads `calib.txt` (see [`parse_calib`]).
pub fn read_calib(path: &Path, default_size: (u32, u32)) -> Result<Calib, InputError> {
    let text = read_text(path)?;
    parse_calib(path, &text, default_size)
}

/// Parses a calibration: a line `fx fy cx cy k1 k2 p1 p2 k3` (9 numbers;
/// fx, fy > 0), optionally followed by a line `width height` (positive
/// integers), otherwise the sensor size is `default_size`. Nothing may follow.
pub fn parse_calib(path_for_messages: &Path, text: &str, default_size: (u32, u32)) -> Result<Calib, InputError> {
    let path = path_for_messages;
    let mut lines = Lines::new(text);
    let names = ["fx", "fy", "cx", "cy", "k1", "k2", "p1", "p2", "k3"];
    let Some((line, f, n)) = lines.next_fields::<9>() else {
        return Err(InputError::file(
            path,
            InputErrorKind::Empty,
            "no calibration found (expected a line `fx fy cx cy k1 k2 p1 p2 k3`)",
        ));
    };
    if n != 9 {
        return Err(field_count_error(path, line, "fx fy cx cy k1 k2 p1 p2 k3", 9, n));
    }
    let mut v = [0.0; 9];
    for k in 0..9 {
        v[k] = parse_f64(path, line, f[k], &format!("`{}` (field {})", names[k], k + 1))?;
    }
    for k in 0..2 {
        if v[k] <= 0.0 {
            return Err(InputError::line(
                path,
                line,
                InputErrorKind::InvalidValue,
                format!("focal length `{}` = {} must be positive", names[k], v[k]),
            ));
        }
    }
    let (width, height) = match lines.next_fields::<2>() {
        None => default_size,
        Some((line, f, n)) => {
            if n != 2 {
                return Err(field_count_error(path, line, "width height", 2, n));
            }
            let mut wh = [0u32; 2];
            for k in 0..2 {
                wh[k] = match f[k].parse::<u32>() {
                    Ok(v) if (1..=MAX_SENSOR_DIM).contains(&v) => v,
                    _ => {
                        return Err(InputError::line(
                            path,
                            line,
                            InputErrorKind::Malformed,
                            format!(
                                "expected the sensor {} (field {}) as an integer in 1..={MAX_SENSOR_DIM}, found {}",
                                ["width", "height"][k],
                                k + 1,
                                show(f[k])
                            ),
                        ))
                    }
                };
            }
            if let Some((line, f, _)) = lines.next_fields::<1>() {
                return Err(InputError::line(
                    path,
                    line,
                    InputErrorKind::FieldCount,
                    format!(
                        "unexpected third data line starting {} (calib.txt holds `fx fy cx cy k1 k2 p1 p2 k3` and optionally `width height`)",
                        show(f[0])
                    ),
                ));
            }
            (wh[0], wh[1])
        }
    };
    check_sensor_size(path, width, height)?;
    Ok(Calib {
        fx: v[0],
        fy: v[1],
        cx: v[2],
        cy: v[3],
        dist: [v[4], v[5], v[6], v[7], v[8]],
        width,
        height,
    })
}

/// Writes events as `t x y p` lines (p = 1 for ON, 0 for OFF).
pub fn write_events<W: Write>(w: W, events: &[Event]) -> io::Result<()> {
    let mut w = io::BufWriter::with_capacity(1 << 16, w);
    for e in events {
        writeln!(w, "{} {} {} {}", e.t, e.x, e.y, e.polarity as u8)?;
    }
    w.flush()
}

/// Writes a trajectory as `t px py pz qx qy qz qw` lines.
pub fn write_trajectory<W: Write>(w: W, samples: &[PoseSample]) -> io::Result<()> {
    let mut w = io::BufWriter::new(w);
    for s in samples {
        let q = s.orientation.quaternion();
        writeln!(
            w,
            "{} {} {} {} {} {} {} {}",
            s.t, s.position.x, s.position.y, s.position.z, q.i, q.j, q.k, q.w
        )?;
    }
    w.flush()
}

/// Writes a calibration: `fx fy cx cy k1 k2 p1 p2 k3`, then `width height`.
pub fn write_calib<W: Write>(w: W, calib: &Calib) -> io::Result<()> {
    let mut w = io::BufWriter::new(w);
    let d = calib.dist;
    writeln!(
        w,
        "{} {} {} {} {} {} {} {} {}",
        calib.fx, calib.fy, calib.cx, calib.cy, d[0], d[1], d[2], d[3], d[4]
    )?;
    writeln!(w, "{} {}", calib.width, calib.height)?;
    w.flush()
}
