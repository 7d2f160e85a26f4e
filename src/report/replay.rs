//! A replay for Foxglove and PlotJuggler: an MCAP file (the `mcap` crate, zstd chunks,
//! summary section with chunk and message indexes) of JSON-encoded messages with JSON
//! schemas, written in time order from plain data. It knows nothing of runs or
//! platforms: batch says which topics exist and what each message holds.
//!
//! Three kinds of topic:
//! - **series** ([`ReplayWriter::series_topic`]): a flat object of named numbers, so that
//!   a Plot panel can draw `/topic.field`; its schema lists the fields.
//! - **transforms** ([`ReplayWriter::transform_topic`]): Foxglove's well-known
//!   `foxglove.FrameTransform`, which the 3D panel uses to move a frame.
//! - **scenes** ([`ReplayWriter::scene_topic`]): `foxglove.SceneUpdate` with line and cube
//!   primitives, to draw a mechanism.
//!
//! Numbers are written to [`SIGNIFICANT_DIGITS`] significant digits (rounded, then the
//! shortest decimal of that value, by ryu): a replay is for looking at and plotting, and
//! six digits (1 µm of a metre of heave, 1e-5° of a degree) are far below any estimate's
//! uncertainty, while the digits past them are what zstd cannot compress. NaN and
//! infinities become `null`. Times are exact (`sec`, `nsec` from integer nanoseconds).
//!
//! The file has a summary section (schemas, channels, statistics, chunk indexes) but no
//! message indexes: they cost 16 bytes a message uncompressed (2 MB of a 5-minute run's
//! 9), and players read a chunk whole anyway. A caller may give each topic chunks of its
//! own ([`ReplayWriter::end_chunk`]): zstd compresses a topic's messages alone by a
//! third better than interleaved with the others (measured on a demo run: 4.6 MB against
//! 6.1 MB).
//!
//! The JSON schemas name Foxglove's types (`foxglove.FrameTransform`,
//! `foxglove.SceneUpdate`) and describe the fields written here; Foxglove recognises a
//! well-known schema by its name.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

use super::ReportError;

/// zstd level of the chunks: level 1 compresses these JSON messages about 8×, as level 3
/// (zstd's default) does within 2 % (a demo run's replay 4.80 MB against 4.72 MB), in
/// about half the time (level 3's compressor was a tenth of a washout run's CPU time);
/// higher levels cost several times the time for a few per cent.
pub const ZSTD_LEVEL: u32 = 1;
/// Uncompressed bytes per chunk. zstd sees one chunk at a time, and the topics'
/// messages interleave in it: 256 KiB chunks made a demo run's replay 8.5 MB, 4 MiB
/// chunks (about 35 s of a 200 Hz run) 5.6 MB, near the 5.3 MB of each topic compressed
/// alone. A player still seeks by the chunk index and decompresses one chunk in
/// milliseconds.
pub const CHUNK_BYTES: u64 = 4 * 1024 * 1024;

/// Significant digits of the numbers in messages.
pub const SIGNIFICANT_DIGITS: i32 = 6;

/// A handle to a topic of a [`ReplayWriter`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TopicId {
    channel: u16,
    index: usize,
}

/// A colour, components in 0..=1.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rgba(pub [f64; 4]);

/// A line primitive of a scene: points in the entity's frame.
#[derive(Debug, Clone, PartialEq)]
pub struct Lines {
    /// Foxglove's `LineType`: a strip, a closed loop, or separate segments (pairs).
    pub kind: LineKind,
    /// The points, m.
    pub points: Vec<[f64; 3]>,
    /// Thickness, m.
    pub thickness_m: f64,
    /// Colour.
    pub color: Rgba,
}

/// Foxglove's `LineType`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LineKind {
    /// `LINE_STRIP` (0).
    Strip,
    /// `LINE_LOOP` (1).
    Loop,
    /// `LINE_LIST` (2): each pair of points is a segment.
    List,
}

/// A box primitive of a scene, centred on its frame's origin, unrotated.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cube {
    /// Centre in the entity's frame, m.
    pub centre_m: [f64; 3],
    /// Size along x, y, z, m.
    pub size_m: [f64; 3],
    /// Colour.
    pub color: Rgba,
}

/// One entity of a scene update: primitives sharing a frame.
#[derive(Debug, Clone, PartialEq)]
pub struct Entity {
    /// Identifier (an entity replaces the one of the same id on its topic).
    pub id: String,
    /// The frame its points are in.
    pub frame_id: String,
    /// Line primitives.
    pub lines: Vec<Lines>,
    /// Box primitives.
    pub cubes: Vec<Cube>,
}

/// An MCAP replay being written. Messages come in time order per topic. Topics may be
/// written one after another, each ended by [`ReplayWriter::end_chunk`]: the chunk
/// index gives every chunk's time span, so players (Foxglove, the mcap readers in time
/// order) merge them.
pub struct ReplayWriter {
    path: PathBuf,
    writer: mcap::Writer<BufWriter<File>>,
    sequence: BTreeMap<u16, u32>,
    /// The field names of each topic (empty for the well-known schemas).
    fields: Vec<Vec<String>>,
    buf: String,
}

impl std::fmt::Debug for ReplayWriter {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ReplayWriter")
            .field("path", &self.path)
            .finish_non_exhaustive()
    }
}

impl ReplayWriter {
    /// Creates `path` (replacing it) with the file header, `profile` empty (plain JSON).
    ///
    /// # Errors
    /// [`ReportError::Io`] naming the file.
    pub fn create(path: &Path) -> Result<Self, ReportError> {
        let file = File::create(path).map_err(|e| ReportError::io(path, e))?;
        let opts = mcap::WriteOptions::new()
            .compression(Some(mcap::Compression::Zstd))
            .compression_level(ZSTD_LEVEL)
            .chunk_size(Some(CHUNK_BYTES))
            .emit_message_indexes(false)
            .library(concat!("seakeep ", env!("CARGO_PKG_VERSION")));
        let writer = opts
            .create(BufWriter::new(file))
            .map_err(|e| mcap_error(path, e))?;
        Ok(ReplayWriter {
            path: path.to_path_buf(),
            writer,
            sequence: BTreeMap::new(),
            fields: Vec::new(),
            buf: String::with_capacity(1024),
        })
    }

    /// A metadata record `name` with `pairs` (MCAP's key-value metadata, listed in the
    /// summary's metadata index).
    ///
    /// # Errors
    /// The MCAP writer fails.
    pub fn metadata(&mut self, name: &str, pairs: &[(&str, &str)]) -> Result<(), ReportError> {
        let record = mcap::records::Metadata {
            name: name.to_string(),
            metadata: pairs
                .iter()
                .map(|(k, v)| (k.to_string(), v.to_string()))
                .collect(),
        };
        let path = &self.path;
        self.writer
            .write_metadata(&record)
            .map_err(|e| mcap_error(path, e))
    }

    /// A series topic: each message `{field: number, …}`, its time the message's log
    /// time (the record header's, which Foxglove's and PlotJuggler's plots use); `fields`
    /// are `(name, description)`, names with their unit (`heave_m`). A timestamp field in
    /// every message cost 0.4 MB of a 5-minute run's replay and a tenth of its writing.
    ///
    /// # Errors
    /// The MCAP writer fails.
    pub fn series_topic(
        &mut self,
        topic: &str,
        schema_name: &str,
        fields: &[(&str, &str)],
    ) -> Result<TopicId, ReportError> {
        let mut props = String::new();
        for (k, (name, description)) in fields.iter().enumerate() {
            if k > 0 {
                props.push(',');
            }
            let _ = write!(
                props,
                r#""{}":{{"type":["number","null"],"description":{}}}"#,
                name,
                json_string(description)
            );
        }
        let schema = format!(
            r#"{{"title":{},"type":"object","properties":{{{props}}}}}"#,
            json_string(schema_name)
        );
        let names = fields.iter().map(|(n, _)| n.to_string()).collect();
        self.topic(topic, schema_name, &schema, names)
    }

    /// A `foxglove.FrameTransform` topic.
    ///
    /// # Errors
    /// The MCAP writer fails.
    pub fn transform_topic(&mut self, topic: &str) -> Result<TopicId, ReportError> {
        self.topic(
            topic,
            "foxglove.FrameTransform",
            FRAME_TRANSFORM_SCHEMA,
            vec![],
        )
    }

    /// A `foxglove.SceneUpdate` topic.
    ///
    /// # Errors
    /// The MCAP writer fails.
    pub fn scene_topic(&mut self, topic: &str) -> Result<TopicId, ReportError> {
        self.topic(topic, "foxglove.SceneUpdate", SCENE_UPDATE_SCHEMA, vec![])
    }

    fn topic(
        &mut self,
        topic: &str,
        schema_name: &str,
        schema: &str,
        fields: Vec<String>,
    ) -> Result<TopicId, ReportError> {
        let path = &self.path;
        let schema_id = self
            .writer
            .add_schema(schema_name, "jsonschema", schema.as_bytes())
            .map_err(|e| mcap_error(path, e))?;
        let channel = self
            .writer
            .add_channel(schema_id, topic, "json", &BTreeMap::new())
            .map_err(|e| mcap_error(path, e))?;
        self.fields.push(fields);
        Ok(TopicId {
            channel,
            index: self.fields.len() - 1,
        })
    }

    /// A message of a series topic at `t_ns`: one value per field, in the topic's order.
    ///
    /// # Errors
    /// A value count that is not the topic's field count (naming the file); the MCAP
    /// writer fails.
    pub fn series(&mut self, id: TopicId, t_ns: u64, values: &[f64]) -> Result<(), ReportError> {
        let names = &self.fields[id.index];
        if values.len() != names.len() {
            return Err(ReportError::Io {
                path: self.path.clone(),
                source: std::io::Error::other(format!(
                    "a series message of {} values for a topic of {} fields",
                    values.len(),
                    names.len()
                )),
            });
        }
        self.buf.clear();
        for (k, (name, v)) in names.iter().zip(values).enumerate() {
            self.buf.push(if k == 0 { '{' } else { ',' });
            let _ = write!(self.buf, r#""{name}":"#);
            push_number(&mut self.buf, *v);
        }
        if self.buf.is_empty() {
            self.buf.push('{');
        }
        self.buf.push('}');
        self.emit(id, t_ns)
    }

    /// A `foxglove.FrameTransform` of `child` in `parent` at `t_ns`: translation (m)
    /// and rotation (a unit quaternion `[x, y, z, w]`).
    ///
    /// # Errors
    /// The MCAP writer fails.
    pub fn transform(
        &mut self,
        id: TopicId,
        t_ns: u64,
        (parent, child): (&str, &str),
        translation_m: [f64; 3],
        rotation_xyzw: [f64; 4],
    ) -> Result<(), ReportError> {
        self.buf.clear();
        self.buf.push('{');
        push_time(&mut self.buf, "timestamp", t_ns);
        let _ = write!(
            self.buf,
            r#","parent_frame_id":{},"child_frame_id":{},"translation":"#,
            json_string(parent),
            json_string(child)
        );
        push_vector(&mut self.buf, &translation_m);
        self.buf.push_str(r#","rotation":"#);
        push_quaternion(&mut self.buf, rotation_xyzw);
        self.buf.push('}');
        self.emit(id, t_ns)
    }

    /// A `foxglove.SceneUpdate` at `t_ns` replacing `entities` (no deletions; each
    /// entity stays until the next update of its id).
    ///
    /// # Errors
    /// The MCAP writer fails.
    pub fn scene(
        &mut self,
        id: TopicId,
        t_ns: u64,
        entities: &[Entity],
    ) -> Result<(), ReportError> {
        self.buf.clear();
        self.buf.push_str(r#"{"deletions":[],"entities":["#);
        for (k, e) in entities.iter().enumerate() {
            if k > 0 {
                self.buf.push(',');
            }
            push_entity(&mut self.buf, t_ns, e);
        }
        self.buf.push_str("]}");
        self.emit(id, t_ns)
    }

    fn emit(&mut self, id: TopicId, t_ns: u64) -> Result<(), ReportError> {
        let seq = self.sequence.entry(id.channel).or_insert(0);
        let header = mcap::records::MessageHeader {
            channel_id: id.channel,
            sequence: *seq,
            log_time: t_ns,
            publish_time: t_ns,
        };
        *seq += 1;
        let path = &self.path;
        self.writer
            .write_to_known_channel(&header, self.buf.as_bytes())
            .map_err(|e| mcap_error(path, e))
    }

    /// Ends the current chunk (the next message starts a new one).
    ///
    /// # Errors
    /// The MCAP writer fails.
    pub fn end_chunk(&mut self) -> Result<(), ReportError> {
        let path = &self.path;
        self.writer.flush().map_err(|e| mcap_error(path, e))
    }

    /// Writes the summary section and the footer, and flushes the file.
    ///
    /// # Errors
    /// The MCAP writer or the file fails.
    pub fn finish(mut self) -> Result<(), ReportError> {
        let path = self.path.clone();
        self.writer.finish().map_err(|e| mcap_error(&path, e))?;
        let mut inner = self.writer.into_inner();
        std::io::Write::flush(&mut inner).map_err(|e| ReportError::io(&path, e))
    }
}

fn mcap_error(path: &Path, e: mcap::McapError) -> ReportError {
    ReportError::Io {
        path: path.to_path_buf(),
        source: std::io::Error::other(format!("MCAP: {e}")),
    }
}

/// Nanoseconds from seconds on a record's time base (0 and up); a negative or non-finite
/// time is 0.
pub fn nanoseconds(t_s: f64) -> u64 {
    if t_s.is_finite() && t_s > 0.0 {
        (t_s * 1e9).round() as u64
    } else {
        0
    }
}

fn json_string(s: &str) -> String {
    serde_json::to_string(s).unwrap_or_else(|_| "\"\"".into())
}

fn push_time(buf: &mut String, key: &str, t_ns: u64) {
    let _ = write!(
        buf,
        r#""{key}":{{"sec":{},"nsec":{}}}"#,
        t_ns / 1_000_000_000,
        t_ns % 1_000_000_000
    );
}

fn push_number(buf: &mut String, v: f64) {
    if v.is_finite() {
        let mut r = ryu::Buffer::new();
        buf.push_str(r.format_finite(round_significant(v, SIGNIFICANT_DIGITS)));
    } else {
        buf.push_str("null");
    }
}

/// `v` rounded to `digits` significant decimal digits (`v` itself where the scaling
/// would leave f64's range).
///
/// ```
/// use seakeep::report::replay::round_significant;
/// assert_eq!(round_significant(-0.0026247376, 6), -0.00262474);
/// assert_eq!(round_significant(9.80665, 3), 9.81);
/// assert_eq!(round_significant(123456789.0, 6), 123457000.0);
/// assert_eq!(round_significant(0.0, 6), 0.0);
/// ```
pub fn round_significant(v: f64, digits: i32) -> f64 {
    if v == 0.0 || !v.is_finite() {
        return v;
    }
    let exponent = v.abs().log10().floor() as i32;
    let shift = digits - 1 - exponent;
    let scale = 10f64.powi(shift.abs());
    if !scale.is_finite() || scale == 0.0 {
        return v;
    }
    // Dividing by a power of ten (not multiplying by its inverse) keeps the result the
    // f64 nearest the rounded decimal, so ryu prints that decimal.
    if shift >= 0 {
        (v * scale).round() / scale
    } else {
        (v / scale).round() * scale
    }
}

fn push_vector(buf: &mut String, v: &[f64; 3]) {
    for (k, (name, x)) in ["x", "y", "z"].iter().zip(v).enumerate() {
        buf.push(if k == 0 { '{' } else { ',' });
        let _ = write!(buf, r#""{name}":"#);
        push_number(buf, *x);
    }
    buf.push('}');
}

fn push_quaternion(buf: &mut String, q: [f64; 4]) {
    for (k, (name, x)) in ["x", "y", "z", "w"].iter().zip(q).enumerate() {
        buf.push(if k == 0 { '{' } else { ',' });
        let _ = write!(buf, r#""{name}":"#);
        push_number(buf, x);
    }
    buf.push('}');
}

fn push_color(buf: &mut String, c: Rgba) {
    for (k, (name, x)) in ["r", "g", "b", "a"].iter().zip(c.0).enumerate() {
        buf.push(if k == 0 { '{' } else { ',' });
        let _ = write!(buf, r#""{name}":"#);
        push_number(buf, x);
    }
    buf.push('}');
}

const IDENTITY_POSE: &str =
    r#"{"position":{"x":0,"y":0,"z":0},"orientation":{"x":0,"y":0,"z":0,"w":1}}"#;

fn push_entity(buf: &mut String, t_ns: u64, e: &Entity) {
    buf.push('{');
    push_time(buf, "timestamp", t_ns);
    let _ = write!(
        buf,
        r#","frame_id":{},"id":{},"lifetime":{{"sec":0,"nsec":0}},"frame_locked":true,"metadata":[],"arrows":[],"cubes":["#,
        json_string(&e.frame_id),
        json_string(&e.id)
    );
    for (k, c) in e.cubes.iter().enumerate() {
        if k > 0 {
            buf.push(',');
        }
        buf.push_str(r#"{"pose":{"position":"#);
        push_vector(buf, &c.centre_m);
        buf.push_str(r#","orientation":{"x":0,"y":0,"z":0,"w":1}},"size":"#);
        push_vector(buf, &c.size_m);
        buf.push_str(r#","color":"#);
        push_color(buf, c.color);
        buf.push('}');
    }
    buf.push_str(r#"],"spheres":[],"cylinders":[],"lines":["#);
    for (k, l) in e.lines.iter().enumerate() {
        if k > 0 {
            buf.push(',');
        }
        let kind = match l.kind {
            LineKind::Strip => 0,
            LineKind::Loop => 1,
            LineKind::List => 2,
        };
        let _ = write!(
            buf,
            r#"{{"type":{kind},"pose":{IDENTITY_POSE},"thickness":"#
        );
        push_number(buf, l.thickness_m);
        buf.push_str(r#","scale_invariant":false,"points":["#);
        for (j, p) in l.points.iter().enumerate() {
            if j > 0 {
                buf.push(',');
            }
            push_vector(buf, p);
        }
        buf.push_str(r#"],"color":"#);
        push_color(buf, l.color);
        buf.push_str(r#","colors":[],"indices":[]}"#);
    }
    buf.push_str(r#"],"triangles":[],"texts":[],"models":[]}"#);
}

/// The fields of `foxglove.FrameTransform` (translation and rotation as Foxglove's
/// `Vector3` and `Quaternion`).
const FRAME_TRANSFORM_SCHEMA: &str = concat!(
    r#"{"title":"foxglove.FrameTransform","description":"A transform between two reference frames in 3D space","type":"object","properties":{"#,
    r#""timestamp":{"type":"object","title":"time","properties":{"sec":{"type":"integer","minimum":0},"nsec":{"type":"integer","minimum":0,"maximum":999999999}}},"#,
    r#""parent_frame_id":{"type":"string"},"child_frame_id":{"type":"string"},"#,
    r#""translation":{"title":"foxglove.Vector3","type":"object","properties":{"x":{"type":"number"},"y":{"type":"number"},"z":{"type":"number"}}},"#,
    r#""rotation":{"title":"foxglove.Quaternion","type":"object","properties":{"x":{"type":"number"},"y":{"type":"number"},"z":{"type":"number"},"w":{"type":"number"}}}}}"#
);

/// The fields of `foxglove.SceneUpdate` this writer fills (entities with cubes and lines;
/// the other primitive arrays are written empty).
const SCENE_UPDATE_SCHEMA: &str = concat!(
    r#"{"title":"foxglove.SceneUpdate","description":"An update to the entities displayed in a 3D scene","type":"object","properties":{"#,
    r#""deletions":{"type":"array","items":{"type":"object"}},"#,
    r#""entities":{"type":"array","items":{"title":"foxglove.SceneEntity","type":"object","properties":{"#,
    r#""timestamp":{"type":"object","title":"time"},"frame_id":{"type":"string"},"id":{"type":"string"},"#,
    r#""lifetime":{"type":"object","title":"duration"},"frame_locked":{"type":"boolean"},"#,
    r#""metadata":{"type":"array"},"arrows":{"type":"array"},"spheres":{"type":"array"},"#,
    r#""cylinders":{"type":"array"},"triangles":{"type":"array"},"texts":{"type":"array"},"models":{"type":"array"},"#,
    r#""cubes":{"type":"array","items":{"title":"foxglove.CubePrimitive","type":"object","properties":{"pose":{"title":"foxglove.Pose","type":"object"},"size":{"title":"foxglove.Vector3","type":"object"},"color":{"title":"foxglove.Color","type":"object"}}}},"#,
    r#""lines":{"type":"array","items":{"title":"foxglove.LinePrimitive","type":"object","properties":{"type":{"type":"integer","description":"0 LINE_STRIP, 1 LINE_LOOP, 2 LINE_LIST"},"pose":{"title":"foxglove.Pose","type":"object"},"thickness":{"type":"number"},"scale_invariant":{"type":"boolean"},"points":{"type":"array","items":{"title":"foxglove.Point3","type":"object"}},"color":{"title":"foxglove.Color","type":"object"},"colors":{"type":"array"},"indices":{"type":"array"}}}}"#,
    r#"}}}}}"#
);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn schemas_are_json() {
        for s in [FRAME_TRANSFORM_SCHEMA, SCENE_UPDATE_SCHEMA] {
            let v: serde_json::Value = serde_json::from_str(s).unwrap();
            assert!(v["title"].as_str().unwrap().starts_with("foxglove."));
        }
    }

    #[test]
    fn messages_are_json() {
        let mut buf = String::new();
        buf.push('{');
        push_time(&mut buf, "timestamp", 1_500_000_001);
        buf.push_str(r#","x":"#);
        push_number(&mut buf, f64::NAN);
        buf.push('}');
        let v: serde_json::Value = serde_json::from_str(&buf).unwrap();
        assert_eq!(v["timestamp"]["sec"], 1);
        assert_eq!(v["timestamp"]["nsec"], 500_000_001);
        assert!(v["x"].is_null());
        let mut s = String::new();
        let e = Entity {
            id: "legs".into(),
            frame_id: "base".into(),
            lines: vec![Lines {
                kind: LineKind::List,
                points: vec![[0.0, 0.0, 0.0], [0.1, 0.2, 0.9]],
                thickness_m: 0.02,
                color: Rgba([1.0, 0.5, 0.0, 1.0]),
            }],
            cubes: vec![Cube {
                centre_m: [0.0; 3],
                size_m: [0.6, 0.6, 0.02],
                color: Rgba([0.2, 0.2, 0.8, 0.7]),
            }],
        };
        push_entity(&mut s, 7, &e);
        let v: serde_json::Value = serde_json::from_str(&s).unwrap();
        assert_eq!(v["lines"][0]["type"], 2);
        assert_eq!(v["lines"][0]["points"][1]["z"], 0.9);
        let mut n = String::new();
        push_number(&mut n, std::f64::consts::PI);
        assert_eq!(n, "3.14159");
        assert_eq!(v["cubes"][0]["size"]["x"], 0.6);
    }
}
