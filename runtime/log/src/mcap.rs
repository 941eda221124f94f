//! `log.mcap`: the rows of [`crate::schema`] as MCAP channels with JSON messages, for Foxglove
//! (3D panel and plots), PlotJuggler and any MCAP reader (`docs/logs.md`).
//!
//! - `/tf`: `foxglove.FrameTransforms` (JSON schema), every link's frame per cycle
//!   ([`Kinematics::transforms`]): Foxglove's 3D panel draws the URDF moving with it.
//! - One channel per [`Topic`] (`/state`, `/reference`, `/error`, `/command`, `/internals`,
//!   `/failsafe`, `/sensors`, `/time`): a JSON object of that topic's columns, under the CSV's
//!   names. Non-finite values are `null` (JSON has no NaN).
//! - Every message of a cycle has log and publish time `round(t·10⁹)` ns and sequence `cycle`.
//! - A metadata record `aerovdc` carries the schema version and the run's description.
//!
//! No compression and no wall-clock time: the same rows give the same bytes.

use crate::kinematics::{Kinematics, Transform};
use crate::schema::{walk, Layout, Row, Sink, Topic, Value};
use aerovdc_core::vdc::VdcKernels;
use mcap::records::{MessageHeader, Metadata};
use mcap::{WriteOptions, Writer};
use std::collections::BTreeMap;
use std::fmt::{self, Write as _};
use std::io::{Seek, Write};

/// The topic of the frame transforms.
pub const TF_TOPIC: &str = "/tf";

/// JSON Schema of `foxglove.FrameTransforms` (Foxglove's well-known schema).
const FRAME_TRANSFORMS_SCHEMA: &str = r#"{"title":"foxglove.FrameTransforms","description":"An array of FrameTransform messages","type":"object","properties":{"transforms":{"type":"array","items":{"title":"foxglove.FrameTransform","description":"A transform between two reference frames in 3D space","type":"object","properties":{"timestamp":{"type":"object","title":"time","properties":{"sec":{"type":"integer","minimum":0},"nsec":{"type":"integer","minimum":0,"maximum":999999999}}},"parent_frame_id":{"type":"string"},"child_frame_id":{"type":"string"},"translation":{"title":"foxglove.Vector3","type":"object","properties":{"x":{"type":"number"},"y":{"type":"number"},"z":{"type":"number"}}},"rotation":{"title":"foxglove.Quaternion","type":"object","properties":{"x":{"type":"number"},"y":{"type":"number"},"z":{"type":"number"},"w":{"type":"number"}}}}}}}}"#;

/// Log time (ns) of a row: `round(t·10⁹)`.
pub fn log_time_ns(row: &Row) -> u64 {
    (row.t * 1e9).round().max(0.0) as u64
}

/// An MCAP log on a seekable writer.
pub struct McapLog<W: Write + Seek> {
    writer: Writer<W>,
    layout: Layout,
    tf: u16,
    /// Channel ids by [`Topic::ALL`] index.
    channels: [u16; 8],
    /// Message bodies by [`Topic::ALL`] index (reused).
    bodies: [String; 8],
}

/// The JSON of each topic's columns.
struct Bodies<'a>(&'a mut [String; 8]);

impl Sink for Bodies<'_> {
    fn column(
        &mut self,
        topic: Topic,
        name: fmt::Arguments<'_>,
        _: &'static str,
        _: &'static str,
        value: Value,
    ) {
        let b = &mut self.0[topic as usize];
        b.push(if b.is_empty() { '{' } else { ',' });
        let _ = write!(b, "\"{name}\":{}", Json(value));
    }
}

/// The JSON Schema of one topic: every column a number (or null).
fn topic_schema(layout: &Layout, topic: Topic) -> String {
    let props: Vec<String> = crate::schema::columns(layout)
        .into_iter()
        .filter(|c| c.topic == topic)
        .map(|c| {
            format!(
                "\"{}\":{{\"type\":[\"number\",\"null\"],\"description\":\"{} ({})\"}}",
                c.name,
                c.doc.replace('"', "'"),
                if c.unit.is_empty() { "-" } else { c.unit }
            )
        })
        .collect();
    format!(
        "{{\"title\":\"aerovdc{}\",\"type\":\"object\",\"properties\":{{{}}}}}",
        topic.name().replace('/', "."),
        props.join(",")
    )
}

fn mcap_err(e: mcap::McapError) -> std::io::Error {
    std::io::Error::other(e.to_string())
}

impl<W: Write + Seek> McapLog<W> {
    /// Writes the header, schemas, channels and the `aerovdc` metadata (`about`).
    pub fn new(out: W, layout: Layout, about: BTreeMap<String, String>) -> std::io::Result<Self> {
        let mut writer = WriteOptions::new()
            .compression(None)
            .profile("")
            .create(out)
            .map_err(mcap_err)?;
        let none = BTreeMap::new();
        let s = writer
            .add_schema(
                "foxglove.FrameTransforms",
                "jsonschema",
                FRAME_TRANSFORMS_SCHEMA.as_bytes(),
            )
            .map_err(mcap_err)?;
        let tf = writer
            .add_channel(s, TF_TOPIC, "json", &none)
            .map_err(mcap_err)?;
        let mut channels = [0u16; 8];
        for t in Topic::ALL {
            let name = format!("aerovdc{}", t.name().replace('/', "."));
            let s = writer
                .add_schema(&name, "jsonschema", topic_schema(&layout, t).as_bytes())
                .map_err(mcap_err)?;
            channels[t as usize] = writer
                .add_channel(s, t.name(), "json", &none)
                .map_err(mcap_err)?;
        }
        writer
            .write_metadata(&Metadata {
                name: "aerovdc".into(),
                metadata: about,
            })
            .map_err(mcap_err)?;
        Ok(McapLog {
            writer,
            layout,
            tf,
            channels,
            bodies: Default::default(),
        })
    }

    /// One cycle: the frame transforms by `kinematics` and one message per topic; returns the
    /// number of messages. `row` should be [`Kinematics::complete`]d.
    pub fn write<K: VdcKernels>(
        &mut self,
        row: &Row,
        kinematics: &Kinematics<K>,
    ) -> std::io::Result<u64> {
        let time = log_time_ns(row);
        let header = |channel_id| MessageHeader {
            channel_id,
            sequence: row.cycle as u32,
            log_time: time,
            publish_time: time,
        };
        let tf = tf_json(&kinematics.transforms(row), time);
        self.writer
            .write_to_known_channel(&header(self.tf), tf.as_bytes())
            .map_err(mcap_err)?;
        self.bodies.iter_mut().for_each(String::clear);
        walk(&self.layout, row, &mut Bodies(&mut self.bodies));
        for t in Topic::ALL {
            let b = &mut self.bodies[t as usize];
            b.push('}');
            self.writer
                .write_to_known_channel(&header(self.channels[t as usize]), b.as_bytes())
                .map_err(mcap_err)?;
        }
        Ok(1 + Topic::ALL.len() as u64)
    }

    /// Writes the summary and the footer; returns the writer.
    pub fn finish(mut self) -> std::io::Result<W> {
        self.writer.finish().map_err(mcap_err)?;
        Ok(self.writer.into_inner())
    }
}

/// A `foxglove.FrameTransforms` message.
fn tf_json(transforms: &[Transform], time_ns: u64) -> String {
    let (sec, nsec) = (time_ns / 1_000_000_000, time_ns % 1_000_000_000);
    let mut s = String::with_capacity(256 * transforms.len());
    s.push_str("{\"transforms\":[");
    for (k, t) in transforms.iter().enumerate() {
        if k > 0 {
            s.push(',');
        }
        let p = &t.pose.translation;
        let q = t.pose.quaternion();
        let _ = write!(
            s,
            "{{\"timestamp\":{{\"sec\":{sec},\"nsec\":{nsec}}},\"parent_frame_id\":\"{}\",\
             \"child_frame_id\":\"{}\",\"translation\":{{\"x\":{},\"y\":{},\"z\":{}}},\
             \"rotation\":{{\"x\":{},\"y\":{},\"z\":{},\"w\":{}}}}}",
            t.parent,
            t.child,
            num(p.x),
            num(p.y),
            num(p.z),
            num(q[0]),
            num(q[1]),
            num(q[2]),
            num(q[3])
        );
    }
    s.push_str("]}");
    s
}

/// A value as a JSON number, `null` when not finite.
struct Json(Value);

impl fmt::Display for Json {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.0 {
            Value::Real(x) if !x.is_finite() => f.write_str("null"),
            v => write!(f, "{v}"),
        }
    }
}

fn num(x: f64) -> Json {
    Json(Value::Real(x))
}
