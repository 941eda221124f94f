//! OptiTrack NatNet frame-of-data packets: the rigid-body poses Motive streams over UDP
//! (thesis §10.2.1: eight Flex 13 cameras, 120 Hz, sub-millimetre; §10.3.1: the mocap thread).
//!
//! Supported bitstream versions: **NatNet 3.0 and later** (Motive 2.x and 3.x), in two layouts:
//! 3.0–4.0, and 4.1+ which puts a byte count after each section's element count. Older streams
//! (2.x) carry per-rigid-body marker lists and are refused; set Motive's bitstream version, or
//! ask the server's (NAT_CONNECT / NAT_SERVERINFO), and pass it in. Only the sections up to
//! and including the rigid bodies are decoded; the rest of the packet is skipped, but it must
//! lie within the header's byte count. All fields are little-endian.
//!
//! ```text
//! header       u16 message id (7 = NAT_FRAMEOFDATA), u16 byte count (of what follows)
//! frame        i32 frame number
//! marker sets  i32 count, [4.1+: i32 bytes], count × { name: NUL-terminated,
//!                                                      i32 n, n × f32 xyz }
//! legacy       i32 count, [4.1+: i32 bytes], count × f32 xyz        ("other" markers)
//! rigid bodies i32 count, [4.1+: i32 bytes], count × {
//!                  i32 id, f32 x y z, f32 qx qy qz qw,
//!                  f32 mean marker error (m), i16 params (bit 0: tracking valid) }   38 bytes
//! ...          skeletons, [4.1+: assets], labeled markers, force plates, devices, suffix
//! ```
//!
//! In the 4.1+ layout the marker-set and legacy sections are skipped by their byte counts, and
//! the rigid-body byte count must equal 38 × count.
//!
//! [`encode`] writes a complete packet with the given rigid bodies and every other section
//! empty, then the suffix: `u32 timecode, u32 subframe, f64 timestamp (s), u64 mid-exposure,
//! u64 data-received, u64 transmit (camera ticks, written as 0), [4.0+: u32 precision seconds,
//! u32 fraction], i16 params, i32 end-of-data tag (0)`: what the hardware-in-the-loop emulator
//! streams. The layout follows NaturalPoint's NatNet SDK sample clients (PacketClient,
//! NatNetClient.py).
//!
//! Positions are metres and orientations quaternions in Motive's frame, Y up by default: see
//! [`super::mocap_axes`] for the conversion to the project's Z-up frame.

use super::wire::Reader;

/// Message id of a frame of mocap data.
pub const NAT_FRAMEOFDATA: u16 = 7;
/// Bytes of one rigid body in 3.0+ streams.
pub const RIGID_BODY_BYTES: usize = 38;
/// Most marker sets accepted in one frame.
pub const MAX_MARKER_SETS: usize = 1024;
/// Most markers accepted in one marker set, or as legacy markers.
pub const MAX_MARKERS: usize = 100_000;
/// Most rigid bodies accepted in one frame.
pub const MAX_RIGID_BODIES: usize = 1024;

/// A NatNet bitstream version, `major.minor`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct NatNetVersion {
    pub major: u8,
    pub minor: u8,
}

impl NatNetVersion {
    pub const V3_0: NatNetVersion = NatNetVersion { major: 3, minor: 0 };
    pub const V3_1: NatNetVersion = NatNetVersion { major: 3, minor: 1 };
    pub const V4_0: NatNetVersion = NatNetVersion { major: 4, minor: 0 };
    pub const V4_1: NatNetVersion = NatNetVersion { major: 4, minor: 1 };

    /// Whether each section carries a byte count after its element count (4.1+).
    pub fn has_section_sizes(self) -> bool {
        self >= NatNetVersion::V4_1
    }

    fn check(self) -> Result<(), NatNetError> {
        if self >= NatNetVersion::V3_0 {
            Ok(())
        } else {
            Err(NatNetError::UnsupportedVersion {
                major: self.major,
                minor: self.minor,
            })
        }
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
}

/// The decoded part of a frame of data.
#[derive(Debug, Clone, PartialEq)]
pub struct NatNetFrame {
    pub frame_number: i32,
    pub rigid_bodies: Vec<RigidBody>,
}

/// Errors of NatNet decoding and encoding.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum NatNetError {
    #[error("NatNet bitstream {major}.{minor} is not supported (3.0 or later is)")]
    UnsupportedVersion { major: u8, minor: u8 },
    #[error("NatNet packet of {got} bytes is shorter than its 4-byte header")]
    NoHeader { got: usize },
    #[error("NatNet message id {id} is not a frame of data (7)")]
    NotFrameOfData { id: u16 },
    #[error("NatNet header declares {declared} bytes after it, the datagram has {actual}")]
    ByteCount { declared: usize, actual: usize },
    #[error("NatNet frame truncated at byte {offset} while reading {field}")]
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
    #[error("NatNet frame of {size} bytes does not fit the 16-bit byte count")]
    TooLarge { size: usize },
}

/// A reader that names the field it fails on.
struct Fields<'a> {
    r: Reader<'a>,
}

impl<'a> Fields<'a> {
    /// Header bytes before the reader's slice (for error offsets into the datagram).
    const BASE: usize = 4;

    fn fail(&self, field: &'static str) -> NatNetError {
        NatNetError::Truncated {
            field,
            offset: Self::BASE + self.r.position(),
        }
    }

    fn i32(&mut self, field: &'static str) -> Result<i32, NatNetError> {
        self.r.i32().ok_or_else(|| self.fail(field))
    }

    fn i16(&mut self, field: &'static str) -> Result<i16, NatNetError> {
        self.r.i16().ok_or_else(|| self.fail(field))
    }

    fn f32x<const N: usize>(&mut self, field: &'static str) -> Result<[f32; N], NatNetError> {
        let mut out = [0.0; N];
        for v in &mut out {
            *v = self.r.f32().ok_or_else(|| self.fail(field))?;
        }
        Ok(out)
    }

    fn skip(&mut self, n: usize, field: &'static str) -> Result<(), NatNetError> {
        self.r.take(n).map(|_| ()).ok_or_else(|| self.fail(field))
    }

    fn cstr(&mut self, field: &'static str) -> Result<&'a [u8], NatNetError> {
        self.r.cstr().ok_or_else(|| self.fail(field))
    }

    /// An element count in `0..=max` whose elements, at `min_bytes` each, fit what is left.
    fn count(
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

    /// A 4.1+ section byte count, which must fit what is left.
    fn section_size(&mut self, section: &'static str) -> Result<usize, NatNetError> {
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
}

/// Decodes a frame-of-data datagram of bitstream `version`, up to its rigid bodies.
pub fn decode(datagram: &[u8], version: NatNetVersion) -> Result<NatNetFrame, NatNetError> {
    version.check()?;
    let mut header = Reader::new(datagram);
    let (Some(id), Some(count)) = (header.u16(), header.u16()) else {
        return Err(NatNetError::NoHeader {
            got: datagram.len(),
        });
    };
    if id != NAT_FRAMEOFDATA {
        return Err(NatNetError::NotFrameOfData { id });
    }
    let declared = usize::from(count);
    if declared != header.remaining() {
        return Err(NatNetError::ByteCount {
            declared,
            actual: header.remaining(),
        });
    }
    let mut f = Fields {
        r: Reader::new(&datagram[4..]),
    };
    let sized = version.has_section_sizes();
    let frame_number = f.i32("frame number")?;

    // Marker sets: each at least a NUL and a marker count.
    let sets = f.count("marker set", MAX_MARKER_SETS, 5)?;
    if sized {
        let size = f.section_size("marker set")?;
        f.skip(size, "marker sets")?;
    } else {
        for _ in 0..sets {
            f.cstr("marker set name")?;
            let markers = f.count("marker set marker", MAX_MARKERS, 12)?;
            f.skip(12 * markers, "marker set markers")?;
        }
    }

    // Legacy "other" markers.
    let others = f.count("other marker", MAX_MARKERS, 12)?;
    if sized {
        let size = f.section_size("other marker")?;
        f.skip(size, "other markers")?;
    } else {
        f.skip(12 * others, "other markers")?;
    }

    // Rigid bodies.
    let n = f.count("rigid body", MAX_RIGID_BODIES, RIGID_BODY_BYTES)?;
    if sized {
        let size = f.section_size("rigid body")?;
        if size != n * RIGID_BODY_BYTES {
            return Err(NatNetError::SectionSize {
                section: "rigid body",
                declared: size as i64,
                actual: n * RIGID_BODY_BYTES,
            });
        }
    }
    let mut rigid_bodies = Vec::with_capacity(n);
    for _ in 0..n {
        rigid_bodies.push(RigidBody {
            id: f.i32("rigid body id")?,
            position: f.f32x("rigid body position")?,
            orientation_xyzw: f.f32x("rigid body orientation")?,
            mean_marker_error: f.f32x::<1>("rigid body marker error")?[0],
            params: f.i16("rigid body params")?,
        });
    }
    Ok(NatNetFrame {
        frame_number,
        rigid_bodies,
    })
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
    if sized {
        empty(&mut out); // assets
    }
    empty(&mut out); // labeled markers
    empty(&mut out); // force plates
    empty(&mut out); // devices
    out.extend_from_slice(&[0; 8]); // timecode, subframe
    out.extend_from_slice(&timestamp.to_le_bytes());
    out.extend_from_slice(&[0; 24]); // camera mid-exposure, data received, transmit
    if version.major >= 4 {
        out.extend_from_slice(&[0; 8]); // precision timestamp seconds, fraction
    }
    out.extend_from_slice(&0i16.to_le_bytes()); // params
    put_i32(&mut out, 0); // end-of-data tag
    let size = out.len() - 4;
    let count = u16::try_from(size).map_err(|_| NatNetError::TooLarge { size })?;
    out[2..4].copy_from_slice(&count.to_le_bytes());
    Ok(out)
}
