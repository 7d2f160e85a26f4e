//! Platform files: the spec's parameter table (TOML, exactly its keys) and the optional
//! `[limits]` table, validated once into a [`Platform`]. The mechanics live in the
//! sibling modules; this one only reads and checks numbers.

use std::path::{Path, PathBuf};

use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};

use super::reach::{Reach, ReachLimit};
use super::{PlatformError, Result};

/// The gravity of the default platform, m/s²: the platform's design value, the 9.81 of
/// `shared/spec/platform.md`'s table (and of `trials/hsb-platform.toml`), with which its
/// leg forces are specified. It is not standard gravity
/// ([`crate::ingest::units::STANDARD_GRAVITY_MPS2`], 9.80665, the unit `g` of the logs):
/// a platform file states the gravity its forces are computed with.
pub const DESIGN_GRAVITY_MPS2: f64 = 9.81;

/// The platform file: the keys of `shared/spec/platform.md`'s default table, all
/// required, plus an optional `[limits]` table. Unknown keys are errors.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlatformConfig {
    /// Distance `a_i` of each revolute joint from the base centre, m.
    pub base_radius_m: [f64; 3],
    /// Direction `α_i` of each revolute axis `u_i` in the base plane, deg from x_B.
    pub base_angles_deg: [f64; 3],
    /// Direction `λ_i` of each platform slider `v_i` in the platform plane, deg from x_M.
    pub platform_angles_deg: [f64; 3],
    /// Home height `h0` of the universal joint P above the base centre, m.
    pub home_height_m: f64,
    /// Gravitational acceleration, m/s² (gravity is `-g z_B`).
    pub gravity_mps2: f64,
    /// Mass of the moving platform (cabin), kg.
    pub platform_kg: f64,
    /// Platform mass centre `c_p` from P, in {M}, m.
    pub platform_com_m: [f64; 3],
    /// Platform inertia about its mass centre, in {M}, kg m² (rows).
    pub platform_inertia_kgm2: [[f64; 3]; 3],
    /// Mass of each lower link (cylinder), kg.
    pub lower_link_kg: f64,
    /// Distance `r1` of the lower link's mass centre from A_i along e_i, m.
    pub lower_link_com_m: f64,
    /// Principal inertia of the lower link in {K_i} (x = u_i, y, z = e_i), kg m².
    pub lower_link_inertia_kgm2: [f64; 3],
    /// Mass of each upper link (rod), kg.
    pub upper_link_kg: f64,
    /// Distance `r2` of the upper link's mass centre from D_i back along e_i, m.
    pub upper_link_com_m: f64,
    /// Principal inertia of the upper link in {K_i}, kg m².
    pub upper_link_inertia_kgm2: [f64; 3],
    /// Mass of each upper slider (platform prismatic link), kg; its mass centre is D_i.
    pub slider_kg: f64,
    /// Principal inertia of each upper slider in {M}, kg m².
    pub slider_inertia_kgm2: [f64; 3],
    /// Mass of the central slider (passive limb), kg; it only translates.
    pub central_kg: f64,
    /// What a real build limits; absent: nothing is limited.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub limits: Option<Limits>,
    /// Thresholds of the mechanism's reach (`[reach]`, every key optional; absent: the
    /// defaults of [`super::reach`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reach: Option<Reach>,
}

/// The optional `[limits]` table: every key optional, an absent key limits nothing.
/// "Stroke" is the actuator length `l_i = |A_i D_i|`, not its change from home.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Limits {
    /// Shortest actuator length, m.
    pub stroke_min_m: Option<f64>,
    /// Longest actuator length, m.
    pub stroke_max_m: Option<f64>,
    /// Largest actuator speed `|l̇_i|`, m/s.
    pub velocity_max_mps: Option<f64>,
    /// Most negative (pulling) actuator force, N.
    pub force_min_n: Option<f64>,
    /// Largest (pushing) actuator force, N.
    pub force_max_n: Option<f64>,
    /// Smallest revolute angle `θ_i`, deg.
    pub theta_min_deg: Option<f64>,
    /// Largest revolute angle `θ_i`, deg.
    pub theta_max_deg: Option<f64>,
    /// Smallest platform slider position `b_i`, m.
    pub slider_min_m: Option<f64>,
    /// Largest platform slider position `b_i`, m.
    pub slider_max_m: Option<f64>,
    /// Length of the cylinder, m: with `upper_link_length_m` it bounds the actuator to
    /// `max(L1, L2) <= l_i <= L1 + L2` (rod fully in, rod at its end).
    pub lower_link_length_m: Option<f64>,
    /// Length of the rod, m (see `lower_link_length_m`).
    pub upper_link_length_m: Option<f64>,
}

impl Default for PlatformConfig {
    /// The paper's platform (section 9.1) with the spec's assumptions, no limits.
    fn default() -> Self {
        PlatformConfig {
            base_radius_m: [0.3; 3],
            base_angles_deg: [0.0, 120.0, 240.0],
            platform_angles_deg: [0.0, 120.0, 240.0],
            home_height_m: 0.9,
            gravity_mps2: DESIGN_GRAVITY_MPS2,
            platform_kg: 1176.0,
            platform_com_m: [0.0; 3],
            platform_inertia_kgm2: [[441.0, 0.0, 0.0], [0.0, 612.5, 0.0], [0.0, 0.0, 612.5]],
            lower_link_kg: 17.0,
            lower_link_com_m: 0.15,
            lower_link_inertia_kgm2: [0.1275, 0.1275, 0.02125],
            upper_link_kg: 8.0,
            upper_link_com_m: 0.15,
            upper_link_inertia_kgm2: [0.06, 0.06, 0.004],
            slider_kg: 3.0,
            slider_inertia_kgm2: [0.002; 3],
            central_kg: 29.0,
            limits: None,
            reach: None,
        }
    }
}

/// Effective bounds, all in SI (radians for θ); infinite where not limited.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Bounds {
    pub stroke_m: (f64, f64),
    pub velocity_max_mps: f64,
    pub force_n: (f64, f64),
    pub theta_rad: (f64, f64),
    pub slider_m: (f64, f64),
}

/// A validated platform: geometry and mass properties in SI, ready for the mechanics.
#[derive(Debug, Clone, PartialEq)]
pub struct Platform {
    pub(crate) config: PlatformConfig,
    /// Revolute radii a_i, m.
    pub(crate) a_m: [f64; 3],
    /// Revolute axes u_i in {B}.
    pub(crate) u: [Vector3<f64>; 3],
    /// Slider directions in {M}: `[cos λ_i, sin λ_i, 0]`.
    pub(crate) v_m: [Vector3<f64>; 3],
    pub(crate) h0_m: f64,
    pub(crate) g_mps2: f64,
    pub(crate) platform_kg: f64,
    pub(crate) c_p_m: Vector3<f64>,
    /// Rotational inertia that turns with the platform, in {M}: the cabin about its mass
    /// centre plus the three upper sliders (which rotate with R).
    pub(crate) i_rot_m: Matrix3<f64>,
    pub(crate) lower_kg: f64,
    pub(crate) r1_m: f64,
    pub(crate) upper_kg: f64,
    pub(crate) r2_m: f64,
    /// `I_xx` (about u_i) of lower plus upper link: the only link inertia that works,
    /// since links turn about u_i, a principal axis of {K_i}.
    pub(crate) i_links_axis_kgm2: f64,
    pub(crate) slider_kg: f64,
    pub(crate) central_kg: f64,
    pub(crate) bounds: Bounds,
    /// Reachability thresholds (the `[reach]` table with its defaults).
    pub(crate) reach: Reach,
}

/// Relative tolerance on the platform inertia's asymmetry: TOML decimals round-trip
/// exactly, so anything larger than rounding is a typo.
const SYMMETRY_REL_TOL: f64 = 1e-9;

impl Platform {
    /// The paper's platform with the spec's defaults and no limits.
    pub fn default_paper() -> Self {
        // The defaults are valid by construction (tested).
        Self::from_config(PlatformConfig::default()).expect("the default platform is valid")
    }

    /// Validates a configuration.
    ///
    /// # Errors
    /// [`PlatformError::InvalidParameter`] naming the key, value and what is valid:
    /// non-positive radius or home height, negative mass or gravity, a non-symmetric or
    /// non-positive-definite platform inertia, a negative or non-physical principal
    /// inertia, inconsistent limits, or a home pose that is singular.
    pub fn from_config(config: PlatformConfig) -> Result<Self> {
        Self::validate(config, Path::new("<config>"))
    }

    /// Parses and validates a platform file's text; `path` only names it in errors.
    ///
    /// # Errors
    /// [`PlatformError::ConfigParse`] for a missing, unknown or mistyped key;
    /// otherwise as [`Platform::from_config`].
    pub fn from_toml_str(text: &str, path: &Path) -> Result<Self> {
        let config: PlatformConfig =
            toml::from_str(text).map_err(|err| PlatformError::ConfigParse {
                path: path.to_path_buf(),
                message: crate::toml_error::one_line(&err, Some(text)),
            })?;
        Self::validate(config, path)
    }

    /// Reads, parses and validates a platform file.
    ///
    /// # Errors
    /// [`PlatformError::Io`], then as [`Platform::from_toml_str`].
    pub fn from_file(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|source| PlatformError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Self::from_toml_str(&text, path)
    }

    /// The configuration this platform was built from.
    pub fn config(&self) -> &PlatformConfig {
        &self.config
    }

    /// Home height `h0` of P, m.
    pub fn home_height_m(&self) -> f64 {
        self.h0_m
    }

    /// Whether the platform file has a `[limits]` table.
    pub fn has_limits(&self) -> bool {
        self.config.limits.is_some()
    }

    /// Validates `config` in stages (geometry, masses, inertias, limits and reach, then
    /// the home pose of the assembled platform); `path` names the file in errors.
    fn validate(config: PlatformConfig, path: &Path) -> Result<Self> {
        let bad = |b: BadKey| PlatformError::InvalidParameter {
            path: PathBuf::from(path),
            key: b.key,
            value: b.value,
            hint: b.hint,
        };
        check_geometry(&config)
            .and_then(|()| check_masses(&config))
            .and_then(|()| check_inertias(&config))
            .map_err(bad)?;
        let bounds = bounds_of(config.limits.as_ref(), path)?;
        let reach = config.reach.unwrap_or_default();
        if let Some((key, value, hint)) = reach.invalid_key() {
            return Err(bad(BadKey::new(key, value.to_string(), hint)));
        }
        let platform = Self::assemble(config, bounds, reach);
        match platform.inverse_kinematics(&platform.home_pose()) {
            Ok(_) => Ok(platform),
            Err(err) => Err(bad(unreachable_home(&platform, &err))),
        }
    }

    /// The platform of a checked configuration.
    fn assemble(config: PlatformConfig, bounds: Bounds, reach: Reach) -> Platform {
        let c = &config;
        let i_p = Matrix3::from_fn(|r, k| c.platform_inertia_kgm2[r][k]);
        let dir = |deg: f64| Vector3::new(deg.to_radians().cos(), deg.to_radians().sin(), 0.0);
        let slider_i = Matrix3::from_diagonal(&Vector3::from(c.slider_inertia_kgm2));
        Platform {
            a_m: c.base_radius_m,
            u: c.base_angles_deg.map(dir),
            v_m: c.platform_angles_deg.map(dir),
            h0_m: c.home_height_m,
            g_mps2: c.gravity_mps2,
            platform_kg: c.platform_kg,
            c_p_m: Vector3::from(c.platform_com_m),
            i_rot_m: i_p + 3.0 * slider_i,
            lower_kg: c.lower_link_kg,
            r1_m: c.lower_link_com_m,
            upper_kg: c.upper_link_kg,
            r2_m: c.upper_link_com_m,
            i_links_axis_kgm2: c.lower_link_inertia_kgm2[0] + c.upper_link_inertia_kgm2[0],
            slider_kg: c.slider_kg,
            central_kg: c.central_kg,
            bounds,
            reach,
            config,
        }
    }
}

/// A key of the platform file with an invalid value, and what would be valid.
struct BadKey {
    key: String,
    value: String,
    hint: String,
}

impl BadKey {
    fn new(key: impl Into<String>, value: String, hint: impl Into<String>) -> Self {
        BadKey {
            key: key.into(),
            value,
            hint: hint.into(),
        }
    }
}

/// The key to blame for an unreachable home pose: the one the failed condition depends on.
fn unreachable_home(platform: &Platform, err: &PlatformError) -> BadKey {
    let c = &platform.config;
    let (key, value) = match err {
        PlatformError::Unreachable { violation, .. } => match violation.limit {
            ReachLimit::SliderAngle => (
                "platform_angles_deg",
                format!("{:?}", c.platform_angles_deg),
            ),
            ReachLimit::BelowBase | ReachLimit::LegLength => {
                ("home_height_m", c.home_height_m.to_string())
            }
            ReachLimit::Conditioning => ("base_angles_deg", format!("{:?}", c.base_angles_deg)),
        },
        _ => ("home_height_m", c.home_height_m.to_string()),
    };
    BadKey::new(
        key,
        value,
        format!("the home pose is not reachable ({err})"),
    )
}

/// Radii, angles and home height: finite, positive where a length, and a mechanism that
/// is not degenerate.
fn check_geometry(c: &PlatformConfig) -> std::result::Result<(), BadKey> {
    for (i, &a) in c.base_radius_m.iter().enumerate() {
        if !(a.is_finite() && a > 0.0) {
            return Err(BadKey::new(
                format!("base_radius_m[{i}]"),
                a.to_string(),
                "a revolute radius must be a positive length in m",
            ));
        }
    }
    for (key, angles) in [
        ("base_angles_deg", &c.base_angles_deg),
        ("platform_angles_deg", &c.platform_angles_deg),
    ] {
        if let Some((i, x)) = angles.iter().enumerate().find(|(_, x)| !x.is_finite()) {
            return Err(BadKey::new(
                format!("{key}[{i}]"),
                x.to_string(),
                "must be finite",
            ));
        }
    }
    if !(c.home_height_m.is_finite() && c.home_height_m > 0.0) {
        return Err(BadKey::new(
            "home_height_m",
            c.home_height_m.to_string(),
            "the home height of P must be positive, m",
        ));
    }
    match implausible_geometry(c) {
        Some((key, value, hint)) => Err(BadKey::new(key, value, hint)),
        None => Ok(()),
    }
}

/// Gravity, masses (at most [`MAX_MASS_KG`]) and mass centres: finite, not negative.
fn check_masses(c: &PlatformConfig) -> std::result::Result<(), BadKey> {
    if !(c.gravity_mps2.is_finite() && c.gravity_mps2 >= 0.0) {
        return Err(BadKey::new(
            "gravity_mps2",
            c.gravity_mps2.to_string(),
            "gravity must be finite and >= 0 (9.81 on Earth)",
        ));
    }
    for (key, m) in [
        ("platform_kg", c.platform_kg),
        ("lower_link_kg", c.lower_link_kg),
        ("upper_link_kg", c.upper_link_kg),
        ("slider_kg", c.slider_kg),
        ("central_kg", c.central_kg),
    ] {
        if !(m.is_finite() && m >= 0.0) {
            return Err(BadKey::new(
                key,
                m.to_string(),
                "a mass must be finite and >= 0 kg",
            ));
        }
        if m > MAX_MASS_KG {
            return Err(BadKey::new(
                key,
                m.to_string(),
                format!(
                    "a mass above {MAX_MASS_KG} kg (1000 t) is not a simulator's part: its forces would be meaningless"
                ),
            ));
        }
    }
    for (key, r) in [
        ("lower_link_com_m", c.lower_link_com_m),
        ("upper_link_com_m", c.upper_link_com_m),
    ] {
        if !r.is_finite() {
            return Err(BadKey::new(key, r.to_string(), "must be finite, m"));
        }
    }
    if let Some((i, x)) = c
        .platform_com_m
        .iter()
        .enumerate()
        .find(|(_, x)| !x.is_finite())
    {
        return Err(BadKey::new(
            format!("platform_com_m[{i}]"),
            x.to_string(),
            "must be finite, m",
        ));
    }
    Ok(())
}

/// The platform's full inertia and the links' and sliders' principal ones.
fn check_inertias(c: &PlatformConfig) -> std::result::Result<(), BadKey> {
    let i_p = Matrix3::from_fn(|r, k| c.platform_inertia_kgm2[r][k]);
    check_full_inertia(&i_p).map_err(|hint| {
        BadKey::new(
            "platform_inertia_kgm2",
            format!("{:?}", c.platform_inertia_kgm2),
            hint,
        )
    })?;
    for (key, d) in [
        ("lower_link_inertia_kgm2", c.lower_link_inertia_kgm2),
        ("upper_link_inertia_kgm2", c.upper_link_inertia_kgm2),
        ("slider_inertia_kgm2", c.slider_inertia_kgm2),
    ] {
        check_principal_inertia(&d).map_err(|hint| BadKey::new(key, format!("{d:?}"), hint))?;
    }
    Ok(())
}

/// The heaviest part a platform file may give, kg (1000 t): 10³⁰⁰ kg gave forces of
/// 10³⁰¹ N that looked like any other number.
pub const MAX_MASS_KG: f64 = 1e6;

/// The largest moment of inertia a platform file may give, kg m² (a 1000-t body 10 m
/// across).
pub const MAX_INERTIA_KGM2: f64 = 1e8;

/// The smallest mean base radius, as a fraction of the home height: a 1e-9 m radius under
/// a 0.9 m home height leaves the legs no moment arm (forces of 1e11 N). The paper's
/// platform has 0.3 / 0.9 = 0.33.
pub const MIN_RADIUS_TO_HEIGHT: f64 = 0.05;

/// The smallest area of the triangle of the three joints' directions, as a fraction of the
/// equilateral one's: three joints at one angle (`[0, 0, 0]`) or two coincident make a
/// mechanism that cannot hold roll or pitch.
pub const MIN_SPREAD: f64 = 0.1;

/// The first key whose value makes the mechanism degenerate, with its value and why:
/// a base radius too small for the home height, or joint angles not spread around P.
fn implausible_geometry(c: &PlatformConfig) -> Option<(&'static str, String, String)> {
    let mean_a = c.base_radius_m.iter().sum::<f64>() / 3.0;
    if mean_a < MIN_RADIUS_TO_HEIGHT * c.home_height_m {
        return Some((
            "base_radius_m",
            format!("{:?}", c.base_radius_m),
            format!(
                "the mean base radius {mean_a} m is below {MIN_RADIUS_TO_HEIGHT} x home_height_m = {} m: the legs would have no moment arm about P",
                MIN_RADIUS_TO_HEIGHT * c.home_height_m
            ),
        ));
    }
    for (key, angles) in [
        ("base_angles_deg", &c.base_angles_deg),
        ("platform_angles_deg", &c.platform_angles_deg),
    ] {
        let spread = spread(angles);
        if spread < MIN_SPREAD {
            return Some((
                key,
                format!("{angles:?}"),
                format!(
                    "the three joints' directions span {:.1} % of an equilateral triangle, below {} %: they must stand apart around P (the paper's [0, 120, 240])",
                    100.0 * spread,
                    100.0 * MIN_SPREAD
                ),
            ));
        }
    }
    None
}

/// Area of the triangle of three unit directions over the equilateral one's (0..1).
fn spread(angles_deg: &[f64; 3]) -> f64 {
    let p = angles_deg.map(|a| (a.to_radians().cos(), a.to_radians().sin()));
    let cross = (p[1].0 - p[0].0) * (p[2].1 - p[0].1) - (p[2].0 - p[0].0) * (p[1].1 - p[0].1);
    let equilateral = 3.0 * 3f64.sqrt() / 4.0;
    (0.5 * cross.abs()) / equilateral
}

/// A full inertia matrix must be symmetric and positive definite.
fn check_full_inertia(i: &Matrix3<f64>) -> std::result::Result<(), String> {
    if i.iter().any(|x| !x.is_finite()) {
        return Err("all entries must be finite, kg m²".into());
    }
    if i.abs().max() > MAX_INERTIA_KGM2 {
        return Err(format!(
            "a moment above {MAX_INERTIA_KGM2} kg m² is not a simulator's part"
        ));
    }
    let asym = (i - i.transpose()).abs().max();
    if asym > SYMMETRY_REL_TOL * i.abs().max().max(f64::MIN_POSITIVE) {
        return Err(format!(
            "an inertia matrix must be symmetric (largest |I_jk - I_kj| = {asym:.3e} kg m²)"
        ));
    }
    if i.cholesky().is_none() {
        return Err(
            "an inertia matrix must be positive definite (all principal moments > 0)".into(),
        );
    }
    Ok(())
}

/// Principal moments must be >= 0 and obey the triangle inequality `I_a <= I_b + I_c`.
fn check_principal_inertia(d: &[f64; 3]) -> std::result::Result<(), String> {
    if d.iter().any(|x| !(x.is_finite() && *x >= 0.0)) {
        return Err("principal moments must be finite and >= 0, kg m²".into());
    }
    if d.iter().any(|x| *x > MAX_INERTIA_KGM2) {
        return Err(format!(
            "a moment above {MAX_INERTIA_KGM2} kg m² is not a simulator's part"
        ));
    }
    let tol = 1e-12 * (d[0] + d[1] + d[2]);
    for k in 0..3 {
        if d[k] > d[(k + 1) % 3] + d[(k + 2) % 3] + tol {
            return Err(format!(
                "principal moment {k} exceeds the sum of the other two: no rigid body has this inertia"
            ));
        }
    }
    Ok(())
}

/// Turns the optional `[limits]` table into bounds, checking each range.
fn bounds_of(limits: Option<&Limits>, path: &Path) -> Result<Bounds> {
    let inf = f64::INFINITY;
    let none = Bounds {
        stroke_m: (-inf, inf),
        velocity_max_mps: inf,
        force_n: (-inf, inf),
        theta_rad: (-inf, inf),
        slider_m: (-inf, inf),
    };
    let Some(l) = limits else { return Ok(none) };
    checked_bounds(l).map_err(|b| PlatformError::InvalidParameter {
        path: PathBuf::from(path),
        key: format!("limits.{}", b.key),
        value: b.value,
        hint: b.hint,
    })
}

/// The bounds of a `[limits]` table, each checked (keys without the `limits.` prefix).
fn checked_bounds(l: &Limits) -> std::result::Result<Bounds, BadKey> {
    let stroke = limit_pair(
        ("stroke_min_m", l.stroke_min_m),
        ("stroke_max_m", l.stroke_max_m),
    )?;
    let force_n = limit_pair(
        ("force_min_n", l.force_min_n),
        ("force_max_n", l.force_max_n),
    )?;
    let theta = limit_pair(
        ("theta_min_deg", l.theta_min_deg),
        ("theta_max_deg", l.theta_max_deg),
    )?;
    let slider_m = limit_pair(
        ("slider_min_m", l.slider_min_m),
        ("slider_max_m", l.slider_max_m),
    )?;
    let velocity_max_mps = match l.velocity_max_mps {
        Some(v) if !(v.is_finite() && v > 0.0) => {
            return Err(BadKey::new(
                "velocity_max_mps",
                v.to_string(),
                "must be a positive speed, m/s",
            ));
        }
        Some(v) => v,
        None => f64::INFINITY,
    };
    Ok(Bounds {
        stroke_m: link_stroke(l, stroke)?,
        velocity_max_mps,
        force_n,
        theta_rad: (theta.0.to_radians(), theta.1.to_radians()),
        slider_m,
    })
}

/// An optional lower and upper limit: finite when given, the lower below the upper;
/// infinite where not given.
fn limit_pair(
    (lo_key, lo): (&str, Option<f64>),
    (hi_key, hi): (&str, Option<f64>),
) -> std::result::Result<(f64, f64), BadKey> {
    for (key, x) in [(lo_key, lo), (hi_key, hi)] {
        if let Some(x) = x
            && !x.is_finite()
        {
            return Err(BadKey::new(key, x.to_string(), "must be finite"));
        }
    }
    let (lo, hi) = (lo.unwrap_or(f64::NEG_INFINITY), hi.unwrap_or(f64::INFINITY));
    if lo >= hi {
        return Err(BadKey::new(
            lo_key,
            lo.to_string(),
            format!("must be below {hi_key} = {hi}"),
        ));
    }
    Ok((lo, hi))
}

/// The stroke range narrowed by the link lengths, when both are given: the rod fully
/// retracted gives `l >= max(L1, L2)`, the rod at its end `l <= L1 + L2`.
fn link_stroke(l: &Limits, stroke: (f64, f64)) -> std::result::Result<(f64, f64), BadKey> {
    match (l.lower_link_length_m, l.upper_link_length_m) {
        (Some(l1), Some(l2)) => {
            for (key, x) in [("lower_link_length_m", l1), ("upper_link_length_m", l2)] {
                if !(x.is_finite() && x > 0.0) {
                    return Err(BadKey::new(
                        key,
                        x.to_string(),
                        "a link length must be positive, m",
                    ));
                }
            }
            let stroke = (stroke.0.max(l1.max(l2)), stroke.1.min(l1 + l2));
            if stroke.0 >= stroke.1 {
                return Err(BadKey::new(
                    "lower_link_length_m",
                    l1.to_string(),
                    format!(
                        "with upper_link_length_m = {l2} the links allow lengths [{}, {}] m, which leaves no stroke inside stroke_min_m/stroke_max_m",
                        l1.max(l2),
                        l1 + l2
                    ),
                ));
            }
            Ok(stroke)
        }
        (None, None) => Ok(stroke),
        (Some(x), None) | (None, Some(x)) => Err(BadKey::new(
            "lower_link_length_m",
            x.to_string(),
            "give both lower_link_length_m and upper_link_length_m, or neither",
        )),
    }
}
