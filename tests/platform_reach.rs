//! The mechanism's reach: every condition of `[reach]` just inside and just outside its
//! threshold, `platform ik` below the base, and a trajectory through the base whose
//! envelopes are those of its reachable part.

use seakeep::platform::{
    Platform, PlatformConfig, PlatformError, Pose, Reach, ReachLimit, trajectory_from_columns,
};

use super::common::seakeep;

fn with_reach(reach: Reach) -> Platform {
    Platform::from_config(PlatformConfig {
        reach: Some(reach),
        ..PlatformConfig::default()
    })
    .unwrap()
}

/// The condition a pose breaks, or `None` when it is reachable.
fn broken(p: &Platform, pose: Pose) -> Option<(ReachLimit, Option<usize>)> {
    match p.inverse_kinematics(&pose) {
        Ok(_) => None,
        Err(PlatformError::Unreachable { violation, .. }) => Some((violation.limit, violation.leg)),
        Err(e) => panic!("unexpected error {e}"),
    }
}

/// The pose `at(edge - step)` is reachable and `at(edge + step)` breaks `want` (the limit
/// and its leg).
fn binds(
    p: &Platform,
    at: impl Fn(f64) -> Pose,
    edge: f64,
    step: f64,
    want: (ReachLimit, Option<usize>),
) {
    assert_eq!(broken(p, at(edge - step)), None);
    assert_eq!(broken(p, at(edge + step)), Some(want));
}

fn pose(h_m: f64, roll_deg: f64, pitch_rad: f64) -> Pose {
    Pose {
        h_m,
        roll_rad: roll_deg.to_radians(),
        pitch_rad,
    }
}

/// Only the condition under test binds: the others are at their loosest valid values.
fn loose() -> Reach {
    Reach {
        min_clearance_m: 0.0,
        min_leg_length_m: 1e-9,
        min_u_dot_v: 1e-6,
        max_condition_number: f64::INFINITY,
    }
}

#[test]
fn the_universal_joint_must_stand_above_the_base_plus_its_clearance() {
    let p = with_reach(Reach {
        min_clearance_m: 0.1,
        ..loose()
    });
    let at = |h: f64| pose(h, 0.0, 0.0);
    binds(&p, at, 0.1, -1e-12, (ReachLimit::BelowBase, None));
}

#[test]
fn a_spherical_joint_below_the_base_plane_is_out_of_reach() {
    // Pitch p lowers D_1 to h - a tan p: at h = 0.2 m, a = 0.3 m it meets the base plane
    // at p = atan(2/3).
    let p = with_reach(loose());
    let edge = (0.2f64 / 0.3).atan();
    let at = |pitch: f64| pose(0.2, 0.0, pitch);
    binds(&p, at, edge, 1e-6, (ReachLimit::BelowBase, Some(1)));
}

#[test]
fn legs_shorter_than_the_default_minimum_are_out_of_reach() {
    // Level poses have vertical legs as long as h; the default minimum is 0.3 m.
    let p = Platform::default_paper();
    let h0 = p.home_height_m();
    let at = |h: f64| p.pose_from_heave(h - h0, 0.0, 0.0);
    binds(&p, at, 0.3, -1e-9, (ReachLimit::LegLength, Some(1)));
}

#[test]
fn the_slider_angle_binds_at_the_default_half() {
    // u_1 · v_1 = cos(pitch): the default 0.5 binds at 60°; legs 2 and 3 keep 0.75 + .
    let p = with_reach(Reach {
        min_u_dot_v: seakeep::platform::reach::DEFAULT_MIN_U_DOT_V,
        ..loose()
    });
    let edge = 0.5f64.acos();
    let at = |pitch: f64| pose(0.9, 0.0, pitch);
    binds(&p, at, edge, 1e-9, (ReachLimit::SliderAngle, Some(1)));
}

#[test]
fn the_condition_number_binds_at_its_threshold() {
    let at = pose(0.9, 10.0, 40f64.to_radians());
    let kappa = with_reach(loose())
        .inverse_kinematics(&at)
        .unwrap()
        .condition_number;
    assert!(kappa > 1.5 && kappa < 100.0, "{kappa}");
    let inside = with_reach(Reach {
        max_condition_number: kappa * (1.0 + 1e-9),
        ..loose()
    });
    assert_eq!(broken(&inside, at), None);
    let outside = with_reach(Reach {
        max_condition_number: kappa * (1.0 - 1e-9),
        ..loose()
    });
    assert_eq!(broken(&outside, at), Some((ReachLimit::Conditioning, None)));
}

#[test]
fn the_requirement_box_is_inside_the_default_reach_with_the_documented_figures() {
    // Every corner and edge of roll ±15°, pitch ±15°, heave ±250 mm.
    let p = Platform::default_paper();
    let (mut kappa_max, mut uv_min): (f64, f64) = (0.0, 1.0);
    for h in [-0.25, 0.0, 0.25] {
        for r in [-15.0, 0.0, 15.0] {
            for q in [-15.0f64, 0.0, 15.0] {
                let ik = p
                    .inverse_kinematics(&p.pose_from_heave(h, f64::to_radians(r), q.to_radians()))
                    .unwrap();
                kappa_max = kappa_max.max(ik.condition_number);
                uv_min = ik.legs.iter().fold(uv_min, |m, l| m.min(l.u_dot_v));
            }
        }
    }
    // The figures the defaults' documentation quotes.
    assert!(kappa_max < 2.7, "{kappa_max}");
    assert!(uv_min > 0.93, "{uv_min}");
}

#[test]
fn an_invalid_reach_table_is_an_error_naming_its_key() {
    let err = Platform::from_config(PlatformConfig {
        reach: Some(Reach {
            min_u_dot_v: 1.5,
            ..Reach::default()
        }),
        ..PlatformConfig::default()
    })
    .unwrap_err();
    assert!(err.to_string().contains("reach.min_u_dot_v = 1.5"), "{err}");
    let text = std::fs::read_to_string("trials/hsb-platform.toml").unwrap()
        + "\n[reach]\nmin_leg_length_m = 0.95\n";
    let err = Platform::from_toml_str(&text, std::path::Path::new("p.toml")).unwrap_err();
    assert!(err.to_string().contains("home_height_m"), "{err}");
    assert!(
        err.to_string().contains("below reach.min_leg_length_m"),
        "{err}"
    );
}

#[test]
fn platform_ik_below_the_base_exits_2_naming_p_and_the_base_plane() {
    // `platform ik` at a level pose of `heave_m`: it fails; its error.
    let ik_error = |heave_m: &str| {
        let out = seakeep(&[
            "platform",
            "ik",
            "--heave-m",
            heave_m,
            "--roll-deg",
            "0",
            "--pitch-deg",
            "0",
        ]);
        assert_eq!(out.status.code(), Some(2));
        String::from_utf8_lossy(&out.stderr).into_owned()
    };
    let err = ik_error("-5");
    assert!(err.contains("outside the mechanism's reach"), "{err}");
    assert!(err.contains("universal joint P is at -4.1000 m"), "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    // A leg too short is named with its leg.
    let err = ik_error("-0.7");
    assert!(err.contains("leg 1: actuator length 0.2000 m"), "{err}");
}

#[test]
fn a_trajectory_through_the_base_has_the_envelopes_of_its_reachable_part() {
    let p = Platform::default_paper();
    let fs = 50.0;
    let n = 1000;
    let w = 2.0 * std::f64::consts::PI * 0.25;
    let t: Vec<f64> = (0..n).map(|i| i as f64 / fs).collect();
    // Heave of 1.2 m amplitude about a 0.9 m home height: twice a cycle through the base.
    let heave: Vec<f64> = t.iter().map(|t| 1.2 * (w * t).sin()).collect();
    let rate: Vec<f64> = t.iter().map(|t| 1.2 * w * (w * t).cos()).collect();
    let acc: Vec<f64> = t.iter().map(|t| -1.2 * w * w * (w * t).sin()).collect();
    let roll: Vec<f64> = t.iter().map(|t| 0.1 * (0.7 * t).sin()).collect();
    let zero = vec![0.0; n];
    let traj = trajectory_from_columns(
        &t,
        [&heave, &roll, &zero],
        [&rate, &zero, &zero],
        [&acc, &zero, &zero],
    );
    let (samples, unreachable) = p.run_trajectory_lenient(&traj);
    let lost: usize = unreachable.iter().map(|u| u.samples).sum();
    assert_eq!(samples.len() + lost, n);
    // At least every sample with h < 0.3 m (1.2 sin < -0.6, a third of each cycle; the
    // roll shortens legs 2 and 3 a little more).
    let through = (0..n).filter(|&i| 0.9 + heave[i] < 0.3).count();
    assert!(
        lost >= through && lost < through + 20,
        "{lost} vs {through}"
    );
    assert!(
        unreachable
            .iter()
            .all(|u| u.limit == Some(ReachLimit::LegLength)),
        "{unreachable:?}"
    );
    // The reachable part alone, run strictly: the same envelopes, to the bit.
    let reach = |i: usize| {
        p.inverse_kinematics(&p.pose_from_heave(heave[i], roll[i], 0.0))
            .is_ok()
    };
    let kept: Vec<usize> = (0..n).filter(|&i| reach(i)).collect();
    assert_eq!(kept.len(), samples.len());
    let pick = |x: &[f64]| kept.iter().map(|&i| x[i]).collect::<Vec<f64>>();
    let reachable = trajectory_from_columns(
        &pick(&t),
        [&pick(&heave), &pick(&roll), &pick(&zero)],
        [&pick(&rate), &pick(&zero), &pick(&zero)],
        [&pick(&acc), &pick(&zero), &pick(&zero)],
    );
    let mut strict = Vec::new();
    p.run_trajectory(&reachable, None, &mut strict).unwrap();
    let (a, b) = (p.needs(&samples), p.needs(&strict));
    assert_eq!(a.legs, b.legs);
    assert_eq!(a.condition_max, b.condition_max);
    // No force of the envelope comes from a pose through the base: the legs stay at or
    // above 0.3 m and the forces within a few times the static load.
    for leg in &a.legs {
        assert!(leg.stroke_min_m >= 0.3, "{leg:?}");
        assert!(leg.force_max_n < 1e5 && leg.force_min_n > -1e5, "{leg:?}");
    }
}

#[test]
fn an_impossible_platform_is_refused_naming_its_key() {
    // A 1e-9 m base radius gave forces of 1e11 N; a 1e300 kg cabin 1e301 N; three base
    // joints at one angle were blamed on platform_angles_deg.
    let text = std::fs::read_to_string("trials/hsb-platform.toml").unwrap();
    for (from, to, key) in [
        (
            "base_radius_m = [0.3, 0.3, 0.3]",
            "base_radius_m = [1e-9, 1e-9, 1e-9]",
            "base_radius_m",
        ),
        ("platform_kg = 1176.0", "platform_kg = 1e300", "platform_kg"),
        (
            "base_angles_deg = [0.0, 120.0, 240.0]",
            "base_angles_deg = [0.0, 0.0, 0.0]",
            "base_angles_deg",
        ),
        (
            "platform_angles_deg = [0.0, 120.0, 240.0]",
            "platform_angles_deg = [0.0, 120.0, 120.0]",
            "platform_angles_deg",
        ),
        (
            "slider_inertia_kgm2 = [0.002, 0.002, 0.002]",
            "slider_inertia_kgm2 = [1e300, 1e300, 1e300]",
            "slider_inertia_kgm2",
        ),
    ] {
        assert!(text.contains(from), "{from}");
        let bad = text.replace(from, to);
        let err = Platform::from_toml_str(&bad, std::path::Path::new("p.toml"))
            .unwrap_err()
            .to_string();
        assert!(err.contains(&format!("{key} =")), "{to}: {err}");
        assert_eq!(err.lines().count(), 1, "{err}");
    }
    // A base half the paper's, angles 20° off, still a platform.
    let ok = text
        .replace(
            "base_radius_m = [0.3, 0.3, 0.3]",
            "base_radius_m = [0.15, 0.15, 0.15]",
        )
        .replace(
            "base_angles_deg = [0.0, 120.0, 240.0]",
            "base_angles_deg = [0.0, 100.0, 240.0]",
        );
    assert!(Platform::from_toml_str(&ok, std::path::Path::new("p.toml")).is_ok());
}

/// Poses over and beyond the requirement box: heave ±0.4 m about home, roll and pitch
/// ±40° (the default platform's h0 is 0.9 m).
fn pose_grid() -> Vec<Pose> {
    let mut out = Vec::new();
    for i in 0..=8 {
        for j in 0..=16 {
            for k in 0..=16 {
                out.push(pose(
                    0.5 + 0.1 * i as f64,
                    -40.0 + 5.0 * j as f64,
                    (-40.0 + 5.0 * k as f64).to_radians(),
                ));
            }
        }
    }
    out
}

#[test]
fn the_condition_bound_is_never_below_the_condition_number() {
    let p = with_reach(loose());
    let (mut n, mut worst) = (0, 0.0f64);
    for at in pose_grid() {
        let Ok(ik) = p.inverse_kinematics(&at) else {
            continue;
        };
        let (exact, bound) = (ik.condition_number, p.condition_bound(&ik));
        assert!(bound >= exact, "{at:?}: bound {bound} < exact {exact}");
        worst = worst.max(bound / exact);
        n += 1;
    }
    // 2601 poses, and the bound within a small factor (2 for an isotropic Jacobian).
    assert!(n > 2000, "{n}");
    assert!(worst < 10.0, "{worst}");
}

/// The feasibility test takes a pose on the cheap bound when it can and on the exact
/// condition number otherwise; with the threshold at the median of the grid's bounds,
/// both branches admit poses, some are refused, and every pose gets the exact test's
/// answer.
#[test]
fn the_fit_test_admits_exactly_the_poses_the_exact_condition_number_admits() {
    let loose_p = with_reach(loose());
    let poses: Vec<(Pose, f64, f64)> = pose_grid()
        .into_iter()
        .filter_map(|at| {
            let ik = loose_p.inverse_kinematics(&at).ok()?;
            Some((at, ik.condition_number, loose_p.condition_bound(&ik)))
        })
        .collect();
    let mut bounds: Vec<f64> = poses.iter().map(|(_, _, b)| *b).collect();
    bounds.sort_by(f64::total_cmp);
    let max = bounds[bounds.len() / 2];
    let p = with_reach(Reach {
        max_condition_number: max,
        ..loose()
    });
    let (mut by_bound, mut by_exact, mut refused) = (0, 0, 0);
    for (at, kappa, bound) in &poses {
        let row = seakeep::platform::TrajectoryRow {
            line: 0,
            t_s: 0.0,
            heave_m: at.h_m - p.config().home_height_m,
            roll_rad: at.roll_rad,
            pitch_rad: at.pitch_rad,
            q_dot: Default::default(),
            q_ddot: Default::default(),
        };
        let trajectory = seakeep::platform::Trajectory::from(vec![row]);
        let fits = seakeep::washout::fit::fits(&p, &trajectory);
        assert_eq!(
            fits,
            *kappa <= max,
            "{at:?}: condition number {kappa}, limit {max}"
        );
        match (fits, *bound <= max) {
            (true, true) => by_bound += 1,
            (true, false) => by_exact += 1,
            (false, _) => refused += 1,
        }
    }
    assert!(
        by_bound > 1000 && by_exact > 1000 && refused >= 10,
        "{by_bound} {by_exact} {refused}"
    );
}
