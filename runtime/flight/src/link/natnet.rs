//! OptiTrack NatNet frame-of-data packets: the rigid-body poses Motive streams over UDP
//! (thesis §10.2.1: eight Flex 13 cameras, 120 Hz, sub-millimetre; §10.3.1: the mocap thread).
//!
//! Supported bitstream versions: **NatNet 3.0 to 4.4** (Motive 2.x and 3.x), in two layouts:
//! 3.0–4.0, whose sections are walked element by element, and 4.1+, which puts a byte count
//! after each section's element count (the decoder skips by it) and adds the asset section and
//! the precision time stamp. Older streams (2.x) carry per-rigid-body marker lists and are
//! refused. The version is a property of the stream that the packet does not carry: ask the
//! server ([`super::natnet_command`]: NAT_CONNECT → NAT_SERVERINFO) or set it by hand. All
//! fields are little-endian.
//!
//! ```text
//! header       u16 message id (7 = NAT_FRAMEOFDATA), u16 byte count (of what follows)
//! frame        i32 frame number
//! marker sets  i32 count, [4.1+: i32 bytes], count × { name\0, i32 n, n × f32 xyz }
//! legacy       i32 count, [4.1+: i32 bytes], count × f32 xyz        ("other" markers)
//! rigid bodies i32 count, [4.1+: i32 bytes], count × {
//!                  i32 id, f32 x y z, f32 qx qy qz qw,
//!                  f32 mean marker error (m), i16 params (bit 0: tracking valid) }   38 bytes
//! skeletons    i32 count, [4.1+: i32 bytes], count × { i32 id, i32 n, n × rigid body }
//! [4.1+ assets i32 count, i32 bytes, count × { i32 id, i32 n, n × rigid body,
//!                  i32 m, m × { i32 id, f32 xyz, f32 size, i16 params, f32 residual } }]
//! labeled      i32 count, [4.1+: i32 bytes], count × { i32 id, f32 xyz, f32 size,
//!                  i16 params, f32 residual }                                       26 bytes
//! force plates i32 count, [4.1+: i32 bytes], count × { i32 id, i32 channels,
//!                  channels × { i32 frames, frames × f32 } }
//! devices      i32 count, [4.1+: i32 bytes], the same shape as force plates
//! suffix       u32 timecode, u32 subframe, f64 timestamp (s), u64 mid-exposure,
//!              u64 data received, u64 transmit (camera ticks),
//!              [4.1+: u32 precision seconds, u32 fraction], i16 params, i32 end tag (0)
//! ```
//!
//! The layout is read from NaturalPoint's NatNet SDK sample clients, as facts, not code:
//! `NatNetClient.py` of NatNet SDK 4.x (© 2025 NaturalPoint; `__unpack_mocap_data` and the
//! `__unpack_*_data` functions, `__unpack_data_size` for the 4.1+ byte counts) and the C++
//! `PacketClient.cpp` (`UnpackFrameData`, `UnpackFrameSuffixData`: the precision time stamp
//! "NatNet 4.1 and later", the end-of-data tag). The tests in
//! `runtime/flight/tests/natnet_sdk_frames.rs` are byte fixtures assembled field by field from
//! those functions.
//!
//! [`decode_frame`] never allocates: it returns a [`FrameView`] borrowing the datagram, whose
//! rigid bodies are read on demand. Every count is capped and checked against the bytes left,
//! every 4.1+ byte count must lie within the packet, and the header's byte count must equal the
//! datagram's length, so a lying packet gives an error, never a panic or a large allocation.
//!
//! [`encode`] writes a complete packet with the given rigid bodies and every other section
//! empty: what the hardware-in-the-loop emulator streams.
//!
//! Positions are metres and orientations quaternions in Motive's frame, Y up by default: see
//! [`super::mocap_axes`] for the conversion to the project's Z-up frame.

use super::wire::Reader;
use serde::Serialize;

/// Message id of a frame of mocap data.
pub const NAT_FRAMEOFDATA: u16 = 7;
/// Bytes of one rigid body in 3.0+ streams.
pub const RIGID_BODY_BYTES: usize = 38;
/// Bytes of one labeled marker (and one asset marker) in 3.0+ streams.
pub const LABELED_MARKER_BYTES: usize = 26;
/// Most marker sets accepted in one frame.
pub const MAX_MARKER_SETS: usize = 1024;
/// Most markers accepted in one marker set, or as legacy or labeled markers.
pub const MAX_MARKERS: usize = 100_000;
/// Most rigid bodies accepted in one frame (also per skeleton and per asset).
pub const MAX_RIGID_BODIES: usize = 1024;
/// Most skeletons, assets, force plates or devices accepted in one frame.
pub const MAX_OBJECTS: usize = 1024;
/// Most channels of one force plate or device, and samples of one channel.
pub const MAX_CHANNEL_VALUES: usize = 16_384;

/// A NatNet bitstream version, `major.minor`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize)]
pub struct NatNetVersion {
    pub major: u8,
    pub minor: u8,
}

impl NatNetVersion {
    pub const V3_0: NatNetVersion = NatNetVersion { major: 3, minor: 0 };
    pub const V3_1: NatNetVersion = NatNetVersion { major: 3, minor: 1 };
    pub const V4_0: NatNetVersion = NatNetVersion { major: 4, minor: 0 };
    pub const V4_1: NatNetVersion = NatNetVersion { major: 4, minor: 1 };
    pub const V4_2: NatNetVersion = NatNetVersion { major: 4, minor: 2 };
    pub const V4_3: NatNetVersion = NatNetVersion { major: 4, minor: 3 };
    pub const V4_4: NatNetVersion = NatNetVersion { major: 4, minor: 4 };
    /// The oldest and newest bitstream decoded.
    pub const OLDEST: NatNetVersion = NatNetVersion::V3_0;
    pub const NEWEST: NatNetVersion = NatNetVersion::V4_4;

    /// Whether each section carries a byte count after its element count (4.1+).
    pub fn has_section_sizes(self) -> bool {
        self >= NatNetVersion::V4_1
    }

    /// Whether frames carry the asset section (4.1+, Motive 3.1).
    pub fn has_assets(self) -> bool {
        self >= NatNetVersion::V4_1
    }

    /// Whether the suffix carries the precision time stamp (4.1+).
    pub fn has_precision_timestamp(self) -> bool {
        self >= NatNetVersion::V4_1
    }

    /// Whether this version is decoded (3.0 to 4.4).
    pub fn is_supported(self) -> bool {
        (NatNetVersion::OLDEST..=NatNetVersion::NEWEST).contains(&self)
    }

    fn check(self) -> Result<(), NatNetError> {
        if self.is_supported() {
            Ok(())
        } else {
            Err(NatNetError::UnsupportedVersion {
                major: self.major,
                minor: self.minor,
            })
        }
    }
}

impl std::fmt::Display for NatNetVersion {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}.{}", self.major, self.minor)
    }
}

impl std::str::FromStr for NatNetVersion {
    type Err = NatNetError;

    /// `"X.Y"` (a trailing `.build.revision` is allowed and ignored), within 3.0–4.4.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let bad = || NatNetError::BadVersionText {
            text: s.to_string(),
        };
        let mut parts = s.trim().split('.');
        let major = parts.next().and_then(|p| p.parse().ok()).ok_or_else(bad)?;
        let minor = parts.next().and_then(|p| p.parse().ok()).ok_or_else(bad)?;
        if parts.any(|p| p.parse::<u8>().is_err()) {
            return Err(bad());
        }
        let v = NatNetVersion { major, minor };
        v.check()?;
        Ok(v)
    }
}

/// One rigid body, as streamed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RigidBody {
    /// The streaming id set in Motive.
    pub id: i32,
    /// Metres.
    pub position: [f32; 3],
    /// `[qx, qy, qz, qw]`, the wire order.
    pub orientation_xyzw: [f32; 4],
    /// Mean marker residual, metres.
    pub mean_marker_error: f32,
    /// Bit 0: tracking valid.
    pub params: i16,
}

impl RigidBody {
    /// Whether Motive tracked the body in this frame; when not, the pose is stale.
    pub fn tracking_valid(&self) -> bool {
        self.params & 0x01 != 0
    }

    /// The orientation as `[w, x, y, z]`, the order of [`super::mocap_axes`].
    pub fn quat_wxyz(&self) -> [f64; 4] {
        let [x, y, z, w] = self.orientation_xyzw.map(f64::from);
        [w, x, y, z]
    }

    pub fn position_f64(&self) -> [f64; 3] {
        self.position.map(f64::from)
    }

    /// Whether every number is finite.
    pub fn is_finite(&self) -> bool {
        self.position
            .iter()
            .chain(&self.orientation_xyzw)
            .all(|v| v.is_finite())
    }

    /// Reads one from exactly [`RIGID_BODY_BYTES`] bytes.
    fn from_bytes(b: &[u8]) -> Option<RigidBody> {
        let mut r = Reader::new(b);
        let id = r.i32()?;
        let mut f = [0f32; 8];
        for v in &mut f {
            *v = r.f32()?;
        }
        let params = r.i16()?;
        Some(RigidBody {
            id,
            position: [f[0], f[1], f[2]],
            orientation_xyzw: [f[3], f[4], f[5], f[6]],
            mean_marker_error: f[7],
            params,
        })
    }
}

/// A decoded frame, owning its rigid bodies (for tests and the emulator; the flight thread
/// uses the allocation-free [`FrameView`]).
#[derive(Debug, Clone, PartialEq)]
pub struct NatNetFrame {
    pub frame_number: i32,
    pub rigid_bodies: Vec<RigidBody>,
}

/// What [`decode_frame`] found, borrowing the datagram: no allocation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrameView<'a> {
    pub frame_number: i32,
    /// The suffix's time stamp: seconds since Motive started streaming.
    pub timestamp: f64,
    /// The suffix's params: bit 0 recording, bit 1 tracked models changed.
    pub params: i16,
    /// Elements of each section (for counting and tests).
    pub counts: SectionCounts,
    /// `rigid_body_count × RIGID_BODY_BYTES` bytes.
    rigid_bodies: &'a [u8],
}

/// Element counts of a frame's sections.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct SectionCounts {
    pub marker_sets: usize,
    pub legacy_markers: usize,
    pub rigid_bodies: usize,
    pub skeletons: usize,
    pub assets: usize,
    pub labeled_markers: usize,
    pub force_plates: usize,
    pub devices: usize,
}

impl<'a> FrameView<'a> {
    /// The rigid bodies in wire order.
    pub fn rigid_bodies(&self) -> impl Iterator<Item = RigidBody> + 'a {
        self.rigid_bodies
            .chunks_exact(RIGID_BODY_BYTES)
            .filter_map(RigidBody::from_bytes)
    }

    /// The first rigid body with streaming id `id`.
    pub fn rigid_body(&self, id: i32) -> Option<RigidBody> {
        self.rigid_bodies
            .chunks_exact(RIGID_BODY_BYTES)
            .find(|b| b[..4] == id.to_le_bytes())
            .and_then(RigidBody::from_bytes)
    }

    /// An owning copy (allocates).
    pub fn to_frame(&self) -> NatNetFrame {
        NatNetFrame {
            frame_number: self.frame_number,
            rigid_bodies: self.rigid_bodies().collect(),
        }
    }
}

/// Errors of NatNet decoding and encoding.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum NatNetError {
    #[error("NatNet bitstream {major}.{minor} is not supported (3.0 to 4.4 are)")]
    UnsupportedVersion { major: u8, minor: u8 },
    #[error("{text:?} is not a NatNet version: expected MAJOR.MINOR, e.g. 4.1")]
    BadVersionText { text: String },
    #[error("NatNet packet of {got} bytes is shorter than its 4-byte header")]
    NoHeader { got: usize },
    #[error("NatNet message id {id} is not a frame of data (7)")]
    NotFrameOfData { id: u16 },
    #[error("NatNet message id {id} is not the expected {expected}")]
    WrongMessage { id: u16, expected: u16 },
    #[error("NatNet header declares {declared} bytes after it, the datagram has {actual}")]
    ByteCount { declared: usize, actual: usize },
    #[error("NatNet packet truncated at byte {offset} while reading {field}")]
    Truncated { field: &'static str, offset: usize },
    #[error("NatNet {field} count {count} is negative or above {max}")]
    BadCount {
        field: &'static str,
        count: i64,
        max: usize,
    },
    #[error("NatNet {section} section declares {declared} bytes, its contents take {actual}")]
    SectionSize {
        section: &'static str,
        declared: i64,
        actual: usize,
    },
    #[error("NatNet data description type {kind} is unknown")]
    UnknownDescription { kind: i32 },
    #[error("NatNet frame of {size} bytes does not fit the 16-bit byte count")]
    TooLarge { size: usize },
}

/// A reader that names the field it fails on; offsets are into the whole datagram.
pub(crate) struct Fields<'a> {
    pub(crate) r: Reader<'a>,
}

impl<'a> Fields<'a> {
    /// Header bytes before the reader's slice (for error offsets into the datagram).
    const BASE: usize = 4;

    pub(crate) fn new(payload: &'a [u8]) -> Self {
        Fields {
            r: Reader::new(payload),
        }
    }

    pub(crate) fn fail(&self, field: &'static str) -> NatNetError {
        NatNetError::Truncated {
            field,
            offset: Self::BASE + self.r.position(),
        }
    }

    pub(crate) fn i32(&mut self, field: &'static str) -> Result<i32, NatNetError> {
        self.r.i32().ok_or_else(|| self.fail(field))
    }

    pub(crate) fn i16(&mut self, field: &'static str) -> Result<i16, NatNetError> {
        self.r.i16().ok_or_else(|| self.fail(field))
    }

    pub(crate) fn f64(&mut self, field: &'static str) -> Result<f64, NatNetError> {
        self.r.f64().ok_or_else(|| self.fail(field))
    }

    pub(crate) fn take(&mut self, n: usize, field: &'static str) -> Result<&'a [u8], NatNetError> {
        self.r.take(n).ok_or_else(|| self.fail(field))
    }

    pub(crate) fn skip(&mut self, n: usize, field: &'static str) -> Result<(), NatNetError> {
        self.take(n, field).map(|_| ())
    }

    pub(crate) fn cstr(&mut self, field: &'static str) -> Result<&'a [u8], NatNetError> {
        self.r.cstr().ok_or_else(|| self.fail(field))
    }

    /// An element count in `0..=max` whose elements, at `min_bytes` each, fit what is left.
    pub(crate) fn count(
        &mut self,
        field: &'static str,
        max: usize,
        min_bytes: usize,
    ) -> Result<usize, NatNetError> {
        let raw = self.i32(field)?;
        let bad = NatNetError::BadCount {
            field,
            count: i64::from(raw),
            max,
        };
        let count = usize::try_from(raw).map_err(|_| bad.clone())?;
        if count > max {
            return Err(bad);
        }
        if count.saturating_mul(min_bytes) > self.r.remaining() {
            return Err(self.fail(field));
        }
        Ok(count)
    }

    /// A 4.1+ byte count, which must fit what is left.
    pub(crate) fn section_size(&mut self, section: &'static str) -> Result<usize, NatNetError> {
        let raw = self.i32(section)?;
        match usize::try_from(raw) {
            Ok(size) if size <= self.r.remaining() => Ok(size),
            _ => Err(NatNetError::SectionSize {
                section,
                declared: i64::from(raw),
                actual: self.r.remaining(),
            }),
        }
    }

    /// The header of a section: its element count, and in 4.1+ its byte count, whose bytes are
    /// then skipped (`Some(bytes)`, the section's contents) or left to walk (`None`).
    fn section(
        &mut self,
        sized: bool,
        field: &'static str,
        max: usize,
        min_bytes: usize,
    ) -> Result<(usize, Option<&'a [u8]>), NatNetError> {
        let count = self.count(field, max, min_bytes)?;
        if !sized {
            return Ok((count, None));
        }
        let size = self.section_size(field)?;
        if count.saturating_mul(min_bytes) > size {
            return Err(NatNetError::SectionSize {
                section: field,
                declared: size as i64,
                actual: count * min_bytes,
            });
        }
        Ok((count, Some(self.take(size, field)?)))
    }

    /// `count` rigid bodies (3.0+: 38 bytes each).
    fn rigid_bodies(&mut self, count: usize) -> Result<&'a [u8], NatNetError> {
        self.take(count * RIGID_BODY_BYTES, "rigid bodies")
    }

    /// Force plates or devices: `count × { i32 id, i32 channels, channels × { i32 n, n × f32 } }`.
    fn channel_objects(&mut self, count: usize, field: &'static str) -> Result<(), NatNetError> {
        for _ in 0..count {
            self.i32(field)?;
            let channels = self.count(field, MAX_CHANNEL_VALUES, 4)?;
            for _ in 0..channels {
                let n = self.count(field, MAX_CHANNEL_VALUES, 4)?;
                self.skip(4 * n, field)?;
            }
        }
        Ok(())
    }
}

/// The payload after the 4-byte header, checking the message id and the byte count.
pub(crate) fn payload(datagram: &[u8], expected: u16) -> Result<&[u8], NatNetError> {
    let mut header = Reader::new(datagram);
    let (Some(id), Some(count)) = (header.u16(), header.u16()) else {
        return Err(NatNetError::NoHeader {
            got: datagram.len(),
        });
    };
    if id != expected {
        return Err(if expected == NAT_FRAMEOFDATA {
            NatNetError::NotFrameOfData { id }
        } else {
            NatNetError::WrongMessage { id, expected }
        });
    }
    let declared = usize::from(count);
    if declared != header.remaining() {
        return Err(NatNetError::ByteCount {
            declared,
            actual: header.remaining(),
        });
    }
    Ok(&datagram[4..])
}

/// The message id of a datagram (`None` if shorter than 2 bytes).
pub fn message_id(datagram: &[u8]) -> Option<u16> {
    Reader::new(datagram).u16()
}

/// Decodes a frame-of-data datagram of bitstream `version`: every section is walked (3.x,
/// 4.0) or skipped by its byte count (4.1+), through the suffix's time stamp and params.
/// Never allocates.
pub fn decode_frame(datagram: &[u8], version: NatNetVersion) -> Result<FrameView<'_>, NatNetError> {
    version.check()?;
    let mut f = Fields::new(payload(datagram, NAT_FRAMEOFDATA)?);
    let sized = version.has_section_sizes();
    let mut counts = SectionCounts::default();
    let frame_number = f.i32("frame number")?;

    // Marker sets: each at least a NUL and a marker count.
    let (n, skipped) = f.section(sized, "marker set", MAX_MARKER_SETS, 5)?;
    counts.marker_sets = n;
    if skipped.is_none() {
        for _ in 0..n {
            f.cstr("marker set name")?;
            let markers = f.count("marker set marker", MAX_MARKERS, 12)?;
            f.skip(12 * markers, "marker set markers")?;
        }
    }

    // Legacy "other" markers.
    let (n, skipped) = f.section(sized, "other marker", MAX_MARKERS, 12)?;
    counts.legacy_markers = n;
    if skipped.is_none() {
        f.skip(12 * n, "other markers")?;
    }

    // Rigid bodies: in 4.1+ the byte count must be exactly 38 × count.
    let (n, section) = f.section(sized, "rigid body", MAX_RIGID_BODIES, RIGID_BODY_BYTES)?;
    counts.rigid_bodies = n;
    let rigid_bodies = match section {
        Some(bytes) if bytes.len() != n * RIGID_BODY_BYTES => {
            return Err(NatNetError::SectionSize {
                section: "rigid body",
                declared: bytes.len() as i64,
                actual: n * RIGID_BODY_BYTES,
            })
        }
        Some(bytes) => bytes,
        None => f.rigid_bodies(n)?,
    };

    // Skeletons: each an id and its bones, as rigid bodies.
    let (n, skipped) = f.section(sized, "skeleton", MAX_OBJECTS, 8)?;
    counts.skeletons = n;
    if skipped.is_none() {
        for _ in 0..n {
            f.i32("skeleton id")?;
            let bones = f.count("skeleton bone", MAX_RIGID_BODIES, RIGID_BODY_BYTES)?;
            f.rigid_bodies(bones)?;
        }
    }

    // Assets (4.1+ only, always sized there).
    if version.has_assets() {
        let (n, _) = f.section(true, "asset", MAX_OBJECTS, 12)?;
        counts.assets = n;
    }

    // Labeled markers: 26 bytes each.
    let (n, skipped) = f.section(sized, "labeled marker", MAX_MARKERS, LABELED_MARKER_BYTES)?;
    counts.labeled_markers = n;
    if skipped.is_none() {
        f.skip(n * LABELED_MARKER_BYTES, "labeled markers")?;
    }

    // Force plates and devices.
    let (n, skipped) = f.section(sized, "force plate", MAX_OBJECTS, 8)?;
    counts.force_plates = n;
    if skipped.is_none() {
        f.channel_objects(n, "force plate")?;
    }
    let (n, skipped) = f.section(sized, "device", MAX_OBJECTS, 8)?;
    counts.devices = n;
    if skipped.is_none() {
        f.channel_objects(n, "device")?;
    }

    // Suffix: timecode, subframe, time stamp, camera ticks, [precision], params. The end tag
    // after it is not required.
    f.skip(8, "timecode")?;
    let timestamp = f.f64("timestamp")?;
    f.skip(24, "camera time stamps")?;
    if version.has_precision_timestamp() {
        f.skip(8, "precision timestamp")?;
    }
    let params = f.i16("frame params")?;
    Ok(FrameView {
        frame_number,
        timestamp,
        params,
        counts,
        rigid_bodies,
    })
}

/// Decodes a frame-of-data datagram into an owning [`NatNetFrame`] (allocates; see
/// [`decode_frame`]).
pub fn decode(datagram: &[u8], version: NatNetVersion) -> Result<NatNetFrame, NatNetError> {
    decode_frame(datagram, version).map(|v| v.to_frame())
}

/// Encodes a complete frame-of-data datagram of bitstream `version` carrying `frame`'s rigid
/// bodies (every other section empty), with `timestamp` (s) in the suffix.
pub fn encode(
    frame: &NatNetFrame,
    timestamp: f64,
    version: NatNetVersion,
) -> Result<Vec<u8>, NatNetError> {
    version.check()?;
    let n = frame.rigid_bodies.len();
    if n > MAX_RIGID_BODIES {
        return Err(NatNetError::BadCount {
            field: "rigid body",
            count: n as i64,
            max: MAX_RIGID_BODIES,
        });
    }
    let sized = version.has_section_sizes();
    let mut out = Vec::with_capacity(128 + n * RIGID_BODY_BYTES);
    let put_i32 = |out: &mut Vec<u8>, v: i32| out.extend_from_slice(&v.to_le_bytes());
    // An empty section: count 0, and in 4.1+ its byte count 0.
    let empty = |out: &mut Vec<u8>| {
        put_i32(out, 0);
        if sized {
            put_i32(out, 0);
        }
    };
    out.extend_from_slice(&NAT_FRAMEOFDATA.to_le_bytes());
    out.extend_from_slice(&[0, 0]); // byte count, patched below
    put_i32(&mut out, frame.frame_number);
    empty(&mut out); // marker sets
    empty(&mut out); // legacy other markers
    put_i32(&mut out, n as i32);
    if sized {
        put_i32(&mut out, (n * RIGID_BODY_BYTES) as i32);
    }
    for body in &frame.rigid_bodies {
        put_i32(&mut out, body.id);
        for v in body.position.iter().chain(&body.orientation_xyzw) {
            out.extend_from_slice(&v.to_le_bytes());
        }
        out.extend_from_slice(&body.mean_marker_error.to_le_bytes());
        out.extend_from_slice(&body.params.to_le_bytes());
    }
    empty(&mut out); // skeletons
    if version.has_assets() {
        empty(&mut out); // assets
    }
    empty(&mut out); // labeled markers
    empty(&mut out); // force plates
    empty(&mut out); // devices
    out.extend_from_slice(&[0; 8]); // timecode, subframe
    out.extend_from_slice(&timestamp.to_le_bytes());
    out.extend_from_slice(&[0; 24]); // camera mid-exposure, data received, transmit
    if version.has_precision_timestamp() {
        out.extend_from_slice(&[0; 8]); // precision timestamp seconds, fraction
    }
    out.extend_from_slice(&0i16.to_le_bytes()); // params
    put_i32(&mut out, 0); // end-of-data tag
    let size = out.len() - 4;
    let count = u16::try_from(size).map_err(|_| NatNetError::TooLarge { size })?;
    out[2..4].copy_from_slice(&count.to_le_bytes());
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn le(words: &[i32]) -> Vec<u8> {
        words.iter().flat_map(|w| w.to_le_bytes()).collect()
    }

    #[test]
    fn version_prints_as_major_dot_minor() {
        assert_eq!(NatNetVersion::V4_1.to_string(), "4.1");
        assert_eq!("4.1".parse::<NatNetVersion>(), Ok(NatNetVersion::V4_1));
    }

    /// A truncated field is reported at its offset in the whole datagram (4 header bytes, then
    /// the bytes read so far).
    #[test]
    fn truncation_offsets_count_the_header_and_the_bytes_read() {
        let bytes = [1, 0, 2];
        let mut f = Fields::new(&bytes);
        let e = NatNetError::Truncated {
            field: "a",
            offset: 4,
        };
        assert_eq!(Fields::new(&bytes).i32("a"), Err(e));
        assert_eq!(f.i16("b"), Ok(1));
        let e = NatNetError::Truncated {
            field: "c",
            offset: 6,
        };
        assert_eq!(f.i32("c"), Err(e));
    }

    /// A count of exactly `max` is accepted, one more is `BadCount`; a 4.1+ section size of
    /// exactly what is left is accepted, one byte more is `SectionSize`.
    #[test]
    fn counts_and_section_sizes_at_their_limits() {
        let bytes = [le(&[3]), vec![0; 3]].concat();
        assert_eq!(Fields::new(&bytes).count("n", 3, 1), Ok(3));
        let bytes = [le(&[4]), vec![0; 4]].concat();
        assert_eq!(
            Fields::new(&bytes).count("n", 3, 1),
            Err(NatNetError::BadCount {
                field: "n",
                count: 4,
                max: 3
            })
        );
        let bytes = [le(&[5]), vec![0; 5]].concat();
        assert_eq!(Fields::new(&bytes).section_size("s"), Ok(5));
        let bytes = [le(&[6]), vec![0; 5]].concat();
        assert_eq!(
            Fields::new(&bytes).section_size("s"),
            Err(NatNetError::SectionSize {
                section: "s",
                declared: 6,
                actual: 5
            })
        );
    }

    /// A 4.1+ section whose byte count is smaller than its elements need is refused, naming
    /// both sizes (count × minimum element bytes).
    #[test]
    fn a_section_smaller_than_its_elements_names_both_sizes() {
        let bytes = [le(&[3, 4]), vec![0; 20]].concat();
        assert_eq!(
            Fields::new(&bytes).section(true, "s", 10, 5),
            Err(NatNetError::SectionSize {
                section: "s",
                declared: 4,
                actual: 15
            })
        );
        let bytes = [le(&[3, 15]), vec![0; 20]].concat();
        let (n, contents) = Fields::new(&bytes).section(true, "s", 10, 5).unwrap();
        assert_eq!((n, contents.map(<[u8]>::len)), (3, Some(15)));
    }

    /// In 4.1+ the rigid-body byte count must be exactly 38 × count: two bodies in a section
    /// of 78 bytes (two spare bytes) are refused, not decoded.
    #[test]
    fn a_rigid_body_section_larger_than_its_bodies_is_refused() {
        let body = |id| RigidBody {
            id,
            position: [1.0, 2.0, 3.0],
            orientation_xyzw: [0.0, 0.0, 0.0, 1.0],
            mean_marker_error: 0.0,
            params: 1,
        };
        let frame = NatNetFrame {
            frame_number: 9,
            rigid_bodies: vec![body(1), body(2)],
        };
        let mut datagram = encode(&frame, 0.5, NatNetVersion::V4_1).unwrap();
        assert_eq!(decode(&datagram, NatNetVersion::V4_1), Ok(frame));
        // Header 4, frame number 4, two empty sections of 8: the rigid-body count at 24, its
        // byte count at 28, the bodies from 32.
        assert_eq!(datagram[24..32], le(&[2, 76])[..]);
        datagram.splice(32 + 76..32 + 76, [0, 0]);
        datagram[28..32].copy_from_slice(&78i32.to_le_bytes());
        let size = (datagram.len() - 4) as u16;
        datagram[2..4].copy_from_slice(&size.to_le_bytes());
        assert_eq!(
            decode_frame(&datagram, NatNetVersion::V4_1),
            Err(NatNetError::SectionSize {
                section: "rigid body",
                declared: 78,
                actual: 76
            })
        );
    }

    /// `encode` takes exactly `MAX_RIGID_BODIES` bodies (38 912 bytes fit the 16-bit byte
    /// count) and refuses one more with `BadCount`.
    #[test]
    fn encode_takes_the_maximum_of_rigid_bodies_and_refuses_one_more() {
        let body = RigidBody {
            id: 7,
            position: [0.0; 3],
            orientation_xyzw: [0.0, 0.0, 0.0, 1.0],
            mean_marker_error: 0.0,
            params: 1,
        };
        let mut frame = NatNetFrame {
            frame_number: 1,
            rigid_bodies: vec![body; MAX_RIGID_BODIES],
        };
        for version in [NatNetVersion::V3_0, NatNetVersion::V4_1] {
            let datagram = encode(&frame, 0.0, version).unwrap();
            let view = decode_frame(&datagram, version).unwrap();
            assert_eq!(view.counts.rigid_bodies, MAX_RIGID_BODIES);
        }
        frame.rigid_bodies.push(body);
        assert_eq!(
            encode(&frame, 0.0, NatNetVersion::V4_1),
            Err(NatNetError::BadCount {
                field: "rigid body",
                count: MAX_RIGID_BODIES as i64 + 1,
                max: MAX_RIGID_BODIES
            })
        );
    }
}
