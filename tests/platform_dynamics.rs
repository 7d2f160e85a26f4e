//! Inverse dynamics against two independent references on the spec's validation
//! trajectories, for the default platform and for a deliberately unsymmetric one:
//!
//! 1. Newton–Euler per body: the 11 moving bodies' 66 equations of motion with all 66
//!    joint reactions (actuator forces among them) as unknowns, solved as one linear
//!    system. Body kinematics come from this file's own closed-form IK evaluated on
//!    second-order Taylor jets in time (exact velocities and accelerations, no finite
//!    differences), sharing no code with the library.
//! 2. The energy balance `Σ F_i l̇_i + P_ext = d/dt (T + V)`, with `T + V` from the same
//!    independent kinematics and `d/dt` a 5-point central difference.

use std::f64::consts::PI;
use std::ops::{Add, Mul, Neg, Sub};

use nalgebra::{DMatrix, DVector, Matrix3, Vector3};
use seakeep::platform::{Platform, PlatformConfig, Pose, State, Wrench};

// ---------- second-order jets: value, first and second time derivative ----------

#[derive(Debug, Clone, Copy)]
struct Jet {
    v: f64,
    d: f64,
    dd: f64,
}

fn c(v: f64) -> Jet {
    Jet { v, d: 0.0, dd: 0.0 }
}

impl Add for Jet {
    type Output = Jet;
    fn add(self, o: Jet) -> Jet {
        Jet {
            v: self.v + o.v,
            d: self.d + o.d,
            dd: self.dd + o.dd,
        }
    }
}
impl Sub for Jet {
    type Output = Jet;
    fn sub(self, o: Jet) -> Jet {
        Jet {
            v: self.v - o.v,
            d: self.d - o.d,
            dd: self.dd - o.dd,
        }
    }
}
impl Neg for Jet {
    type Output = Jet;
    fn neg(self) -> Jet {
        Jet {
            v: -self.v,
            d: -self.d,
            dd: -self.dd,
        }
    }
}
impl Mul for Jet {
    type Output = Jet;
    fn mul(self, o: Jet) -> Jet {
        Jet {
            v: self.v * o.v,
            d: self.d * o.v + self.v * o.d,
            dd: self.dd * o.v + 2.0 * self.d * o.d + self.v * o.dd,
        }
    }
}
impl Jet {
    fn recip(self) -> Jet {
        let r = 1.0 / self.v;
        // (1/f)' = -f'/f², (1/f)'' = 2 f'²/f³ - f''/f².
        Jet {
            v: r,
            d: -self.d * r * r,
            dd: 2.0 * self.d * self.d * r * r * r - self.dd * r * r,
        }
    }
    fn sqrt(self) -> Jet {
        let s = self.v.sqrt();
        let d = self.d / (2.0 * s);
        Jet {
            v: s,
            d,
            dd: (self.dd - 2.0 * d * d) / (2.0 * s),
        }
    }
    fn sin(self) -> Jet {
        let (s, co) = self.v.sin_cos();
        Jet {
            v: s,
            d: co * self.d,
            dd: co * self.dd - s * self.d * self.d,
        }
    }
    fn cos(self) -> Jet {
        let (s, co) = self.v.sin_cos();
        Jet {
            v: co,
            d: -s * self.d,
            dd: -s * self.dd - co * self.d * self.d,
        }
    }
}

type V3 = [Jet; 3];
type M3 = [[Jet; 3]; 3];

fn vc(x: Vector3<f64>) -> V3 {
    [c(x[0]), c(x[1]), c(x[2])]
}
fn vadd(a: V3, b: V3) -> V3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}
fn vsub(a: V3, b: V3) -> V3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn vscale(a: V3, s: Jet) -> V3 {
    [a[0] * s, a[1] * s, a[2] * s]
}
fn vdot(a: V3, b: V3) -> Jet {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
fn vcross(a: V3, b: V3) -> V3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}
fn mvec(m: M3, x: V3) -> V3 {
    [vdot(m[0], x), vdot(m[1], x), vdot(m[2], x)]
}
fn mmul(a: M3, b: M3) -> M3 {
    let mut out = [[c(0.0); 3]; 3];
    for (i, row) in out.iter_mut().enumerate() {
        for (j, x) in row.iter_mut().enumerate() {
            *x = a[i][0] * b[0][j] + a[i][1] * b[1][j] + a[i][2] * b[2][j];
        }
    }
    out
}
fn part(x: V3, k: usize) -> Vector3<f64> {
    let pick = |j: Jet| match k {
        0 => j.v,
        1 => j.d,
        _ => j.dd,
    };
    Vector3::new(pick(x[0]), pick(x[1]), pick(x[2]))
}

/// A rotation's jet as value, derivative, second derivative matrices.
fn mparts(m: M3) -> [Matrix3<f64>; 3] {
    let get = |k: usize| {
        Matrix3::from_fn(|i, j| match k {
            0 => m[i][j].v,
            1 => m[i][j].d,
            _ => m[i][j].dd,
        })
    };
    [get(0), get(1), get(2)]
}

fn vee(s: &Matrix3<f64>) -> Vector3<f64> {
    Vector3::new(
        s[(2, 1)] - s[(1, 2)],
        s[(0, 2)] - s[(2, 0)],
        s[(1, 0)] - s[(0, 1)],
    ) * 0.5
}

// ---------- the independent model ----------

/// A body's kinematics in {B}: mass centre position/velocity/acceleration, orientation,
/// angular velocity/acceleration.
struct BodyKin {
    r: Vector3<f64>,
    v: Vector3<f64>,
    a: Vector3<f64>,
    rot: Matrix3<f64>,
    omega: Vector3<f64>,
    alpha: Vector3<f64>,
    mass: f64,
    inertia_body: Matrix3<f64>,
}

impl BodyKin {
    fn new(pos: V3, rot: M3, mass: f64, inertia_body: Matrix3<f64>) -> Self {
        let [r0, r1, r2] = mparts(rot);
        let omega = vee(&(r1 * r0.transpose()));
        let alpha = vee(&(r2 * r0.transpose() + r1 * r1.transpose()));
        BodyKin {
            r: part(pos, 0),
            v: part(pos, 1),
            a: part(pos, 2),
            rot: r0,
            omega,
            alpha,
            mass,
            inertia_body,
        }
    }
    fn inertia(&self) -> Matrix3<f64> {
        self.rot * self.inertia_body * self.rot.transpose()
    }
}

/// Geometry of the mechanism at one instant, from this file's own closed-form IK.
struct Mech {
    bodies: Vec<BodyKin>,
    /// Per leg: A, D, e, u, v, platform normal.
    legs: Vec<[Vector3<f64>; 6]>,
    /// P and the platform x axis.
    p: Vector3<f64>,
    x_m: Vector3<f64>,
}

fn mechanism(cfg: &PlatformConfig, q: [Jet; 3]) -> Mech {
    let [h, roll, pitch] = q;
    let (sr, cr, sp, cp) = (roll.sin(), roll.cos(), pitch.sin(), pitch.cos());
    let zero = c(0.0);
    let one = c(1.0);
    let ry = [[cp, zero, sp], [zero, one, zero], [-sp, zero, cp]];
    let rx = [[one, zero, zero], [zero, cr, -sr], [zero, sr, cr]];
    let rot = mmul(ry, rx);
    let p = [zero, zero, h];
    let diag = |d: [f64; 3]| Matrix3::from_diagonal(&Vector3::from(d));
    let i_p = Matrix3::from_fn(|i, j| cfg.platform_inertia_kgm2[i][j]);
    let mut bodies = vec![
        BodyKin::new(
            vadd(p, mvec(rot, vc(Vector3::from(cfg.platform_com_m)))),
            rot,
            cfg.platform_kg,
            i_p,
        ),
        BodyKin::new(
            p,
            [[one, zero, zero], [zero, one, zero], [zero, zero, one]],
            cfg.central_kg,
            Matrix3::zeros(),
        ),
    ];
    let mut legs = Vec::new();
    for i in 0..3 {
        let (al, la) = (
            cfg.base_angles_deg[i].to_radians(),
            cfg.platform_angles_deg[i].to_radians(),
        );
        let u = vc(Vector3::new(al.cos(), al.sin(), 0.0));
        let v = mvec(rot, vc(Vector3::new(la.cos(), la.sin(), 0.0)));
        let a_pt = vscale(u, c(cfg.base_radius_m[i]));
        let b = c(cfg.base_radius_m[i]) * vdot(u, v).recip();
        let d = vadd(p, vscale(v, b));
        let ad = vsub(d, a_pt);
        let l = vdot(ad, ad).sqrt();
        let e = vscale(ad, l.recip());
        let y = vcross(e, u);
        // {K_i}: columns u, e × u, e.
        let k = [[u[0], y[0], e[0]], [u[1], y[1], e[1]], [u[2], y[2], e[2]]];
        let r1 = c(cfg.lower_link_com_m);
        let r2 = c(cfg.upper_link_com_m);
        bodies.push(BodyKin::new(
            vadd(a_pt, vscale(e, r1)),
            k,
            cfg.lower_link_kg,
            diag(cfg.lower_link_inertia_kgm2),
        ));
        bodies.push(BodyKin::new(
            vsub(d, vscale(e, r2)),
            k,
            cfg.upper_link_kg,
            diag(cfg.upper_link_inertia_kgm2),
        ));
        bodies.push(BodyKin::new(
            d,
            rot,
            cfg.slider_kg,
            diag(cfg.slider_inertia_kgm2),
        ));
        let normal = mvec(rot, vc(Vector3::z()));
        legs.push([
            part(a_pt, 0),
            part(d, 0),
            part(e, 0),
            part(u, 0),
            part(v, 0),
            part(normal, 0),
        ]);
    }
    let x_m = mparts(rot)[0].column(0).into_owned();
    Mech {
        bodies,
        legs,
        p: part(p, 0),
        x_m,
    }
}

/// Two vectors orthonormal to each other and to the unit `axis`.
fn perp_basis(axis: &Vector3<f64>) -> (Vector3<f64>, Vector3<f64>) {
    let helper = if axis[0].abs() < 0.9 {
        Vector3::x()
    } else {
        Vector3::y()
    };
    let k1 = axis.cross(&helper).normalize();
    (k1, axis.cross(&k1))
}

/// Newton–Euler for every body with all joint reactions unknown; returns F_1..3.
fn newton_euler(cfg: &PlatformConfig, q: [Jet; 3], wrench: &Wrench) -> [f64; 3] {
    let m = mechanism(cfg, q);
    let n_bodies = m.bodies.len();
    assert_eq!(n_bodies, 11);
    let n = 6 * n_bodies;
    let mut a = DMatrix::<f64>::zeros(n, n);
    let mut rhs = DVector::<f64>::zeros(n);
    let g = Vector3::z() * cfg.gravity_mps2;
    for (b, body) in m.bodies.iter().enumerate() {
        let f = (body.a + g) * body.mass;
        let i_b = body.inertia();
        let tau = i_b * body.alpha + body.omega.cross(&(i_b * body.omega));
        for k in 0..3 {
            rhs[6 * b + k] = f[k];
            rhs[6 * b + 3 + k] = tau[k];
        }
    }
    // External wrench on the platform at its mass centre: moves to the left-hand side.
    for k in 0..3 {
        rhs[k] -= wrench.force_n[k];
        rhs[3 + k] -= wrench.moment_nm[k];
    }
    let mut col = 0;
    let com: Vec<Vector3<f64>> = m.bodies.iter().map(|b| b.r).collect();
    // A force `dir` at `point` on body `body` with sign, in column `col`.
    let force = |a: &mut DMatrix<f64>,
                 body: usize,
                 point: &Vector3<f64>,
                 dir: &Vector3<f64>,
                 sign: f64,
                 col: usize| {
        let mom = (point - com[body]).cross(dir);
        for k in 0..3 {
            a[(6 * body + k, col)] += sign * dir[k];
            a[(6 * body + 3 + k, col)] += sign * mom[k];
        }
    };
    let moment = |a: &mut DMatrix<f64>, body: usize, dir: &Vector3<f64>, sign: f64, col: usize| {
        for k in 0..3 {
            a[(6 * body + 3 + k, col)] += sign * dir[k];
        }
    };
    let axes = [Vector3::x(), Vector3::y(), Vector3::z()];
    // Central prismatic (base -> central slider, body 1): force ⟂ z, any moment.
    for dir in [Vector3::x(), Vector3::y()] {
        force(&mut a, 1, &m.p, &dir, 1.0, col);
        col += 1;
    }
    for dir in &axes {
        moment(&mut a, 1, dir, 1.0, col);
        col += 1;
    }
    // Universal joint at P (central slider 1 -> platform 0): any force, moment along y × x_M.
    for dir in &axes {
        force(&mut a, 0, &m.p, dir, 1.0, col);
        force(&mut a, 1, &m.p, dir, -1.0, col);
        col += 1;
    }
    let n_u = Vector3::y().cross(&m.x_m).normalize();
    moment(&mut a, 0, &n_u, 1.0, col);
    moment(&mut a, 1, &n_u, -1.0, col);
    col += 1;
    let mut actuator_cols = [0; 3];
    for (i, &[a_pt, d, e, u, v, normal]) in m.legs.iter().enumerate() {
        let (lower, upper, slider) = (2 + 3 * i, 3 + 3 * i, 4 + 3 * i);
        // Revolute at A (base -> lower): any force, moment ⟂ u.
        for dir in &axes {
            force(&mut a, lower, &a_pt, dir, 1.0, col);
            col += 1;
        }
        let (k1, k2) = perp_basis(&u);
        for dir in [k1, k2] {
            moment(&mut a, lower, &dir, 1.0, col);
            col += 1;
        }
        // Actuated prismatic (lower -> upper) along e: F e plus constraint force ⟂ e, any moment.
        let (p1, p2) = perp_basis(&e);
        actuator_cols[i] = col;
        for dir in [e, p1, p2] {
            force(&mut a, upper, &d, &dir, 1.0, col);
            force(&mut a, lower, &d, &dir, -1.0, col);
            col += 1;
        }
        for dir in &axes {
            moment(&mut a, upper, dir, 1.0, col);
            moment(&mut a, lower, dir, -1.0, col);
            col += 1;
        }
        // Spherical at D (upper -> slider): any force.
        for dir in &axes {
            force(&mut a, slider, &d, dir, 1.0, col);
            force(&mut a, upper, &d, dir, -1.0, col);
            col += 1;
        }
        // Platform prismatic (slider -> platform) along v: force ⟂ v, any moment.
        for dir in [normal, v.cross(&normal)] {
            force(&mut a, 0, &d, &dir, 1.0, col);
            force(&mut a, slider, &d, &dir, -1.0, col);
            col += 1;
        }
        for dir in &axes {
            moment(&mut a, 0, dir, 1.0, col);
            moment(&mut a, slider, dir, -1.0, col);
            col += 1;
        }
    }
    assert_eq!(col, n, "66 reactions for 66 equations");
    let x = a
        .lu()
        .solve(&rhs)
        .expect("the Newton–Euler system is regular");
    actuator_cols.map(|k| x[k])
}

/// Kinetic plus potential energy, J, and the external wrench's power, W.
fn energy(cfg: &PlatformConfig, q: [Jet; 3], wrench: &Wrench) -> (f64, f64) {
    let m = mechanism(cfg, q);
    let mut e = 0.0;
    for b in &m.bodies {
        e += 0.5 * b.mass * b.v.norm_squared()
            + 0.5 * b.omega.dot(&(b.inertia() * b.omega))
            + b.mass * cfg.gravity_mps2 * b.r[2];
    }
    let p = &m.bodies[0];
    (e, wrench.force_n.dot(&p.v) + wrench.moment_nm.dot(&p.omega))
}

// ---------- trajectories ----------

type Traj = fn(f64, f64) -> [Jet; 3];

fn sine(amp: f64, f_hz: f64, phase: f64, t: f64) -> Jet {
    let w = 2.0 * PI * f_hz;
    let x = w * t + phase;
    Jet {
        v: amp * x.sin(),
        d: amp * w * x.cos(),
        dd: -amp * w * w * x.sin(),
    }
}

fn vertical(h0: f64, t: f64) -> [Jet; 3] {
    [c(h0) + sine(0.1, 0.5, PI / 2.0, t), c(0.0), c(0.0)]
}
fn rotation(h0: f64, t: f64) -> [Jet; 3] {
    [
        c(h0),
        sine(10f64.to_radians(), 0.3, 0.0, t),
        sine(8f64.to_radians(), 0.4, 0.0, t),
    ]
}
fn general(h0: f64, t: f64) -> [Jet; 3] {
    let [h, _, _] = vertical(h0, t);
    let [_, r, p] = rotation(h0, t);
    [h, r, p]
}
fn pitch_heave(h0: f64, t: f64) -> [Jet; 3] {
    [
        c(h0) + sine(0.15, 0.5, 0.0, t),
        c(0.0),
        sine(12f64.to_radians(), 0.25, 0.0, t),
    ]
}
/// Stand-in for a trial's reconstructed motion: an irregular multi-component sea
/// (the motion layer that reconstructs real trials is not in this branch).
fn seakeeping(h0: f64, t: f64) -> [Jet; 3] {
    let h = c(h0) + sine(0.12, 0.31, 0.4, t) + sine(0.06, 0.52, 2.1, t) + sine(0.025, 1.1, 4.0, t);
    let r = sine(0.11, 0.22, 1.0, t) + sine(0.05, 0.47, 0.2, t) + sine(0.01, 1.3, 3.3, t);
    let p = sine(0.07, 0.35, 5.0, t) + sine(0.04, 0.61, 1.7, t) + sine(0.012, 1.7, 0.6, t);
    [h, r, p]
}

const TRAJECTORIES: [(&str, Traj); 5] = [
    ("vertical", vertical),
    ("rotation", rotation),
    ("general", general),
    ("pitch_heave", pitch_heave),
    ("seakeeping", seakeeping),
];

fn state_of(q: [Jet; 3]) -> State {
    State {
        pose: Pose {
            h_m: q[0].v,
            roll_rad: q[1].v,
            pitch_rad: q[2].v,
        },
        q_dot: Vector3::new(q[0].d, q[1].d, q[2].d),
        q_ddot: Vector3::new(q[0].dd, q[1].dd, q[2].dd),
    }
}

/// The kinematics tests' unsymmetric geometry with unsymmetric masses and no limits.
fn unsymmetric() -> PlatformConfig {
    PlatformConfig {
        gravity_mps2: 9.80665,
        platform_kg: 950.0,
        lower_link_kg: 15.0,
        lower_link_com_m: 0.18,
        lower_link_inertia_kgm2: [0.14, 0.13, 0.03],
        upper_link_kg: 9.5,
        upper_link_com_m: 0.12,
        upper_link_inertia_kgm2: [0.07, 0.065, 0.006],
        slider_kg: 2.5,
        // Large enough that a slip in the sliders' rotation shows well above the tolerance.
        slider_inertia_kgm2: [0.3, 0.2, 0.4],
        central_kg: 31.0,
        limits: None,
        reach: None,
        ..crate::platform_kinematics::unsymmetric()
    }
}

/// The acceptance criterion is 1e-6; the tests assert 1e-9 (forces) and 1e-8 (energy,
/// limited by the 5-point derivative) so that small terms (slider and link inertia) count.
///
/// Runs both checks over 4 s of each trajectory; returns the worst relative errors
/// (force vs Newton–Euler, power vs d/dt energy), each relative to the trajectory's
/// largest |F| resp. largest |power|.
fn check(cfg: &PlatformConfig, traj: Traj, wrench: &Wrench) -> (f64, f64) {
    let platform = Platform::from_config(cfg.clone()).unwrap();
    let h0 = cfg.home_height_m;
    let (mut f_err, mut f_scale, mut p_err, mut p_scale) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    let dt = 1e-3;
    for k in 0..=80 {
        let t = 0.05 * k as f64;
        let q = traj(h0, t);
        let dyn_lib = platform
            .inverse_dynamics(&state_of(q), Some(wrench))
            .unwrap();
        let f_ne = newton_euler(cfg, q, wrench);
        for (leg, f) in dyn_lib.legs.iter().zip(f_ne) {
            f_err = f_err.max((leg.force_n - f).abs());
            f_scale = f_scale.max(f.abs());
        }
        // 5-point derivative of T + V: error ~ dt⁴ E⁽⁵⁾/30, far below 1e-9 W here.
        let e = |s: f64| energy(cfg, traj(h0, t + s * dt), wrench).0;
        let de_dt = (e(-2.0) - 8.0 * e(-1.0) + 8.0 * e(1.0) - e(2.0)) / (12.0 * dt);
        let p_ext = energy(cfg, q, wrench).1;
        let power: f64 = dyn_lib.legs.iter().map(|l| l.power_w).sum();
        p_err = p_err.max((power + p_ext - de_dt).abs());
        p_scale = p_scale.max(power.abs()).max(de_dt.abs());
    }
    (f_err / f_scale, p_err / p_scale)
}

#[test]
fn validation_trajectories_default_platform() {
    let cfg = PlatformConfig::default();
    for (name, traj) in TRAJECTORIES {
        let (f_rel, p_rel) = check(&cfg, traj, &Wrench::default());
        println!("default {name}: force rel err {f_rel:.2e}, energy rel err {p_rel:.2e}");
        assert!(
            f_rel < 1e-9,
            "{name}: Newton–Euler disagrees by {f_rel:.3e}"
        );
        assert!(p_rel < 1e-8, "{name}: energy balance off by {p_rel:.3e}");
    }
}

#[test]
fn validation_trajectories_unsymmetric_platform_with_wrench() {
    let cfg = unsymmetric();
    let wrench = Wrench {
        force_n: Vector3::new(120.0, -80.0, 300.0),
        moment_nm: Vector3::new(-40.0, 25.0, 60.0),
    };
    for (name, traj) in TRAJECTORIES {
        for w in [Wrench::default(), wrench] {
            let (f_rel, p_rel) = check(&cfg, traj, &w);
            println!("unsymmetric {name}: force rel err {f_rel:.2e}, energy rel err {p_rel:.2e}");
            assert!(
                f_rel < 1e-9,
                "{name}: Newton–Euler disagrees by {f_rel:.3e}"
            );
            assert!(p_rel < 1e-8, "{name}: energy balance off by {p_rel:.3e}");
        }
    }
}

#[test]
fn static_home_pose_carries_the_weight_equally() {
    let p = Platform::default_paper();
    let d = p
        .inverse_dynamics(&State::at_rest(p.home_pose()), None)
        .unwrap();
    // Spec: 9.81 (1176 + 29 + 3 (8 + 3)) / 3 = 4048.26 N.
    for leg in d.legs {
        assert!((leg.force_n - 4048.26).abs() < 0.005, "{}", leg.force_n);
        assert!(leg.power_w == 0.0);
    }
}

#[test]
fn vertical_motion_gives_three_equal_forces_following_the_cosine() {
    let p = Platform::default_paper();
    let total_kg = 1176.0 + 29.0 + 3.0 * (8.0 + 3.0);
    for k in 0..40 {
        let t = 0.05 * k as f64;
        let q = vertical(0.9, t);
        let d = p.inverse_dynamics(&state_of(q), None).unwrap();
        let f = d.legs.map(|l| l.force_n);
        assert!(
            (f[0] - f[1]).abs() < 1e-9 && (f[0] - f[2]).abs() < 1e-9,
            "{f:?}"
        );
        // Legs stay vertical: only the bodies above the revolutes accelerate, with ḧ.
        let expected = total_kg * (9.81 + q[0].dd) / 3.0;
        assert!(
            (f[0] - expected).abs() < 1e-9 * expected,
            "{} vs {expected}",
            f[0]
        );
    }
}
