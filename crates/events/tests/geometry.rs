//! Pose interpolation, rectification and packets.

use std::f64::consts::FRAC_PI_2;

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use slamhdl_events::*;

fn sample(t: f64, p: [f64; 3], q: UnitQuaternion<f64>) -> PoseSample {
    PoseSample { t, position: Vector3::from(p), orientation: q }
}

#[test]
fn pose_is_exact_at_samples_and_none_outside() {
    let q = |a: f64| UnitQuaternion::from_euler_angles(0.3 * a, -0.2 * a, a);
    let s = vec![
        sample(0.0, [0.0, 0.0, 0.0], q(0.0)),
        sample(0.5, [0.1, -0.3, 0.7], q(0.4)),
        sample(1.25, [1.0, 2.0, -3.0], q(-1.3)),
        sample(2.0, [0.3, 0.2, 0.1], q(2.9)),
    ];
    let tr = Trajectory::new(s.clone()).unwrap();
    for x in &s {
        let p = tr.pose_at(x.t).unwrap();
        assert_eq!(p.translation.vector, x.position);
        assert_eq!(p.rotation, x.orientation);
    }
    assert!(tr.pose_at(-1e-9).is_none());
    assert!(tr.pose_at(2.0 + 1e-9).is_none());
    assert!(tr.pose_at(f64::NAN).is_none());
    assert_eq!(tr.time_span(), (0.0, 2.0));
    assert_eq!(tr.mid_time(), 1.0);
    // Continuity at a sample from both sides.
    let a = tr.pose_at(0.5 - 1e-9).unwrap();
    let b = tr.pose_at(0.5 + 1e-9).unwrap();
    assert!((a.translation.vector - b.translation.vector).norm() < 1e-7);
    assert!(a.rotation.angle_to(&b.rotation) < 1e-7);
}

#[test]
fn midpoint_of_pure_translation() {
    let tr = Trajectory::new(vec![
        sample(1.0, [0.0, 1.0, 2.0], UnitQuaternion::identity()),
        sample(3.0, [2.0, -1.0, 4.0], UnitQuaternion::identity()),
    ])
    .unwrap();
    let p = tr.pose_at(2.0).unwrap();
    assert!((p.translation.vector - Vector3::new(1.0, 0.0, 3.0)).norm() < 1e-15);
    assert!(p.rotation.angle() < 1e-15);
    let p = tr.pose_at(1.5).unwrap();
    assert!((p.translation.vector - Vector3::new(0.5, 0.5, 2.5)).norm() < 1e-15);
}

#[test]
fn midpoint_of_pure_rotation_about_z() {
    let rz = |a: f64| UnitQuaternion::from_axis_angle(&Vector3::z_axis(), a);
    let tr = Trajectory::new(vec![sample(0.0, [0.5, 0.5, 0.5], rz(0.0)), sample(1.0, [0.5, 0.5, 0.5], rz(FRAC_PI_2))]).unwrap();
    let p = tr.pose_at(0.5).unwrap();
    assert!(p.rotation.angle_to(&rz(FRAC_PI_2 / 2.0)) < 1e-14, "{}", p.rotation.angle());
    assert!((p.translation.vector - Vector3::new(0.5, 0.5, 0.5)).norm() < 1e-14);
    let p = tr.pose_at(0.25).unwrap();
    assert!(p.rotation.angle_to(&rz(FRAC_PI_2 / 4.0)) < 1e-14);
}

#[test]
fn se3_interpolation_is_a_screw_motion() {
    // A camera on a circle looking at its centre: T(a) = Rot_y(a) * T(0)
    // (rotation about the vertical axis through the origin). SE(3)
    // interpolation of two poses of it stays on the circle.
    let ry = |a: f64| Isometry3::from_parts(Translation3::identity(), UnitQuaternion::from_axis_angle(&Vector3::y_axis(), a));
    let c0 = Isometry3::from_parts(Translation3::new(0.0, 0.0, -2.0), UnitQuaternion::identity());
    let t0 = ry(0.0) * c0;
    let t1 = ry(0.8) * c0;
    let m = interpolate_se3(&t0, &t1, 0.5);
    let expect = ry(0.4) * c0;
    assert!((m.translation.vector - expect.translation.vector).norm() < 1e-14);
    assert!(m.rotation.angle_to(&expect.rotation) < 1e-14);
    let e = interpolate_se3(&t0, &t1, 1.0);
    assert!((e.translation.vector - t1.translation.vector).norm() < 1e-14);
    // Shortest path even when the quaternions have opposite signs.
    let q1 = UnitQuaternion::new_unchecked(-*UnitQuaternion::from_axis_angle(&Vector3::z_axis(), 0.2).quaternion());
    let a = Isometry3::from_parts(Translation3::identity(), UnitQuaternion::identity());
    let b = Isometry3::from_parts(Translation3::identity(), q1);
    let m = interpolate_se3(&a, &b, 0.5);
    assert!((m.rotation.angle() - 0.1).abs() < 1e-14);
}

#[test]
fn zero_distortion_lut_is_the_identity() {
    let c = Calib::pinhole(200.0, 201.0, 119.3, 90.7, 240, 180);
    let lut = c.rectification_lut();
    assert_eq!((lut.width, lut.height, lut.xy.len()), (240, 180, 240 * 180));
    for y in 0..180 {
        for x in 0..240 {
            assert_eq!(lut.get(x, y), Some([x as f64, y as f64]));
        }
    }
    assert_eq!(lut.get(240, 0), None);
    assert_eq!(c.distort(0.3, -0.2), (0.3, -0.2));
}

#[test]
fn undistortion_inverts_distortion() {
    // The DAVIS 240C calibration of the Event Camera Dataset.
    let c = Calib {
        fx: 199.092366542,
        fy: 198.82882047,
        cx: 132.192071378,
        cy: 110.712660011,
        dist: [-0.368436311798, 0.150947243557, -0.000296130534385, -0.000759431726241, 0.0],
        width: 240,
        height: 180,
    };
    let lut = c.rectification_lut();
    let mut max_err: f64 = 0.0;
    let mut max_shift: f64 = 0.0;
    for y in 0..180 {
        for x in 0..240 {
            let [u, v] = lut.get(x, y).unwrap();
            let (xd, yd) = c.distort_pixel(u, v);
            max_err = max_err.max((xd - x as f64).abs()).max((yd - y as f64).abs());
            max_shift = max_shift.max((u - x as f64).hypot(v - y as f64));
            // and through the normalised model directly
            let (xn, yn) = c.undistort_normalized((x as f64 - c.cx) / c.fx, (y as f64 - c.cy) / c.fy);
            let (a, b) = c.distort(xn, yn);
            assert!((a * c.fx + c.cx - x as f64).abs() < 1e-8 && (b * c.fy + c.cy - y as f64).abs() < 1e-8);
        }
    }
    assert!(max_err < 1e-8, "distort(undistort(p)) is off by {max_err} px");
    // Barrel distortion: the corners move outwards by several pixels.
    assert!(max_shift > 5.0, "{max_shift}");
}

fn ev(t: f64, i: usize) -> Event {
    Event { t, x: (i % 240) as u16, y: (i / 240 % 180) as u16, polarity: i % 2 == 0 }
}

fn linear_traj(t0: f64, t1: f64) -> Trajectory {
    Trajectory::new(vec![
        sample(t0, [0.0, 0.0, 0.0], UnitQuaternion::identity()),
        sample(t1, [1.0, 0.0, 0.0], UnitQuaternion::identity()),
    ])
    .unwrap()
}

#[test]
fn packets_counts_and_pose_at_event_512() {
    // 5000 events at t = i * 1e-3 (0 .. 4.999 s); trajectory 0.1 .. 4.0 s.
    let events: Vec<Event> = (0..5000).map(|i| ev(i as f64 * 1e-3, i)).collect();
    let tr = linear_traj(0.1, 4.0);
    let (packets, stats) = make_packets(&events, &tr, &PacketOptions::default());
    // inside the span: t in [0.1, 4.0] -> i in 100..=4000, 3901 events.
    assert_eq!(stats.outside_trajectory, 100 + 999);
    assert_eq!(stats.outside_window, 0);
    assert_eq!(packets.len(), 3901 / 1024);
    assert_eq!(stats.partial_packet, 3901 % 1024);
    assert_eq!(stats.total() + (packets.len() * 1024) as u64, 5000);
    for (k, p) in packets.iter().enumerate() {
        assert_eq!(p.events.len(), 1024);
        assert_eq!(p.events[0], events[100 + k * 1024]);
        assert_eq!(p.pose_time, p.events[512].t);
        let expect = tr.pose_at(p.pose_time).unwrap();
        assert_eq!(p.t_w_c, expect);
        assert!((p.t_w_c.translation.vector.x - (p.pose_time - 0.1) / 3.9).abs() < 1e-12);
    }
}

#[test]
fn packets_with_a_window_and_other_sizes() {
    let events: Vec<Event> = (0..3000).map(|i| ev(i as f64 * 1e-3, i)).collect();
    let tr = linear_traj(0.0, 10.0);
    let opts = PacketOptions { size: 100, pose_index: 50, window: Some((0.5, 1.4995)) };
    let (packets, stats) = make_packets(&events, &tr, &opts);
    // window keeps i in 500..=1499: 1000 events, 10 packets.
    assert_eq!(stats, SkipStats { outside_trajectory: 0, outside_window: 2000, partial_packet: 0 });
    assert_eq!(packets.len(), 10);
    assert_eq!(packets[3].pose_time, events[500 + 300 + 50].t);
    // Degenerate options do not panic.
    let (p, s) = make_packets(&events, &tr, &PacketOptions { size: 0, pose_index: 7, window: None });
    assert_eq!((p.len(), s.total()), (3000, 0));
    let (p, s) = make_packets(&events, &tr, &PacketOptions { size: 4096, pose_index: 9999, window: None });
    assert_eq!((p.len(), s.partial_packet), (0, 3000));
    let (p, s) = make_packets(&[], &tr, &PacketOptions::default());
    assert_eq!((p.len(), s.total()), (0, 0));
}
