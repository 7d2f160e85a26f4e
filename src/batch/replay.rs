//! The replay of a run, `replay.mcap`, for Foxglove or PlotJuggler: the logs as read, the
//! reconstructed motion, the platform moving in 3D with its actuators, and the washout
//! cues, on the topics of `trials/SUMMARY.md`, written from the run's series table and
//! its ingested frame (so that `seakeep export` writes the same file from
//! `series.parquet` as the batch does from memory).
//!
//! Rates: the results (motion, platform pose and legs, cues) are written at
//! [`SERIES_HZ`]: the boat's motion lives at wave-encounter frequencies of 0.1-2 Hz (a
//! dozen samples a period and more at 25 Hz), and the full-rate values are in
//! `series.parquet`; each message costs its timestamp and record header besides its
//! numbers, so halving the rate from 50 Hz took 1.8 MB off a 5-minute run's 6.2 MB
//! replay. The IMU topic keeps the log's full rate, where a spike or a clipped sample
//! lives; GNSS comes at 5-10 Hz and is written at [`SCENE_HZ`], as is the 3D scene,
//! which only has to look right to the eye. Angles and angular rates of the
//! results are in degrees (a replay is a report; conventions, units); the logs keep the
//! canonical frame's SI units, so that their values keep the digits the sensor wrote.

use std::path::Path;

use nalgebra::{Rotation3, UnitQuaternion};
use polars::prelude::DataFrame;

use super::series::RunSeries;
use crate::error::{Error, Result};
use crate::ingest::units::Unit;
use crate::platform::Platform;
use crate::report::replay::{Cube, Entity, LineKind, Lines, ReplayWriter, Rgba, nanoseconds};

/// The replay's file name in a run directory.
pub const REPLAY_FILE: &str = "replay.mcap";
/// The replay's schema name, in its `seakeep` metadata record.
pub const REPLAY_SCHEMA: &str = "seakeep.replay/1";
/// Rate of the motion, platform-leg and cue topics, Hz.
pub const SERIES_HZ: f64 = 25.0;
/// Rate of the GNSS topic and of the 3D scene, Hz.
pub const SCENE_HZ: f64 = 10.0;

/// The topics of a replay, with their message schemas (`trials/SUMMARY.md`).
pub const TOPICS: [(&str, &str); 7] = [
    ("/imu", "seakeep.Imu"),
    ("/gnss", "seakeep.Gnss"),
    ("/motion", "seakeep.Motion"),
    ("/platform/pose", "foxglove.FrameTransform"),
    ("/platform/legs", "seakeep.PlatformLegs"),
    ("/platform/scene", "foxglove.SceneUpdate"),
    ("/washout/cues", "seakeep.WashoutCues"),
];

/// What a replay is written from.
#[derive(Debug, Clone, Copy)]
pub struct ReplayInput<'a> {
    /// The run's id.
    pub run_id: &'a str,
    /// The run's series table.
    pub series: &'a RunSeries,
    /// The ingested frame (`t` and the canonical channels), when at hand.
    pub raw: Option<&'a DataFrame>,
    /// The platform, for the 3D scene (`None`: no pose, legs or scene topics).
    pub platform: Option<&'a Platform>,
}

/// Messages written per topic, in [`TOPICS`] order.
pub type MessageCounts = [usize; 7];

const IMU: [(&str, &str, f64); 6] = [
    ("accel_x", "accel_x_mps2", 1.0),
    ("accel_y", "accel_y_mps2", 1.0),
    ("accel_z", "accel_z_mps2", 1.0),
    ("gyro_x", "gyro_x_radps", 1.0),
    ("gyro_y", "gyro_y_radps", 1.0),
    ("gyro_z", "gyro_z_radps", 1.0),
];
const GNSS: [(&str, &str, f64); 9] = [
    ("lat", "lat_deg", 1.0),
    ("lon", "lon_deg", 1.0),
    ("alt", "alt_m", 1.0),
    ("vel_e", "vel_e_mps", 1.0),
    ("vel_n", "vel_n_mps", 1.0),
    ("vel_u", "vel_u_mps", 1.0),
    ("sog", "sog_mps", 1.0),
    ("cog", "cog_deg", DEG),
    ("gps_fix", "gps_fix", 1.0),
];
const MOTION: [(&str, &str, f64); 8] = [
    ("heave_m", "heave_m", 1.0),
    ("heave_velocity_mps", "heave_velocity_mps", 1.0),
    ("heave_accel_mps2", "heave_accel_mps2", 1.0),
    ("roll_rad", "roll_deg", DEG),
    ("roll_rate_radps", "roll_rate_degps", DEG),
    ("pitch_rad", "pitch_deg", DEG),
    ("pitch_rate_radps", "pitch_rate_degps", DEG),
    ("a_up_mps2", "a_up_mps2", 1.0),
];
const LEGS: [(&str, &str, f64); 10] = [
    ("length1_m", "length1_m", 1.0),
    ("length2_m", "length2_m", 1.0),
    ("length3_m", "length3_m", 1.0),
    ("velocity1_mps", "velocity1_mps", 1.0),
    ("velocity2_mps", "velocity2_mps", 1.0),
    ("velocity3_mps", "velocity3_mps", 1.0),
    ("force1_n", "force1_n", 1.0),
    ("force2_n", "force2_n", 1.0),
    ("force3_n", "force3_n", 1.0),
    ("condition_number", "condition_number", 1.0),
];
const CUES: [(&str, &str, f64); 15] = [
    ("sim_heave_m", "sim_heave_m", 1.0),
    ("sim_roll_rad", "sim_roll_deg", DEG),
    ("sim_pitch_rad", "sim_pitch_deg", DEG),
    ("boat_fx_mps2", "boat_fx_mps2", 1.0),
    ("boat_fy_mps2", "boat_fy_mps2", 1.0),
    ("boat_fz_mps2", "boat_fz_mps2", 1.0),
    ("sim_fx_mps2", "sim_fx_mps2", 1.0),
    ("sim_fy_mps2", "sim_fy_mps2", 1.0),
    ("sim_fz_mps2", "sim_fz_mps2", 1.0),
    ("boat_wx_radps", "boat_wx_degps", DEG),
    ("boat_wy_radps", "boat_wy_degps", DEG),
    ("boat_wz_radps", "boat_wz_degps", DEG),
    ("sim_wx_radps", "sim_wx_degps", DEG),
    ("sim_wy_radps", "sim_wy_degps", DEG),
    ("sim_wz_radps", "sim_wz_degps", DEG),
];
const DEG: f64 = 180.0 / std::f64::consts::PI;

/// A series topic: its index in [`TOPICS`], its fields (`(source column, field, scale)`),
/// whether they come from the logs (else from the series table, with `valid`), and its
/// rate (`None`: every sample).
#[derive(Debug, Clone, Copy)]
struct SeriesTopic {
    topic: usize,
    fields: &'static [(&'static str, &'static str, f64)],
    from_log: bool,
    hz: Option<f64>,
}

const SERIES_TOPICS: [SeriesTopic; 5] = [
    SeriesTopic {
        topic: 0,
        fields: &IMU,
        from_log: true,
        hz: None,
    },
    SeriesTopic {
        topic: 1,
        fields: &GNSS,
        from_log: true,
        hz: Some(SCENE_HZ),
    },
    SeriesTopic {
        topic: 2,
        fields: &MOTION,
        from_log: false,
        hz: Some(SERIES_HZ),
    },
    SeriesTopic {
        topic: 4,
        fields: &LEGS,
        from_log: false,
        hz: Some(SERIES_HZ),
    },
    SeriesTopic {
        topic: 6,
        fields: &CUES,
        from_log: false,
        hz: Some(SERIES_HZ),
    },
];

/// Columns of one topic, read from a table, scaled to the replay's units.
struct Group {
    /// The topic's columns: its data, then `valid` when it has one.
    columns: Vec<Vec<f64>>,
    /// How many of `columns` are data (not `valid`).
    data: usize,
    /// The message being written.
    values: Vec<f64>,
}

impl Group {
    fn from(
        spec: &[(&str, &str, f64)],
        mut get: impl FnMut(&str) -> Option<Vec<f64>>,
        extra: Option<Vec<f64>>,
    ) -> Option<(Group, Vec<(String, String)>)> {
        let mut columns = Vec::new();
        let mut fields = Vec::new();
        for (source, name, scale) in spec {
            if let Some(mut v) = get(source) {
                if *scale != 1.0 {
                    v.iter_mut().for_each(|x| *x *= scale);
                }
                columns.push(v);
                fields.push((name.to_string(), describe(name)));
            }
        }
        // A topic without one finite value (no washout ran, no platform, a log without
        // GNSS) is left out rather than written as a channel without messages.
        if !columns.iter().flatten().any(|x| x.is_finite()) {
            return None;
        }
        let data = columns.len();
        if let Some(valid) = extra {
            columns.push(valid);
            fields.push((
                "valid".into(),
                "1 inside the statistics window and free of input faults, else 0".into(),
            ));
        }
        let width = columns.len();
        Some((
            Group {
                columns,
                data,
                values: Vec::with_capacity(width),
            },
            fields,
        ))
    }

    /// Whether the topic has a sample at k: a data column is finite there.
    fn has(&self, k: usize) -> bool {
        self.columns[..self.data].iter().any(|c| c[k].is_finite())
    }

    fn row(&mut self, k: usize) -> &[f64] {
        self.values.clear();
        self.values.extend(self.columns.iter().map(|c| c[k]));
        &self.values
    }
}

/// A field's description: its name and the unit its name ends in (`1` for none).
fn describe(name: &str) -> String {
    let unit = Unit::of_column(name).unwrap_or(Unit::One);
    format!("{name} ({})", unit.symbol())
}

/// Writes `path` from `input`; returns the messages written per topic.
///
/// # Errors
/// The file cannot be written; the table lacks `t_s`.
pub fn write_replay(path: &Path, input: &ReplayInput<'_>) -> Result<MessageCounts> {
    let s = input.series;
    let t = s
        .column("t_s")
        .ok_or_else(|| Error::input(path, "the series table has no 't_s'"))?;
    let n = t.len();
    let every = |hz: f64| ((s.fs_hz / hz).round() as usize).max(1);
    let valid: Vec<f64> = s.valid().iter().map(|&v| f64::from(u8::from(v))).collect();
    let raw_column = |name: &str| -> Option<Vec<f64>> {
        let df = input.raw?;
        let c = df.column(name).ok()?.f64().ok()?;
        let v: Vec<f64> = c.iter().map(|x| x.unwrap_or(f64::NAN)).collect();
        (v.len() == n).then_some(v)
    };
    let mut w = ReplayWriter::create(path)?;
    w.metadata(
        "seakeep",
        &[
            ("schema", REPLAY_SCHEMA),
            ("run", input.run_id),
            ("time_origin", "the record's first sample"),
        ],
    )?;
    // One topic after another, each read, written and dropped before the next, in
    // chunks of its own (see the report layer's `replay` doc: a topic compresses by a
    // third better alone than interleaved).
    let t_ns = |k: usize| nanoseconds(t[k] - t[0]);
    let mut counts = [0; 7];
    for st in SERIES_TOPICS {
        let get = |name: &str| {
            if st.from_log {
                raw_column(name)
            } else {
                s.column(name)
            }
        };
        let with_valid = (!st.from_log).then(|| valid.clone());
        let step = st.hz.map_or(1, every);
        let Some((mut group, fields)) = Group::from(st.fields, get, with_valid) else {
            continue;
        };
        let fields: Vec<(&str, &str)> = fields
            .iter()
            .map(|(a, b)| (a.as_str(), b.as_str()))
            .collect();
        let (name, schema) = TOPICS[st.topic];
        let id = w.series_topic(name, schema, &fields)?;
        for k in (0..n).step_by(step) {
            if group.has(k) {
                w.series(id, t_ns(k), group.row(k))?;
                counts[st.topic] += 1;
            }
        }
        w.end_chunk()?;
    }
    if let Some(p) = input.platform {
        let sc = Scene::new(p, &mut w, s)?;
        for k in (0..n).step_by(every(SERIES_HZ)) {
            counts[3] += usize::from(sc.write_pose(&mut w, k, t_ns(k))?);
        }
        w.end_chunk()?;
        for k in (0..n).step_by(every(SCENE_HZ)) {
            counts[5] += usize::from(sc.write_scene(&mut w, k, t_ns(k))?);
        }
    }
    w.finish()?;
    Ok(counts)
}

/// The platform in 3D: its pose (a frame transform base → platform) at the series rate
/// and a scene (base, legs, platform plate) at the scene rate, from the motion's heave,
/// roll and pitch through the inverse kinematics.
struct Scene<'a> {
    platform: &'a Platform,
    pose_topic: crate::report::replay::TopicId,
    scene_topic: crate::report::replay::TopicId,
    heave: Vec<f64>,
    roll: Vec<f64>,
    pitch: Vec<f64>,
    valid: Vec<bool>,
    /// The revolute joints at home (the base triangle), m.
    base: Vec<[f64; 3]>,
    /// The platform plate's half side: the spherical joints' largest distance from P at
    /// home, m.
    plate_m: f64,
}

impl<'a> Scene<'a> {
    fn new(
        platform: &'a Platform,
        w: &mut ReplayWriter,
        s: &RunSeries,
    ) -> std::result::Result<Self, crate::report::ReportError> {
        let pose_topic = w.transform_topic(TOPICS[3].0)?;
        let scene_topic = w.scene_topic(TOPICS[5].0)?;
        let get = |n: &str| s.column(n).unwrap_or_default();
        let home = platform.inverse_kinematics(&platform.home_pose()).ok();
        let p = nalgebra::Vector3::new(0.0, 0.0, platform.h0_m);
        let plate_m = home.as_ref().map_or(0.3, |ik| {
            ik.legs
                .iter()
                .map(|l| (l.spherical_m - p).norm())
                .fold(0.0, f64::max)
        });
        let base = home.as_ref().map_or_else(Vec::new, |ik| {
            ik.legs
                .iter()
                .map(|l| [l.revolute_m.x, l.revolute_m.y, l.revolute_m.z])
                .collect()
        });
        Ok(Scene {
            platform,
            pose_topic,
            scene_topic,
            heave: get("heave_m"),
            roll: get("roll_rad"),
            pitch: get("pitch_rad"),
            valid: s.valid(),
            base,
            plate_m,
        })
    }

    /// The pose at sample k: heave, roll and pitch finite there.
    fn pose_at(&self, k: usize) -> Option<crate::platform::Pose> {
        let (h, r, p) = (*self.heave.get(k)?, *self.roll.get(k)?, *self.pitch.get(k)?);
        (h.is_finite() && r.is_finite() && p.is_finite())
            .then(|| self.platform.pose_from_heave(h, r, p))
    }

    /// The frame transform at sample k; whether one was written.
    fn write_pose(
        &self,
        w: &mut ReplayWriter,
        k: usize,
        t_ns: u64,
    ) -> std::result::Result<bool, crate::report::ReportError> {
        let Some(pose) = self.pose_at(k) else {
            return Ok(false);
        };
        let q = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(
            pose.rotation(),
        ));
        let q = q.coords;
        w.transform(
            self.pose_topic,
            t_ns,
            ("base", "platform"),
            [0.0, 0.0, pose.h_m],
            [q.x, q.y, q.z, q.w],
        )?;
        Ok(true)
    }

    /// The scene at sample k; whether one was written.
    fn write_scene(
        &self,
        w: &mut ReplayWriter,
        k: usize,
        t_ns: u64,
    ) -> std::result::Result<bool, crate::report::ReportError> {
        let Some(pose) = self.pose_at(k) else {
            return Ok(false);
        };
        let entities = self.entities(&pose, self.valid.get(k).copied().unwrap_or(false));
        w.scene(self.scene_topic, t_ns, &entities)?;
        Ok(true)
    }

    fn entities(&self, pose: &crate::platform::Pose, valid: bool) -> Vec<Entity> {
        const GREY: Rgba = Rgba([0.55, 0.55, 0.6, 1.0]);
        const BLUE: Rgba = Rgba([0.2, 0.45, 0.85, 0.8]);
        const AMBER: Rgba = Rgba([0.95, 0.6, 0.1, 1.0]);
        const RED: Rgba = Rgba([0.85, 0.15, 0.15, 0.8]);
        let v3 = |v: &nalgebra::Vector3<f64>| [v.x, v.y, v.z];
        let ik = self.platform.inverse_kinematics(pose).ok();
        let mut legs = Vec::new();
        if let Some(ik) = &ik {
            let mut points = vec![[0.0, 0.0, 0.0], [0.0, 0.0, pose.h_m]];
            for l in &ik.legs {
                points.push(v3(&l.revolute_m));
                points.push(v3(&l.spherical_m));
            }
            legs.push(Lines {
                kind: LineKind::List,
                points,
                thickness_m: 0.03,
                color: if valid { AMBER } else { GREY },
            });
        }
        let plate = 2.0 * self.plate_m;
        vec![
            Entity {
                id: "base".into(),
                frame_id: "base".into(),
                lines: vec![Lines {
                    kind: LineKind::Loop,
                    points: self.base.clone(),
                    thickness_m: 0.02,
                    color: GREY,
                }],
                cubes: vec![],
            },
            Entity {
                id: "legs".into(),
                frame_id: "base".into(),
                lines: legs,
                cubes: vec![],
            },
            Entity {
                id: "platform".into(),
                frame_id: "platform".into(),
                lines: vec![],
                cubes: vec![Cube {
                    centre_m: [0.0, 0.0, 0.0],
                    size_m: [plate, plate, 0.02],
                    color: if ik.is_some() { BLUE } else { RED },
                }],
            },
        ]
    }
}
