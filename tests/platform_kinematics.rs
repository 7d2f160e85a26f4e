//! Kinematics: analytic Jacobians and accelerations against finite differences of the
//! closed-form IK, FK(IK(q)) = q, the condition number against its closed form at home,
//! and the errors of bad poses and bad platform files.

use std::path::Path;

use nalgebra::Vector3;
use proptest::prelude::*;
use seakeep::platform::{LimitKind, Limits, Platform, PlatformConfig, PlatformError, Pose};

/// A geometry without symmetry (radii, angles, centre of mass and inertia all distinct).
pub(crate) fn unsymmetric() -> PlatformConfig {
    PlatformConfig {
        base_radius_m: [0.28, 0.33, 0.31],
        base_angles_deg: [5.0, 118.0, 247.0],
        platform_angles_deg: [-3.0, 125.0, 236.0],
        home_height_m: 0.95,
        platform_com_m: [0.05, -0.03, 0.12],
        platform_inertia_kgm2: [
            [450.0, 12.0, -8.0],
            [12.0, 600.0, 15.0],
            [-8.0, 15.0, 620.0],
        ],
        ..PlatformConfig::default()
    }
}

fn platforms() -> [Platform; 2] {
    [
        Platform::default_paper(),
        Platform::from_config(unsymmetric()).unwrap(),
    ]
}

const POSES: [[f64; 3]; 5] = [
    [0.9, 0.0, 0.0],
    [1.05, 0.2, -0.15],
    [0.75, -0.25, 0.2],
    [0.95, 0.1, 0.26],
    [0.8, -0.05, -0.3],
];

/// Joint coordinates (l, θ, b) of the three legs, from the closed-form IK.
fn joints(p: &Platform, q: &Vector3<f64>) -> [[f64; 3]; 3] {
    let ik = p.inverse_kinematics(&Pose::from_vector(q)).unwrap();
    ik.legs.map(|l| [l.length_m, l.theta_rad, l.slider_m])
}

#[test]
fn jacobians_match_finite_differences_of_the_ik() {
    // 4th-order central differences, step 1e-4: truncation ~1e-16, rounding ~1e-12.
    let step = 1e-4;
    let mut worst: f64 = 0.0;
    for p in platforms() {
        for q in POSES {
            let q = Vector3::from(q);
            let ik = p.inverse_kinematics(&Pose::from_vector(&q)).unwrap();
            let jac = p.jacobians(&ik);
            for k in 0..3 {
                let at = |s: f64| {
                    let mut qq = q;
                    qq[k] += s * step;
                    joints(&p, &qq)
                };
                let (m2, m1, p1, p2) = (at(-2.0), at(-1.0), at(1.0), at(2.0));
                for leg in 0..3 {
                    for (j, analytic) in [jac.length, jac.theta, jac.slider].iter().enumerate() {
                        let fd = (m2[leg][j] - 8.0 * m1[leg][j] + 8.0 * p1[leg][j] - p2[leg][j])
                            / (12.0 * step);
                        let err = (analytic[(leg, k)] - fd).abs();
                        worst = worst.max(err);
                        assert!(
                            err < 1e-7,
                            "leg {leg} coord {j} dq{k}: {} vs {fd}",
                            analytic[(leg, k)]
                        );
                    }
                }
            }
            // The paper's form J l̇ = K w with w = G q̇.
            let lhs = jac.j * jac.length;
            let rhs = jac.k * jac.g;
            assert!((lhs - rhs).abs().max() < 1e-14);
        }
    }
    println!("worst Jacobian error vs finite differences: {worst:.2e}");
}

#[test]
fn rates_and_accelerations_match_finite_differences_along_a_path() {
    // q(t) = q0 + q̇ t + q̈ t²/2; derivatives of the joint coordinates at t = 0 by 5-point
    // stencils with step 1e-3 (second derivative rounding ~1e-10, truncation ~1e-14).
    let dt = 1e-3;
    let q_dot = Vector3::new(0.3, -0.7, 0.5);
    let q_ddot = Vector3::new(-1.5, 2.0, -3.0);
    let (mut worst_v, mut worst_a): (f64, f64) = (0.0, 0.0);
    for p in platforms() {
        for q in POSES {
            let q = Vector3::from(q);
            let at = |s: f64| {
                let t = s * dt;
                joints(&p, &(q + q_dot * t + q_ddot * (0.5 * t * t)))
            };
            let (m2, m1, z, p1, p2) = (at(-2.0), at(-1.0), at(0.0), at(1.0), at(2.0));
            let ik = p.inverse_kinematics(&Pose::from_vector(&q)).unwrap();
            let rates = p.leg_rates(&ik, &q_dot);
            let accs = p.leg_accelerations(&ik, &q_dot, &q_ddot);
            for leg in 0..3 {
                let r = [
                    rates[leg].length_mps,
                    rates[leg].theta_radps,
                    rates[leg].slider_mps,
                ];
                let a = [
                    accs[leg].length_mps2,
                    accs[leg].theta_radps2,
                    accs[leg].slider_mps2,
                ];
                for j in 0..3 {
                    let v_fd = (m2[leg][j] - 8.0 * m1[leg][j] + 8.0 * p1[leg][j] - p2[leg][j])
                        / (12.0 * dt);
                    let a_fd = (-m2[leg][j] + 16.0 * m1[leg][j] - 30.0 * z[leg][j]
                        + 16.0 * p1[leg][j]
                        - p2[leg][j])
                        / (12.0 * dt * dt);
                    worst_v = worst_v.max((r[j] - v_fd).abs());
                    worst_a = worst_a.max((a[j] - a_fd).abs());
                    assert!(
                        (r[j] - v_fd).abs() < 1e-7,
                        "rate leg {leg} coord {j}: {} vs {v_fd}",
                        r[j]
                    );
                    assert!(
                        (a[j] - a_fd).abs() < 1e-7,
                        "accel leg {leg} coord {j}: {} vs {a_fd}",
                        a[j]
                    );
                }
            }
        }
    }
    println!("worst rate error {worst_v:.2e}, worst acceleration error {worst_a:.2e}");
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 200, failure_persistence: None, ..ProptestConfig::default() })]
    #[test]
    fn forward_kinematics_inverts_the_ik(
        h in 0.6f64..1.3,
        roll in -0.45f64..0.45,
        pitch in -0.45f64..0.45,
        which in 0usize..2,
    ) {
        let p = &platforms()[which];
        let pose = Pose { h_m: h, roll_rad: roll, pitch_rad: pitch };
        let lengths = p.inverse_kinematics(&pose).unwrap().legs.map(|l| l.length_m);
        let back = p.forward_kinematics(&lengths, &p.home_pose()).unwrap();
        prop_assert!((back.to_vector() - pose.to_vector()).amax() < 1e-10, "{back:?} vs {pose:?}");
    }
}

#[test]
fn forward_kinematics_fails_cleanly_on_unreachable_lengths() {
    let p = Platform::default_paper();
    // Legs cannot differ by more than the mechanism allows: |l_i - l_j| ≫ the radii.
    let err = p
        .forward_kinematics(&[0.2, 3.0, 0.2], &p.home_pose())
        .unwrap_err();
    assert!(
        matches!(
            err,
            PlatformError::NoConvergence { .. }
                | PlatformError::ActuatorSingular { .. }
                | PlatformError::Unreachable { .. }
        ),
        "{err}"
    );
    let err = p
        .forward_kinematics(&[f64::NAN, 0.9, 0.9], &p.home_pose())
        .unwrap_err();
    assert!(matches!(err, PlatformError::NonFinite { .. }), "{err}");
}

#[test]
fn condition_number_at_home_is_sqrt2() {
    // At home ∂l_i/∂q = (1, a sin α_i, -a cos α_i); homogenised by a: JᵀJ = diag(3, 1.5, 1.5).
    let p = Platform::default_paper();
    let ik = p.inverse_kinematics(&p.home_pose()).unwrap();
    let jac = p.jacobians(&ik);
    for (i, alpha) in [0.0f64, 120.0, 240.0].iter().enumerate() {
        let a = alpha.to_radians();
        assert!((jac.length[(i, 0)] - 1.0).abs() < 1e-15);
        assert!((jac.length[(i, 1)] - 0.3 * a.sin()).abs() < 1e-15);
        assert!((jac.length[(i, 2)] + 0.3 * a.cos()).abs() < 1e-15);
    }
    assert!((p.condition_number(&ik) - 2f64.sqrt()).abs() < 1e-12);
    // It grows towards the pitch singularity (u_1 · v_1 = cos(pitch) -> 0), past the
    // default reach: seen on a platform without it.
    let p = Platform::from_config(seakeep::platform::PlatformConfig {
        reach: Some(seakeep::platform::Reach {
            min_u_dot_v: 1e-6,
            min_leg_length_m: 1e-9,
            max_condition_number: f64::INFINITY,
            ..Default::default()
        }),
        ..Default::default()
    })
    .unwrap();
    let mut last = p.condition_number(&ik);
    // (Up to 71°: beyond it leg 1's spherical joint would go below the base plane.)
    for deg in [30.0, 50.0, 65.0, 71.0] {
        let pose = Pose {
            h_m: 0.9,
            roll_rad: 0.0,
            pitch_rad: f64::to_radians(deg),
        };
        let k = p.condition_number(&p.inverse_kinematics(&pose).unwrap());
        assert!(k > last, "{deg}: {k} <= {last}");
        last = k;
    }
    assert!(last > 3.0, "{last}");
}

#[test]
fn singular_flat_and_nan_poses_are_errors() {
    let p = Platform::default_paper();
    let pitch90 = Pose {
        h_m: 0.9,
        roll_rad: 0.0,
        pitch_rad: std::f64::consts::FRAC_PI_2,
    };
    let err = p.inverse_kinematics(&pitch90).unwrap_err();
    assert!(
        matches!(
            err,
            PlatformError::Unreachable {
                violation: seakeep::platform::ReachViolation {
                    limit: seakeep::platform::ReachLimit::SliderAngle,
                    leg: Some(1),
                    ..
                },
                ..
            }
        ),
        "{err}"
    );
    assert!(err.to_string().contains("leg 1: u·v = 0.0000"), "{err}");
    let flat = Pose {
        h_m: 0.0,
        roll_rad: 0.0,
        pitch_rad: 0.0,
    };
    let err = p.inverse_kinematics(&flat).unwrap_err();
    assert!(matches!(err, PlatformError::Unreachable { .. }), "{err}");
    assert!(
        err.to_string().contains("not above the base plane"),
        "{err}"
    );
    let nan = Pose {
        h_m: 0.9,
        roll_rad: f64::NAN,
        pitch_rad: 0.0,
    };
    let err = p.inverse_kinematics(&nan).unwrap_err();
    assert!(err.to_string().contains("roll_rad = NaN"), "{err}");
}

#[test]
fn a_pose_outside_the_limits_is_an_error_naming_the_limit() {
    let cfg = PlatformConfig {
        limits: Some(Limits {
            stroke_max_m: Some(0.95),
            ..Limits::default()
        }),
        ..PlatformConfig::default()
    };
    let p = Platform::from_config(cfg).unwrap();
    let pose = p.pose_from_heave(0.1, 0.0, 0.0);
    let err = p.inverse_kinematics_within_limits(&pose).unwrap_err();
    match &err {
        PlatformError::OutsideLimits(v) => {
            assert_eq!((v.leg, v.limit), (1, LimitKind::StrokeMax));
            assert!((v.value - 1.0).abs() < 1e-12 && v.bound == 0.95);
        }
        other => panic!("{other}"),
    }
    assert!(
        err.to_string().contains("limits.stroke_max_m = 0.95"),
        "{err}"
    );
    assert!(p.inverse_kinematics_within_limits(&p.home_pose()).is_ok());
}

fn default_toml() -> String {
    toml::to_string(&PlatformConfig::default()).unwrap()
}

fn parse(text: &str) -> Result<Platform, PlatformError> {
    Platform::from_toml_str(text, Path::new("test.toml"))
}

#[test]
fn the_default_toml_round_trips() {
    let p = parse(&default_toml()).unwrap();
    assert_eq!(p, Platform::default_paper());
}

#[test]
fn bad_platform_files_are_errors_naming_the_key() {
    let base = default_toml();
    let missing: String = base
        .lines()
        .filter(|l| !l.starts_with("central_kg"))
        .collect::<Vec<_>>()
        .join("\n");
    let err = parse(&missing).unwrap_err();
    assert!(
        err.to_string().contains("test.toml") && err.to_string().contains("central_kg"),
        "{err}"
    );

    let err = parse(&format!("{base}\nyaw_deg = 3.0\n")).unwrap_err();
    assert!(err.to_string().contains("yaw_deg"), "{err}");

    let negative = base.replace("platform_kg = 1176.0", "platform_kg = -1176.0");
    let err = parse(&negative).unwrap_err();
    assert!(
        matches!(&err, PlatformError::InvalidParameter { key, .. } if key == "platform_kg"),
        "{err}"
    );
    assert!(err.to_string().contains("-1176"), "{err}");

    let cases = [
        (
            "[[441.0, 5.0, 0.0], [0.0, 612.5, 0.0], [0.0, 0.0, 612.5]]",
            "symmetric",
        ),
        (
            "[[441.0, 0.0, 0.0], [0.0, -612.5, 0.0], [0.0, 0.0, 612.5]]",
            "positive definite",
        ),
    ];
    for (matrix, what) in cases {
        let cfg = PlatformConfig {
            platform_inertia_kgm2: toml::from_str::<Wrap>(&format!("m = {matrix}")).unwrap().m,
            ..PlatformConfig::default()
        };
        let err = Platform::from_config(cfg).unwrap_err();
        assert!(
            err.to_string().contains("platform_inertia_kgm2") && err.to_string().contains(what),
            "{err}"
        );
    }
    let cfg = PlatformConfig {
        lower_link_inertia_kgm2: [1.0, 0.1, 0.1],
        ..PlatformConfig::default()
    };
    let err = Platform::from_config(cfg).unwrap_err();
    assert!(err.to_string().contains("lower_link_inertia_kgm2"), "{err}");

    let limits = Limits {
        stroke_min_m: Some(1.2),
        stroke_max_m: Some(1.0),
        ..Limits::default()
    };
    let err = Platform::from_config(PlatformConfig {
        limits: Some(limits),
        ..PlatformConfig::default()
    })
    .unwrap_err();
    assert!(err.to_string().contains("limits.stroke_min_m"), "{err}");

    let crossed = PlatformConfig {
        platform_angles_deg: [90.0, 210.0, 330.0],
        ..PlatformConfig::default()
    };
    let err = Platform::from_config(crossed).unwrap_err();
    assert!(err.to_string().contains("platform_angles_deg"), "{err}");
}

#[derive(serde::Deserialize)]
struct Wrap {
    m: [[f64; 3]; 3],
}
