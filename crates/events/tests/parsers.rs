//! The text readers: every error kind with file and line, round trips, speed.

use std::path::Path;

use nalgebra::{UnitQuaternion, Vector3};
use proptest::prelude::*;
use slamhdl_events::*;

const EV: &str = "data/events.txt";

fn ev_err(text: &str) -> InputError {
    parse_events(Path::new(EV), text, 240, 180).expect_err("must fail")
}

#[test]
fn events_parse_with_comments_crlf_bom_and_both_polarity_styles() {
    let text = "\u{feff}# t x y p\n\n0.5 1 2 1\r\n0.5 239 179 0 # trailing comment\n0.75 3 4 -1\n1.0 5 6 +1\n";
    let ev = parse_events(Path::new(EV), text, 240, 180).unwrap();
    assert_eq!(
        ev,
        vec![
            Event { t: 0.5, x: 1, y: 2, polarity: true },
            Event { t: 0.5, x: 239, y: 179, polarity: false },
            Event { t: 0.75, x: 3, y: 4, polarity: false },
            Event { t: 1.0, x: 5, y: 6, polarity: true },
        ]
    );
}

#[test]
fn malformed_field_names_file_line_and_what_was_found() {
    let e = ev_err("0.1 1 2 1\n# comment\n0.2 abc 3 1\n");
    assert_eq!(e.kind(), InputErrorKind::Malformed);
    assert_eq!(e.line_number(), Some(3));
    let s = e.to_string();
    assert!(s.starts_with("data/events.txt:3: "), "{s}");
    assert!(s.contains("column `x`") && s.contains("`abc`"), "{s}");

    let e = ev_err("zero 1 2 1\n");
    assert_eq!((e.kind(), e.line_number()), (InputErrorKind::Malformed, Some(1)));
    assert!(e.to_string().contains("timestamp"), "{e}");
    let e = ev_err("0.1 -1 2 1\n");
    assert_eq!(e.kind(), InputErrorKind::Malformed);
    let e = ev_err("0.1 1 2.5 1\n");
    assert_eq!(e.kind(), InputErrorKind::Malformed);
    assert!(e.to_string().contains("row `y`"), "{e}");
}

#[test]
fn wrong_field_count() {
    for (text, n) in [("0.1 1 2\n", 3), ("0.1 1 2 1 7\n", 5), ("0.1\n", 1)] {
        let e = ev_err(text);
        assert_eq!(e.kind(), InputErrorKind::FieldCount, "{text}");
        assert_eq!(e.line_number(), Some(1));
        assert!(e.to_string().contains(&format!("expected 4 fields `t x y p`, found {n}")), "{e}");
    }
}

#[test]
fn bad_polarity() {
    for p in ["2", "true", "-0", "1.0", "x"] {
        let e = ev_err(&format!("0.1 1 2 1\n0.2 1 2 {p}\n"));
        assert_eq!(e.kind(), InputErrorKind::Polarity, "{p}");
        assert_eq!(e.line_number(), Some(2));
        assert!(e.to_string().contains(&format!("found `{p}`")), "{e}");
    }
}

#[test]
fn unsorted_timestamps_name_both_lines() {
    let e = ev_err("0.1 1 2 1\n0.3 1 2 1\n\n0.2 1 2 1\n");
    assert_eq!(e.kind(), InputErrorKind::Unsorted);
    assert_eq!(e.line_number(), Some(4));
    let s = e.to_string();
    assert!(s.starts_with("data/events.txt:4: timestamp 0.2 is before the previous event's 0.3 (line 2)"), "{s}");
    // Equal timestamps are fine.
    assert_eq!(parse_events(Path::new(EV), "0.1 1 2 1\n0.1 3 4 0\n", 240, 180).unwrap().len(), 2);
}

#[test]
fn event_outside_the_sensor() {
    for line in ["0.1 240 5 1", "0.1 5 180 1", "0.1 70000 5 1"] {
        let e = ev_err(&format!("0.05 0 0 1\n{line}\n"));
        assert_eq!(e.kind(), InputErrorKind::OutsideSensor, "{line}");
        assert_eq!(e.line_number(), Some(2));
        assert!(e.to_string().contains("outside the 240x180 sensor"), "{e}");
    }
}

#[test]
fn nan_and_infinity_are_refused() {
    for t in ["nan", "NaN", "inf", "-inf", "infinity"] {
        let e = ev_err(&format!("{t} 1 2 1\n"));
        assert_eq!(e.kind(), InputErrorKind::NonFinite, "{t}");
        assert_eq!(e.line_number(), Some(1));
    }
}

#[test]
fn empty_files() {
    for text in ["", "\n\n", "# only a comment\n"] {
        let e = ev_err(text);
        assert_eq!(e.kind(), InputErrorKind::Empty);
        assert_eq!(e.line_number(), None);
        assert!(e.to_string().starts_with("data/events.txt: no events"), "{e}");
    }
    let e = parse_trajectory(Path::new("gt.txt"), "").unwrap_err();
    assert_eq!(e.kind(), InputErrorKind::Empty);
    let e = parse_calib(Path::new("calib.txt"), "# nothing\n", (240, 180)).unwrap_err();
    assert_eq!(e.kind(), InputErrorKind::Empty);
}

#[test]
fn invalid_sensor_size_is_an_error_not_a_panic() {
    let e = parse_events(Path::new(EV), "0.1 0 0 1\n", 0, 180).unwrap_err();
    assert_eq!(e.kind(), InputErrorKind::InvalidValue);
}

#[test]
fn unreadable_file() {
    let e = read_events(Path::new("/nonexistent/events.txt"), 240, 180).unwrap_err();
    assert_eq!(e.kind(), InputErrorKind::Io);
    assert!(e.to_string().starts_with("/nonexistent/events.txt: cannot read the file"), "{e}");
    let dir = std::env::temp_dir().join(format!("slamhdl-events-utf8-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join("events.txt");
    std::fs::write(&p, b"0.1 1 2 1\n0.2 \xff 2 1\n").unwrap();
    let e = read_events(&p, 240, 180).unwrap_err();
    assert_eq!((e.kind(), e.line_number()), (InputErrorKind::Utf8, Some(2)));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn calib_with_and_without_size_line() {
    let c = parse_calib(Path::new("calib.txt"), "199.1 198.8 132.2 110.7 -0.368 0.151 -0.0003 -0.0008 0\n", (240, 180)).unwrap();
    assert_eq!((c.fx, c.fy, c.cx, c.cy), (199.1, 198.8, 132.2, 110.7));
    assert_eq!(c.dist, [-0.368, 0.151, -0.0003, -0.0008, 0.0]);
    assert_eq!((c.width, c.height), (240, 180));
    let c = parse_calib(Path::new("calib.txt"), "200 200 120 90 0 0 0 0 0\n346 260\n", (240, 180)).unwrap();
    assert_eq!((c.width, c.height), (346, 260));
    let k = c.k();
    assert_eq!((k[(0, 0)], k[(1, 1)], k[(0, 2)], k[(1, 2)], k[(2, 2)], k[(0, 1)]), (200.0, 200.0, 120.0, 90.0, 1.0, 0.0));
}

#[test]
fn bad_calibs() {
    let p = Path::new("calib.txt");
    let e = parse_calib(p, "200 200 120 90 0 0 0 0\n", (240, 180)).unwrap_err();
    assert_eq!((e.kind(), e.line_number()), (InputErrorKind::FieldCount, Some(1)));
    assert!(e.to_string().starts_with("calib.txt:1: expected 9 fields `fx fy cx cy k1 k2 p1 p2 k3`, found 8"), "{e}");
    let e = parse_calib(p, "200 200 120 90 0 0 0 0 0\n240\n", (240, 180)).unwrap_err();
    assert_eq!((e.kind(), e.line_number()), (InputErrorKind::FieldCount, Some(2)));
    let e = parse_calib(p, "200 200 120 90 0 0 0 0 0\n240 0\n", (240, 180)).unwrap_err();
    assert_eq!((e.kind(), e.line_number()), (InputErrorKind::Malformed, Some(2)));
    let e = parse_calib(p, "200 200 120 90 0 0 0 0 0\n240 180\n1 2\n", (240, 180)).unwrap_err();
    assert_eq!((e.kind(), e.line_number()), (InputErrorKind::FieldCount, Some(3)));
    let e = parse_calib(p, "-200 200 120 90 0 0 0 0 0\n", (240, 180)).unwrap_err();
    assert_eq!(e.kind(), InputErrorKind::InvalidValue);
    let e = parse_calib(p, "200 200 120 nan 0 0 0 0 0\n", (240, 180)).unwrap_err();
    assert_eq!(e.kind(), InputErrorKind::NonFinite);
    assert!(e.to_string().contains("`cy` (field 4)"), "{e}");
}

#[test]
fn trajectory_errors() {
    let p = Path::new("groundtruth.txt");
    let ok = "0 0 0 0 0 0 0 1\n1 1 0 0 0 0 0 1\n";
    assert_eq!(parse_trajectory(p, ok).unwrap().samples().len(), 2);
    let e = parse_trajectory(p, "0 0 0 0 0 0 0 1\n# c\n0 1 0 0 0 0 0 1\n").unwrap_err();
    assert_eq!((e.kind(), e.line_number()), (InputErrorKind::Unsorted, Some(3)));
    assert!(e.to_string().contains("strictly increasing"), "{e}");
    let e = parse_trajectory(p, "1 0 0 0 0 0 0 1\n0.5 1 0 0 0 0 0 1\n").unwrap_err();
    assert_eq!((e.kind(), e.line_number()), (InputErrorKind::Unsorted, Some(2)));
    let e = parse_trajectory(p, "0 0 0 0 0 0 0 1\n").unwrap_err();
    assert_eq!((e.kind(), e.line_number()), (InputErrorKind::Empty, None));
    assert!(e.to_string().contains("at least 2 pose samples"), "{e}");
    let e = parse_trajectory(p, "0 0 0 0 0 0 0 1\n1 inf 0 0 0 0 0 1\n").unwrap_err();
    assert_eq!((e.kind(), e.line_number()), (InputErrorKind::NonFinite, Some(2)));
    let e = parse_trajectory(p, "0 0 0 0 0 0 0 1\n1 0 0 0 0 0 0\n").unwrap_err();
    assert_eq!((e.kind(), e.line_number()), (InputErrorKind::FieldCount, Some(2)));
    let e = parse_trajectory(p, "0 0 0 0 0 0 0 1\n1 0 0 0 0 0 0 0\n").unwrap_err();
    assert_eq!((e.kind(), e.line_number()), (InputErrorKind::InvalidValue, Some(2)));
    // Slightly off-unit quaternions are normalised.
    let t = parse_trajectory(p, "0 0 0 0 0 0 0 1.01\n1 0 0 0 0 0.7072 0 0.7072\n").unwrap();
    assert!((t.samples()[1].orientation.quaternion().norm() - 1.0).abs() < 1e-15);
}

#[test]
fn trajectory_new_validates() {
    let s = |t: f64| PoseSample { t, position: Vector3::zeros(), orientation: UnitQuaternion::identity() };
    assert_eq!(Trajectory::new(vec![s(0.0)]).unwrap_err().kind(), InputErrorKind::Empty);
    assert_eq!(Trajectory::new(vec![s(1.0), s(0.0)]).unwrap_err().kind(), InputErrorKind::Unsorted);
    assert_eq!(Trajectory::new(vec![s(0.0), s(f64::NAN)]).unwrap_err().kind(), InputErrorKind::NonFinite);
    let mut bad = s(1.0);
    bad.position.x = f64::INFINITY;
    assert_eq!(Trajectory::new(vec![s(0.0), bad]).unwrap_err().kind(), InputErrorKind::NonFinite);
    assert_eq!(Trajectory::new(vec![s(0.0), s(1.0)]).unwrap().time_span(), (0.0, 1.0));
}

#[test]
fn writers_round_trip_exactly() {
    let events: Vec<Event> = (0..500)
        .map(|i| Event {
            t: i as f64 * 1.234_567_890_123e-4 + 1e-9 / 3.0,
            x: (i * 7 % 240) as u16,
            y: (i * 13 % 180) as u16,
            polarity: i % 3 == 0,
        })
        .collect();
    let mut buf = Vec::new();
    write_events(&mut buf, &events).unwrap();
    let back = parse_events(Path::new("e"), std::str::from_utf8(&buf).unwrap(), 240, 180).unwrap();
    assert_eq!(back, events);

    let samples: Vec<PoseSample> = (0..50)
        .map(|i| {
            let t = i as f64 / 7.0;
            PoseSample {
                t,
                position: Vector3::new(t.sin(), t.cos() / 3.0, -t * 1e-7),
                orientation: UnitQuaternion::from_euler_angles(0.1 * t, -0.2 * t, 0.3 * t),
            }
        })
        .collect();
    let mut buf = Vec::new();
    write_trajectory(&mut buf, &samples).unwrap();
    let back = parse_trajectory(Path::new("g"), std::str::from_utf8(&buf).unwrap()).unwrap();
    for (a, b) in back.samples().iter().zip(&samples) {
        assert_eq!((a.t, a.position), (b.t, b.position));
        assert!((a.orientation.coords - b.orientation.coords).norm() < 1e-15);
    }

    let c = Calib { fx: 199.0923, fy: 198.8288, cx: 132.19, cy: 110.71, dist: [-0.368, 0.150, -0.0003, -0.0008, 1e-5], width: 240, height: 180 };
    let mut buf = Vec::new();
    write_calib(&mut buf, &c).unwrap();
    assert_eq!(parse_calib(Path::new("c"), std::str::from_utf8(&buf).unwrap(), (1, 1)).unwrap(), c);
}

#[test]
fn parsing_is_fast() {
    let n = 1_000_000;
    let events: Vec<Event> = (0..n)
        .map(|i| Event { t: i as f64 * 1e-6, x: (i % 240) as u16, y: (i / 240 % 180) as u16, polarity: i % 2 == 0 })
        .collect();
    let mut buf = Vec::new();
    write_events(&mut buf, &events).unwrap();
    let text = String::from_utf8(buf).unwrap();
    let start = std::time::Instant::now();
    let back = parse_events(Path::new("e"), &text, 240, 180).unwrap();
    let dt = start.elapsed().as_secs_f64();
    assert_eq!(back.len(), n);
    eprintln!("parsed {n} events in {dt:.3} s ({:.1} M events/s)", n as f64 / dt / 1e6);
    if !cfg!(debug_assertions) {
        assert!(dt < 1.0, "parsing 1M events took {dt} s");
    }
}

fn line_strategy() -> impl Strategy<Value = String> {
    let tok = prop_oneof![
        Just("0".to_string()),
        Just("1".to_string()),
        Just("-1".to_string()),
        Just("nan".to_string()),
        Just("inf".to_string()),
        Just("#".to_string()),
        Just("1e308".to_string()),
        Just("99999999999999999999".to_string()),
        (-1e3f64..1e3).prop_map(|v| v.to_string()),
        (0u32..100_000).prop_map(|v| v.to_string()),
        "[ -~]{0,6}".prop_map(|s| s),
        "\\PC{0,4}".prop_map(|s| s),
    ];
    proptest::collection::vec(tok, 0..11).prop_map(|v| v.join(" "))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(400))]
    #[test]
    fn random_text_never_panics(lines in proptest::collection::vec(line_strategy(), 0..8), raw in "\\PC{0,80}") {
        let text = lines.join("\n");
        for t in [&text, &raw] {
            let _ = parse_events(Path::new("e"), t, 240, 180);
            let _ = parse_trajectory(Path::new("g"), t);
            let _ = parse_calib(Path::new("c"), t, (240, 180));
            if let Ok(c) = parse_calib(Path::new("c"), t, (24, 18)) {
                let lut = c.rectification_lut();
                prop_assert!(lut.xy.iter().all(|p| p[0].is_finite() || !c.fx.is_finite()));
            }
            if let Ok(tr) = parse_trajectory(Path::new("g"), t) {
                let (a, b) = tr.time_span();
                let _ = tr.pose_at((a + b) / 2.0);
                let _ = tr.pose_at(b + 1.0);
            }
        }
    }
}
