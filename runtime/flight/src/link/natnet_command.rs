//! The NatNet command channel (the server's port 1510): asking a Motive server for its
//! bitstream version (NAT_CONNECT → NAT_SERVERINFO) and for its data descriptions
//! (NAT_REQUEST_MODELDEF → NAT_MODELDEF), where the rigid bodies' names are.
//!
//! ```text
//! NAT_CONNECT (0)           u16 0, u16 271, "Ping" + zeros to 264 bytes, u8 0,
//!                           u8 major, minor, 0, 0 (the client's version), u8 0, NUL
//! NAT_SERVERINFO (1)        u16 1, u16 n, char[256] application name, u8[4] application
//!                           version, u8[4] NatNet version, [4.x: u64 clock Hz, u16 data port,
//!                           u8 multicast, u8[4] group]
//! NAT_REQUEST_MODELDEF (4)  u16 4, u16 0, NUL
//! NAT_KEEPALIVE (10)        u16 10, u16 0, NUL (unicast clients send it about once a second)
//! NAT_MODELDEF (5)          u16 5, u16 n, i32 datasets, datasets × { i32 type,
//!                           [4.1+: i32 bytes], description }
//! ```
//!
//! Description types: 0 marker set `{ name\0, i32 n, n × name\0 }`; 1 rigid body `{ name\0,
//! i32 id, i32 parent, f32 xyz offset, [4.2+: f32 qx qy qz qw], i32 n, n × f32 xyz, n × i32
//! active label, [4.0+: n × name\0] }`; 2 skeleton `{ name\0, i32 id, i32 n, n × rigid body }`;
//! 3 force plate `{ i32 id, serial\0, f32 width, length, f32 xyz origin, f32[12×12]
//! calibration, f32[4×3] corners, i32 plate type, i32 channel type, i32 n, n × name\0 }`;
//! 4 device `{ i32 id, name\0, serial\0, i32 type, i32 channel type, i32 n, n × name\0 }`;
//! 5 camera `{ name\0, f32 xyz, f32 qx qy qz qw }`; 6 asset (4.1+ only, skipped by its byte
//! count).
//!
//! Read, as facts, from NaturalPoint's NatNet SDK 4.x `NatNetClient.py` (`send_request` for
//! NAT_CONNECT's 270-byte "Ping" payload, `__unpack_server_info`, `__unpack_data_descriptions`
//! and the `__unpack_*_description` functions) and the C++ `PacketClient.cpp` (`sSender`,
//! `sSender_Server`). Only the rigid bodies' names and ids are kept; no allocation.

use super::natnet::{payload, Fields, NatNetError, NatNetVersion};

pub const NAT_CONNECT: u16 = 0;
pub const NAT_SERVERINFO: u16 = 1;
pub const NAT_REQUEST_MODELDEF: u16 = 4;
pub const NAT_MODELDEF: u16 = 5;
pub const NAT_KEEPALIVE: u16 = 10;
/// The server's command port.
pub const COMMAND_PORT: u16 = 1510;
/// The default data port.
pub const DATA_PORT: u16 = 1511;
/// Motive's default multicast group.
pub const DEFAULT_MULTICAST_GROUP: std::net::Ipv4Addr = std::net::Ipv4Addr::new(239, 255, 42, 99);

/// Bytes of NAT_CONNECT's payload (270 and the terminating NUL).
const CONNECT_PAYLOAD: usize = 271;
/// Bytes of a server's name field.
const NAME_BYTES: usize = 256;

/// The NAT_CONNECT datagram announcing a client of `version`.
pub fn connect(version: NatNetVersion) -> [u8; 4 + CONNECT_PAYLOAD] {
    let mut out = [0u8; 4 + CONNECT_PAYLOAD];
    out[0..2].copy_from_slice(&NAT_CONNECT.to_le_bytes());
    out[2..4].copy_from_slice(&(CONNECT_PAYLOAD as u16).to_le_bytes());
    out[4..8].copy_from_slice(b"Ping");
    out[4 + 265] = version.major;
    out[4 + 266] = version.minor;
    out
}

/// A request without payload (NAT_REQUEST_MODELDEF, NAT_KEEPALIVE): the header and a NUL.
pub fn request(id: u16) -> [u8; 5] {
    let b = id.to_le_bytes();
    [b[0], b[1], 0, 0, 0]
}

/// What NAT_SERVERINFO says.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ServerInfo<'a> {
    /// The application's name, e.g. `Motive`.
    pub name: &'a [u8],
    pub app_version: [u8; 4],
    /// The bitstream version the server streams.
    pub natnet: NatNetVersion,
}

/// Decodes NAT_SERVERINFO.
pub fn decode_server_info(datagram: &[u8]) -> Result<ServerInfo<'_>, NatNetError> {
    let mut f = Fields::new(payload(datagram, NAT_SERVERINFO)?);
    let name = f.take(NAME_BYTES, "server name")?;
    let name = &name[..name.iter().position(|&b| b == 0).unwrap_or(NAME_BYTES)];
    let app: [u8; 4] = f
        .take(4, "application version")?
        .try_into()
        .map_err(|_| f.fail("application version"))?;
    let nn = f.take(4, "NatNet version")?;
    Ok(ServerInfo {
        name,
        app_version: app,
        natnet: NatNetVersion {
            major: nn[0],
            minor: nn[1],
        },
    })
}

/// Encodes NAT_SERVERINFO (the emulator's answer to NAT_CONNECT), in the 4.x form with the
/// data port and multicast fields.
pub fn encode_server_info(
    name: &str,
    natnet: NatNetVersion,
    data_port: u16,
    multicast: Option<std::net::Ipv4Addr>,
) -> Vec<u8> {
    let mut p = vec![0u8; NAME_BYTES];
    let n = name.len().min(NAME_BYTES - 1);
    p[..n].copy_from_slice(&name.as_bytes()[..n]);
    p.extend_from_slice(&[3, 1, 0, 0]); // application version
    p.extend_from_slice(&[natnet.major, natnet.minor, 0, 0]);
    p.extend_from_slice(&1_000_000_000u64.to_le_bytes()); // clock Hz
    p.extend_from_slice(&data_port.to_le_bytes());
    p.push(u8::from(multicast.is_some()));
    p.extend_from_slice(&multicast.map_or([0; 4], |g| g.octets()));
    with_header(NAT_SERVERINFO, p)
}

fn with_header(id: u16, payload: Vec<u8>) -> Vec<u8> {
    let mut out = Vec::with_capacity(4 + payload.len());
    out.extend_from_slice(&id.to_le_bytes());
    out.extend_from_slice(&(payload.len().min(u16::MAX as usize) as u16).to_le_bytes());
    out.extend_from_slice(&payload);
    out
}

/// Most data descriptions accepted in one NAT_MODELDEF.
pub const MAX_DESCRIPTIONS: usize = 4096;
/// Most markers, channels or bones in one description.
const MAX_ITEMS: usize = 100_000;

/// Calls `found(id, name)` for every top-level rigid-body description of a NAT_MODELDEF
/// datagram of bitstream `version`, in order; stops early when `found` returns `true`.
/// Skeleton bones and asset bodies are not top-level rigid bodies and are not reported.
pub fn rigid_body_descriptions(
    datagram: &[u8],
    version: NatNetVersion,
    mut found: impl FnMut(i32, &[u8]) -> bool,
) -> Result<(), NatNetError> {
    if !version.is_supported() {
        return Err(NatNetError::UnsupportedVersion {
            major: version.major,
            minor: version.minor,
        });
    }
    let mut f = Fields::new(payload(datagram, NAT_MODELDEF)?);
    let sized = version.has_section_sizes();
    let n = f.count("data description", MAX_DESCRIPTIONS, 4)?;
    for _ in 0..n {
        let kind = f.i32("description type")?;
        if sized {
            let size = f.section_size("description")?;
            let body = f.take(size, "description")?;
            if kind == 1 {
                let mut d = Fields::new(body);
                let name = d.cstr("rigid body name")?;
                let id = d.i32("rigid body id")?;
                if found(id, name) {
                    return Ok(());
                }
            }
            continue;
        }
        match kind {
            0 => {
                f.cstr("marker set name")?;
                let m = f.count("marker set marker", MAX_ITEMS, 1)?;
                for _ in 0..m {
                    f.cstr("marker name")?;
                }
            }
            1 => {
                let (id, name) = rigid_body_description(&mut f, version)?;
                if found(id, name) {
                    return Ok(());
                }
            }
            2 => {
                f.cstr("skeleton name")?;
                f.i32("skeleton id")?;
                let bones = f.count("skeleton bone", MAX_ITEMS, 21)?;
                for _ in 0..bones {
                    rigid_body_description(&mut f, version)?;
                }
            }
            3 => {
                f.i32("force plate id")?;
                f.cstr("force plate serial")?;
                // width, length, origin, 12×12 calibration, 4×3 corners.
                f.skip(4 * (2 + 3 + 144 + 12), "force plate geometry")?;
                f.skip(8, "force plate types")?;
                names(&mut f, "force plate channel")?;
            }
            4 => {
                f.i32("device id")?;
                f.cstr("device name")?;
                f.cstr("device serial")?;
                f.skip(8, "device types")?;
                names(&mut f, "device channel")?;
            }
            5 => {
                f.cstr("camera name")?;
                f.skip(28, "camera pose")?;
            }
            other => return Err(NatNetError::UnknownDescription { kind: other }),
        }
    }
    Ok(())
}

/// `i32 n, n × name\0`.
fn names(f: &mut Fields<'_>, field: &'static str) -> Result<(), NatNetError> {
    let n = f.count(field, MAX_ITEMS, 1)?;
    for _ in 0..n {
        f.cstr(field)?;
    }
    Ok(())
}

/// One rigid-body description of an unsized (3.x, 4.0) stream: its id and name.
fn rigid_body_description<'a>(
    f: &mut Fields<'a>,
    version: NatNetVersion,
) -> Result<(i32, &'a [u8]), NatNetError> {
    let name = f.cstr("rigid body name")?;
    let id = f.i32("rigid body id")?;
    f.i32("rigid body parent")?;
    f.skip(12, "rigid body offset")?;
    if version >= NatNetVersion::V4_2 {
        f.skip(16, "rigid body rotation")?;
    }
    let markers = f.count("rigid body marker", MAX_ITEMS, 16)?;
    f.skip(16 * markers, "rigid body markers")?;
    if version >= NatNetVersion::V4_0 {
        for _ in 0..markers {
            f.cstr("rigid body marker name")?;
        }
    }
    Ok((id, name))
}

/// The streaming id of the top-level rigid body named `name` in a NAT_MODELDEF datagram.
pub fn find_rigid_body(
    datagram: &[u8],
    version: NatNetVersion,
    name: &str,
) -> Result<Option<i32>, NatNetError> {
    let mut out = None;
    rigid_body_descriptions(datagram, version, |id, n| {
        if n == name.as_bytes() {
            out = Some(id);
            true
        } else {
            false
        }
    })?;
    Ok(out)
}

/// Encodes a NAT_MODELDEF of `version` with one rigid-body description per `(id, name)`
/// (no markers): the emulator's answer to NAT_REQUEST_MODELDEF.
pub fn encode_rigid_body_descriptions(bodies: &[(i32, &str)], version: NatNetVersion) -> Vec<u8> {
    let mut p = Vec::new();
    p.extend_from_slice(&(bodies.len() as i32).to_le_bytes());
    for (id, name) in bodies {
        let mut d = Vec::new();
        d.extend_from_slice(name.as_bytes());
        d.push(0);
        d.extend_from_slice(&id.to_le_bytes());
        d.extend_from_slice(&(-1i32).to_le_bytes()); // parent
        d.extend_from_slice(&[0; 12]); // offset
        if version >= NatNetVersion::V4_2 {
            d.extend_from_slice(&[0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0x80, 0x3f]);
            // qw 1
        }
        d.extend_from_slice(&0i32.to_le_bytes()); // markers
        p.extend_from_slice(&1i32.to_le_bytes());
        if version.has_section_sizes() {
            p.extend_from_slice(&(d.len() as i32).to_le_bytes());
        }
        p.extend_from_slice(&d);
    }
    with_header(NAT_MODELDEF, p)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn le(words: &[i32]) -> Vec<u8> {
        words.iter().flat_map(|w| w.to_le_bytes()).collect()
    }

    fn cstr(s: &str) -> Vec<u8> {
        [s.as_bytes(), &[0]].concat()
    }

    /// A NAT_MODELDEF of an unsized (3.x, 4.0) stream: `(type, description)` in order.
    fn modeldef(descriptions: &[(i32, Vec<u8>)]) -> Vec<u8> {
        let mut p = le(&[descriptions.len() as i32]);
        for (kind, d) in descriptions {
            p.extend(le(&[*kind]));
            p.extend(d);
        }
        with_header(NAT_MODELDEF, p)
    }

    /// A 3.x rigid-body description without markers.
    fn rigid_body(id: i32, name: &str) -> Vec<u8> {
        [cstr(name), le(&[id, -1]), vec![0; 12], le(&[0])].concat()
    }

    /// A force plate: id, serial, 161 f32 of geometry (none zero), the two types, channels.
    fn force_plate(channels: &[&str]) -> Vec<u8> {
        let mut d = [le(&[1]), cstr("FP-01")].concat();
        for i in 0..2 + 3 + 144 + 12 {
            d.extend((1.0 + 0.25 * i as f32).to_le_bytes());
        }
        d.extend(le(&[1, 0, channels.len() as i32]));
        for c in channels {
            d.extend(cstr(c));
        }
        d
    }

    /// A device: id, name, serial, the two types, channels.
    fn device(channels: &[&str]) -> Vec<u8> {
        let mut d = [le(&[2]), cstr("NI-DAQ"), cstr("SN-7"), le(&[1, 0])].concat();
        d.extend(le(&[channels.len() as i32]));
        for c in channels {
            d.extend(cstr(c));
        }
        d
    }

    /// The 3.x/4.0 walk steps over a force plate (its 644 bytes of geometry and its channel
    /// names) and a device (its channel names) to the rigid body after them.
    #[test]
    fn force_plates_and_devices_are_walked_to_the_next_description() {
        let bytes = modeldef(&[
            (3, force_plate(&["Fx", "Fy", "Fz"])),
            (4, device(&["ai0", "ai1"])),
            (1, rigid_body(3, "drone")),
        ]);
        for v in [
            NatNetVersion::V3_0,
            NatNetVersion::V3_1,
            NatNetVersion::V4_0,
        ] {
            let mut seen = Vec::new();
            rigid_body_descriptions(&bytes, v, |id, name| {
                seen.push((id, name.to_vec()));
                false
            })
            .unwrap();
            assert_eq!(seen, [(3, b"drone".to_vec())], "{v}");
            assert_eq!(find_rigid_body(&bytes, v, "drone"), Ok(Some(3)), "{v}");
        }
        // `names` reads the count and every NUL-terminated name, no more.
        let bytes = [le(&[2]), cstr("ai0"), cstr("ai1"), le(&[9])].concat();
        let mut f = Fields::new(&bytes);
        assert_eq!(names(&mut f, "channel"), Ok(()));
        assert_eq!(f.r.position(), 12);
        assert_eq!(f.i32("next"), Ok(9));
    }

    /// A server name is cut to 255 bytes so that its 256-byte field keeps a NUL.
    #[test]
    fn a_long_server_name_is_cut_and_keeps_its_nul() {
        let short = encode_server_info("Motive", NatNetVersion::V4_1, 1511, None);
        for n in [255, 256, 300] {
            let name = "M".repeat(n);
            let b = encode_server_info(&name, NatNetVersion::V4_1, 1511, None);
            assert_eq!(b.len(), short.len(), "{n}");
            assert_eq!(b[4 + 255], 0, "{n}");
            let info = decode_server_info(&b).unwrap();
            assert_eq!(info.name, &name.as_bytes()[..255], "{n}");
            assert_eq!(info.natnet, NatNetVersion::V4_1);
        }
    }

    /// The emulator's NAT_MODELDEF, byte for byte: no parent (−1), a zero offset, in 4.2+ the
    /// identity rotation, no markers; in 4.1+ each description's byte count.
    #[test]
    fn encoded_rigid_body_descriptions_follow_the_sdk_layout() {
        let description = [cstr("drone"), le(&[3, -1]), vec![0; 12]].concat();
        let identity: Vec<u8> = [0f32, 0.0, 0.0, 1.0]
            .iter()
            .flat_map(|v| v.to_le_bytes())
            .collect();
        let cases = [
            (NatNetVersion::V3_0, [&description[..], &le(&[0])].concat()),
            (NatNetVersion::V4_1, [&description[..], &le(&[0])].concat()),
            (
                NatNetVersion::V4_2,
                [&description[..], &identity, &le(&[0])].concat(),
            ),
        ];
        for (v, d) in cases {
            let mut p = le(&[1, 1]);
            if v.has_section_sizes() {
                p.extend(le(&[d.len() as i32]));
            }
            p.extend(&d);
            let expected = with_header(NAT_MODELDEF, p);
            assert_eq!(expected[..4], [5, 0, expected.len() as u8 - 4, 0]);
            assert_eq!(
                encode_rigid_body_descriptions(&[(3, "drone")], v),
                expected,
                "{v}"
            );
        }
    }
}
