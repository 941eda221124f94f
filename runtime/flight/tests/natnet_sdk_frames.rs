//! NatNet packets as Motive sends them: byte fixtures assembled by hand, field by field, from
//! the unpacking code of NaturalPoint's NatNet SDK sample clients, read for the layout only:
//!
//! - `NatNetClient.py` of the NatNet SDK 4.x Python sample (© 2025 NaturalPoint, as vendored in
//!   public repositories): `__unpack_mocap_data` and its `__unpack_*_data` helpers (section
//!   order, the 4.1+ byte counts of `__unpack_data_size`, the asset section "Motive 3.1/NatNet
//!   4.1 and greater", 26-byte labeled markers with the 3.0+ residual),
//!   `__unpack_data_descriptions` and the `__unpack_*_description` helpers (NAT_MODELDEF, the
//!   4.2+ rigid-body rotation, the 4.0+ marker names), `__unpack_server_info`;
//! - the C++ `PacketClient.cpp` of the same SDK (as pruned in public repositories):
//!   `UnpackFrameSuffixData` (precision time stamp "NatNet 4.1 and later", the end-of-data tag),
//!   `sSender_Server`.
//!
//! Each line of a fixture is one field with the SDK function that reads it. The fixtures were
//! not produced by `natnet::encode`; the header's byte count was counted by hand and is checked
//! against the length below. NatNet 4.0 frames have the 3.x layout (no byte counts, no assets,
//! no precision time stamp), which the SDK's version tests say and the 4.0 fixture shows.

use aerovdc_flight::link::natnet::{self, NatNetError, NatNetVersion};
use aerovdc_flight::link::natnet_command as cmd;

fn hex(s: &str) -> Vec<u8> {
    s.split_whitespace()
        .map(|b| u8::from_str_radix(b, 16).expect("hex byte"))
        .collect()
}

/// NatNet 3.1 frame of data, field by field after NatNetClient.py (NatNet SDK 4.x)
/// `__unpack_mocap_data` (no byte counts before 4.1).
const FRAME_3_1: &str = concat!(
    "07 00 98 01 ", // header: u16 message id 7, u16 byte count 408 (NatNetClient.py __process_message)
    "D2 04 00 00 ", // frame number 1234 (__unpack_frame_prefix_data)
    "02 00 00 00 ", // marker set count 2 (__unpack_marker_set_data)
    "64 72 6F 6E 65 00 ", // marker set name "drone\0"
    "02 00 00 00 ", //   marker count 2
    "00 00 80 3F 00 00 00 40 00 00 40 40 ", //   marker 0 x y z
    "00 00 C0 3F 00 00 20 40 00 00 60 40 ", //   marker 1 x y z
    "61 6C 6C 00 ", // marker set name "all\0"
    "01 00 00 00 ", //   marker count 1
    "00 00 80 BF 00 00 00 3F 00 00 80 3E ", //   marker 0 x y z
    "01 00 00 00 ", // legacy other marker count 1 (__unpack_legacy_other_markers)
    "00 00 00 3E 00 00 40 3F 00 00 00 C0 ", //   other marker x y z
    "02 00 00 00 ", // rigid body count 2 (__unpack_rigid_body_data)
    "03 00 00 00 ", //   body 0 id 3 (__unpack_rigid_body_3_and_above: ID)
    "00 00 C0 3F 00 00 80 3F 00 00 00 BF ", //   body 0 position x y z = [1.5, 1.0, -0.5] m (Vector3)
    "00 00 00 00 00 00 00 00 00 00 00 00 00 00 80 3F ", //   body 0 orientation qx qy qz qw = [0.0, 0.0, 0.0, 1.0] (Quaternion)
    "6F 12 03 3A ", //   body 0 mean marker error 0.0005 m (3.0+)
    "01 00 ",       //   body 0 params 0x01 (bit 0: tracking valid, 2.6+)
    "07 00 00 00 ", //   body 1 id 7 (__unpack_rigid_body_3_and_above: ID)
    "00 00 80 3E 00 00 00 3F 00 00 40 3F ", //   body 1 position x y z = [0.25, 0.5, 0.75] m (Vector3)
    "00 00 00 00 F3 04 35 3F 00 00 00 00 F3 04 35 3F ", //   body 1 orientation qx qy qz qw = [0.0, 0.70710677, 0.0, 0.70710677] (Quaternion)
    "6F 12 83 3A ",                                     //   body 1 mean marker error 0.001 m (3.0+)
    "00 00 ",       //   body 1 params 0x00 (bit 0: tracking valid, 2.6+)
    "01 00 00 00 ", // skeleton count 1 (__unpack_skeleton_data, 2.1+)
    "05 00 00 00 ", //   skeleton id 5 (__unpack_skeleton)
    "02 00 00 00 ", //   skeleton rigid body count 2
    "01 00 05 00 ", //   bone 0 id 327681 (__unpack_rigid_body_3_and_above: ID)
    "00 00 00 00 66 66 66 3F 00 00 00 00 ", //   bone 0 position x y z = [0.0, 0.9, 0.0] m (Vector3)
    "00 00 00 00 00 00 00 00 00 00 00 00 00 00 80 3F ", //   bone 0 orientation qx qy qz qw = [0.0, 0.0, 0.0, 1.0] (Quaternion)
    "00 00 00 00 ",                                     //   bone 0 mean marker error 0 m (3.0+)
    "01 00 ",       //   bone 0 params 0x01 (bit 0: tracking valid, 2.6+)
    "02 00 05 00 ", //   bone 1 id 327682 (__unpack_rigid_body_3_and_above: ID)
    "00 00 00 00 9A 99 99 3F CD CC CC 3D ", //   bone 1 position x y z = [0.0, 1.2, 0.1] m (Vector3)
    "00 00 00 00 00 00 00 00 00 00 00 00 00 00 80 3F ", //   bone 1 orientation qx qy qz qw = [0.0, 0.0, 0.0, 1.0] (Quaternion)
    "00 00 00 00 ",                                     //   bone 1 mean marker error 0 m (3.0+)
    "01 00 ",       //   bone 1 params 0x01 (bit 0: tracking valid, 2.6+)
    "02 00 00 00 ", // labeled marker count 2 (__unpack_labeled_marker_data, 2.3+)
    "01 00 03 00 ", //   marker 0 id 0x00030001 (model id << 16 | marker id, __decode_marker_id)
    "9A 99 B9 3F 5C 8F 82 3F 8F C2 F5 BE ", //   marker 0 x y z
    "1E A7 68 3C ", //   marker 0 size
    "04 00 ", //   marker 0 params (2.6+: occluded, pc solved, model solved, has model, unlabeled)
    "6F 12 83 39 ", //   marker 0 residual (3.0+)
    "4D 00 00 00 ", //   marker 1 id 0x0000004D (model id << 16 | marker id, __decode_marker_id)
    "00 00 80 40 00 00 00 00 00 00 80 40 ", //   marker 1 x y z
    "1E A7 68 3C ", //   marker 1 size
    "10 00 ", //   marker 1 params (2.6+: occluded, pc solved, model solved, has model, unlabeled)
    "6F 12 83 39 ", //   marker 1 residual (3.0+)
    "01 00 00 00 ", // force plate count 1 (__unpack_force_plate_data, 2.9+)
    "01 00 00 00 ", //   force plate id 1
    "02 00 00 00 ", //   channel count 2
    "02 00 00 00 ", //   channel 0 frame count 2
    "C3 F5 1C 41 D7 A3 1C 41 ", //   channel 0 values
    "01 00 00 00 ", //   channel 1 frame count 1
    "00 00 00 BF ", //   channel 1 value
    "01 00 00 00 ", // device count 1 (__unpack_device_data, 2.11+)
    "02 00 00 00 ", //   device id 2
    "01 00 00 00 ", //   channel count 1
    "03 00 00 00 ", //   channel 0 frame count 3
    "CD CC CC 3D CD CC 4C 3E 9A 99 99 3E ", //   channel 0 values
    "04 03 02 01 ", // timecode (__unpack_frame_suffix_data)
    "05 00 00 00 ", // timecode subframe
    "00 00 00 00 00 00 29 40 ", // timestamp 12.5 s (f64 since 2.7)
    "40 42 0F 00 00 00 00 00 ", // camera mid-exposure ticks (3.0+)
    "34 44 0F 00 00 00 00 00 ", // camera data received ticks
    "28 46 0F 00 00 00 00 00 ", // transmit ticks
    "02 00 ", // frame params 0x02 (bit 0 recording, bit 1 tracked models changed)
    "00 00 00 00 ", // end-of-data tag 0 (PacketClient.cpp)
);

/// NatNet 4.0 frame of data, field by field after NatNetClient.py (NatNet SDK 4.x)
/// `__unpack_mocap_data` (no byte counts before 4.1).
const FRAME_4_0: &str = concat!(
    "07 00 98 01 ", // header: u16 message id 7, u16 byte count 408 (NatNetClient.py __process_message)
    "D2 04 00 00 ", // frame number 1234 (__unpack_frame_prefix_data)
    "02 00 00 00 ", // marker set count 2 (__unpack_marker_set_data)
    "64 72 6F 6E 65 00 ", // marker set name "drone\0"
    "02 00 00 00 ", //   marker count 2
    "00 00 80 3F 00 00 00 40 00 00 40 40 ", //   marker 0 x y z
    "00 00 C0 3F 00 00 20 40 00 00 60 40 ", //   marker 1 x y z
    "61 6C 6C 00 ", // marker set name "all\0"
    "01 00 00 00 ", //   marker count 1
    "00 00 80 BF 00 00 00 3F 00 00 80 3E ", //   marker 0 x y z
    "01 00 00 00 ", // legacy other marker count 1 (__unpack_legacy_other_markers)
    "00 00 00 3E 00 00 40 3F 00 00 00 C0 ", //   other marker x y z
    "02 00 00 00 ", // rigid body count 2 (__unpack_rigid_body_data)
    "03 00 00 00 ", //   body 0 id 3 (__unpack_rigid_body_3_and_above: ID)
    "00 00 C0 3F 00 00 80 3F 00 00 00 BF ", //   body 0 position x y z = [1.5, 1.0, -0.5] m (Vector3)
    "00 00 00 00 00 00 00 00 00 00 00 00 00 00 80 3F ", //   body 0 orientation qx qy qz qw = [0.0, 0.0, 0.0, 1.0] (Quaternion)
    "6F 12 03 3A ", //   body 0 mean marker error 0.0005 m (3.0+)
    "01 00 ",       //   body 0 params 0x01 (bit 0: tracking valid, 2.6+)
    "07 00 00 00 ", //   body 1 id 7 (__unpack_rigid_body_3_and_above: ID)
    "00 00 80 3E 00 00 00 3F 00 00 40 3F ", //   body 1 position x y z = [0.25, 0.5, 0.75] m (Vector3)
    "00 00 00 00 F3 04 35 3F 00 00 00 00 F3 04 35 3F ", //   body 1 orientation qx qy qz qw = [0.0, 0.70710677, 0.0, 0.70710677] (Quaternion)
    "6F 12 83 3A ",                                     //   body 1 mean marker error 0.001 m (3.0+)
    "00 00 ",       //   body 1 params 0x00 (bit 0: tracking valid, 2.6+)
    "01 00 00 00 ", // skeleton count 1 (__unpack_skeleton_data, 2.1+)
    "05 00 00 00 ", //   skeleton id 5 (__unpack_skeleton)
    "02 00 00 00 ", //   skeleton rigid body count 2
    "01 00 05 00 ", //   bone 0 id 327681 (__unpack_rigid_body_3_and_above: ID)
    "00 00 00 00 66 66 66 3F 00 00 00 00 ", //   bone 0 position x y z = [0.0, 0.9, 0.0] m (Vector3)
    "00 00 00 00 00 00 00 00 00 00 00 00 00 00 80 3F ", //   bone 0 orientation qx qy qz qw = [0.0, 0.0, 0.0, 1.0] (Quaternion)
    "00 00 00 00 ",                                     //   bone 0 mean marker error 0 m (3.0+)
    "01 00 ",       //   bone 0 params 0x01 (bit 0: tracking valid, 2.6+)
    "02 00 05 00 ", //   bone 1 id 327682 (__unpack_rigid_body_3_and_above: ID)
    "00 00 00 00 9A 99 99 3F CD CC CC 3D ", //   bone 1 position x y z = [0.0, 1.2, 0.1] m (Vector3)
    "00 00 00 00 00 00 00 00 00 00 00 00 00 00 80 3F ", //   bone 1 orientation qx qy qz qw = [0.0, 0.0, 0.0, 1.0] (Quaternion)
    "00 00 00 00 ",                                     //   bone 1 mean marker error 0 m (3.0+)
    "01 00 ",       //   bone 1 params 0x01 (bit 0: tracking valid, 2.6+)
    "02 00 00 00 ", // labeled marker count 2 (__unpack_labeled_marker_data, 2.3+)
    "01 00 03 00 ", //   marker 0 id 0x00030001 (model id << 16 | marker id, __decode_marker_id)
    "9A 99 B9 3F 5C 8F 82 3F 8F C2 F5 BE ", //   marker 0 x y z
    "1E A7 68 3C ", //   marker 0 size
    "04 00 ", //   marker 0 params (2.6+: occluded, pc solved, model solved, has model, unlabeled)
    "6F 12 83 39 ", //   marker 0 residual (3.0+)
    "4D 00 00 00 ", //   marker 1 id 0x0000004D (model id << 16 | marker id, __decode_marker_id)
    "00 00 80 40 00 00 00 00 00 00 80 40 ", //   marker 1 x y z
    "1E A7 68 3C ", //   marker 1 size
    "10 00 ", //   marker 1 params (2.6+: occluded, pc solved, model solved, has model, unlabeled)
    "6F 12 83 39 ", //   marker 1 residual (3.0+)
    "01 00 00 00 ", // force plate count 1 (__unpack_force_plate_data, 2.9+)
    "01 00 00 00 ", //   force plate id 1
    "02 00 00 00 ", //   channel count 2
    "02 00 00 00 ", //   channel 0 frame count 2
    "C3 F5 1C 41 D7 A3 1C 41 ", //   channel 0 values
    "01 00 00 00 ", //   channel 1 frame count 1
    "00 00 00 BF ", //   channel 1 value
    "01 00 00 00 ", // device count 1 (__unpack_device_data, 2.11+)
    "02 00 00 00 ", //   device id 2
    "01 00 00 00 ", //   channel count 1
    "03 00 00 00 ", //   channel 0 frame count 3
    "CD CC CC 3D CD CC 4C 3E 9A 99 99 3E ", //   channel 0 values
    "04 03 02 01 ", // timecode (__unpack_frame_suffix_data)
    "05 00 00 00 ", // timecode subframe
    "00 00 00 00 00 00 29 40 ", // timestamp 12.5 s (f64 since 2.7)
    "40 42 0F 00 00 00 00 00 ", // camera mid-exposure ticks (3.0+)
    "34 44 0F 00 00 00 00 00 ", // camera data received ticks
    "28 46 0F 00 00 00 00 00 ", // transmit ticks
    "02 00 ", // frame params 0x02 (bit 0 recording, bit 1 tracked models changed)
    "00 00 00 00 ", // end-of-data tag 0 (PacketClient.cpp)
);

/// NatNet 4.1 frame of data, field by field after NatNetClient.py (NatNet SDK 4.x)
/// `__unpack_mocap_data` and the 4.1+ byte counts of `__unpack_data_size`.
const FRAME_4_1: &str = concat!(
    "07 00 10 02 ", // header: u16 message id 7, u16 byte count 528 (NatNetClient.py __process_message)
    "D2 04 00 00 ", // frame number 1234 (__unpack_frame_prefix_data)
    "02 00 00 00 ", // marker set count 2 (__unpack_marker_set_data)
    "36 00 00 00 ", // marker sets: byte count 54 (4.1+, __unpack_data_size)
    "64 72 6F 6E 65 00 ", // marker set name "drone\0"
    "02 00 00 00 ", //   marker count 2
    "00 00 80 3F 00 00 00 40 00 00 40 40 ", //   marker 0 x y z
    "00 00 C0 3F 00 00 20 40 00 00 60 40 ", //   marker 1 x y z
    "61 6C 6C 00 ", // marker set name "all\0"
    "01 00 00 00 ", //   marker count 1
    "00 00 80 BF 00 00 00 3F 00 00 80 3E ", //   marker 0 x y z
    "01 00 00 00 ", // legacy other marker count 1 (__unpack_legacy_other_markers)
    "0C 00 00 00 ", // legacy markers: byte count 12 (4.1+, __unpack_data_size)
    "00 00 00 3E 00 00 40 3F 00 00 00 C0 ", //   other marker x y z
    "02 00 00 00 ", // rigid body count 2 (__unpack_rigid_body_data)
    "4C 00 00 00 ", // rigid bodies: byte count 76 (4.1+, __unpack_data_size)
    "03 00 00 00 ", //   body 0 id 3 (__unpack_rigid_body_3_and_above: ID)
    "00 00 C0 3F 00 00 80 3F 00 00 00 BF ", //   body 0 position x y z = [1.5, 1.0, -0.5] m (Vector3)
    "00 00 00 00 00 00 00 00 00 00 00 00 00 00 80 3F ", //   body 0 orientation qx qy qz qw = [0.0, 0.0, 0.0, 1.0] (Quaternion)
    "6F 12 03 3A ", //   body 0 mean marker error 0.0005 m (3.0+)
    "01 00 ",       //   body 0 params 0x01 (bit 0: tracking valid, 2.6+)
    "07 00 00 00 ", //   body 1 id 7 (__unpack_rigid_body_3_and_above: ID)
    "00 00 80 3E 00 00 00 3F 00 00 40 3F ", //   body 1 position x y z = [0.25, 0.5, 0.75] m (Vector3)
    "00 00 00 00 F3 04 35 3F 00 00 00 00 F3 04 35 3F ", //   body 1 orientation qx qy qz qw = [0.0, 0.70710677, 0.0, 0.70710677] (Quaternion)
    "6F 12 83 3A ",                                     //   body 1 mean marker error 0.001 m (3.0+)
    "00 00 ",       //   body 1 params 0x00 (bit 0: tracking valid, 2.6+)
    "01 00 00 00 ", // skeleton count 1 (__unpack_skeleton_data, 2.1+)
    "54 00 00 00 ", // skeletons: byte count 84 (4.1+, __unpack_data_size)
    "05 00 00 00 ", //   skeleton id 5 (__unpack_skeleton)
    "02 00 00 00 ", //   skeleton rigid body count 2
    "01 00 05 00 ", //   bone 0 id 327681 (__unpack_rigid_body_3_and_above: ID)
    "00 00 00 00 66 66 66 3F 00 00 00 00 ", //   bone 0 position x y z = [0.0, 0.9, 0.0] m (Vector3)
    "00 00 00 00 00 00 00 00 00 00 00 00 00 00 80 3F ", //   bone 0 orientation qx qy qz qw = [0.0, 0.0, 0.0, 1.0] (Quaternion)
    "00 00 00 00 ",                                     //   bone 0 mean marker error 0 m (3.0+)
    "01 00 ",       //   bone 0 params 0x01 (bit 0: tracking valid, 2.6+)
    "02 00 05 00 ", //   bone 1 id 327682 (__unpack_rigid_body_3_and_above: ID)
    "00 00 00 00 9A 99 99 3F CD CC CC 3D ", //   bone 1 position x y z = [0.0, 1.2, 0.1] m (Vector3)
    "00 00 00 00 00 00 00 00 00 00 00 00 00 00 80 3F ", //   bone 1 orientation qx qy qz qw = [0.0, 0.0, 0.0, 1.0] (Quaternion)
    "00 00 00 00 ",                                     //   bone 1 mean marker error 0 m (3.0+)
    "01 00 ",       //   bone 1 params 0x01 (bit 0: tracking valid, 2.6+)
    "01 00 00 00 ", // asset count 1 (__unpack_asset_data, 4.1+)
    "4C 00 00 00 ", // assets: byte count 76 (4.1+, __unpack_data_size)
    "09 00 00 00 ", //   asset id 9 (__unpack_asset)
    "01 00 00 00 ", //   asset rigid body count 1
    "01 00 09 00 ", //   asset body 0 id 589825 (__unpack_asset_rigid_body_data: ID)
    "00 00 00 40 CD CC CC 3D 00 00 00 40 ", //   asset body 0 position x y z = [2.0, 0.1, 2.0] m (Vector3)
    "00 00 00 00 00 00 00 00 00 00 00 00 00 00 80 3F ", //   asset body 0 orientation qx qy qz qw = [0.0, 0.0, 0.0, 1.0] (Quaternion)
    "17 B7 51 39 ", //   asset body 0 mean marker error 0.0002 m (3.0+)
    "01 00 ",       //   asset body 0 params 0x01 (bit 0: tracking valid, 2.6+)
    "01 00 00 00 ", //   asset marker count 1
    "04 00 09 00 ", //   asset marker id (__unpack_asset_marker_data)
    "00 00 00 40 CD CC 4C 3E 00 00 00 40 ", //   asset marker x y z
    "42 60 65 3C ", //   asset marker size
    "00 00 ",       //   asset marker params
    "17 B7 D1 38 ", //   asset marker residual
    "02 00 00 00 ", // labeled marker count 2 (__unpack_labeled_marker_data, 2.3+)
    "34 00 00 00 ", // labeled markers: byte count 52 (4.1+, __unpack_data_size)
    "01 00 03 00 ", //   marker 0 id 0x00030001 (model id << 16 | marker id, __decode_marker_id)
    "9A 99 B9 3F 5C 8F 82 3F 8F C2 F5 BE ", //   marker 0 x y z
    "1E A7 68 3C ", //   marker 0 size
    "04 00 ", //   marker 0 params (2.6+: occluded, pc solved, model solved, has model, unlabeled)
    "6F 12 83 39 ", //   marker 0 residual (3.0+)
    "4D 00 00 00 ", //   marker 1 id 0x0000004D (model id << 16 | marker id, __decode_marker_id)
    "00 00 80 40 00 00 00 00 00 00 80 40 ", //   marker 1 x y z
    "1E A7 68 3C ", //   marker 1 size
    "10 00 ", //   marker 1 params (2.6+: occluded, pc solved, model solved, has model, unlabeled)
    "6F 12 83 39 ", //   marker 1 residual (3.0+)
    "01 00 00 00 ", // force plate count 1 (__unpack_force_plate_data, 2.9+)
    "1C 00 00 00 ", // force plates: byte count 28 (4.1+, __unpack_data_size)
    "01 00 00 00 ", //   force plate id 1
    "02 00 00 00 ", //   channel count 2
    "02 00 00 00 ", //   channel 0 frame count 2
    "C3 F5 1C 41 D7 A3 1C 41 ", //   channel 0 values
    "01 00 00 00 ", //   channel 1 frame count 1
    "00 00 00 BF ", //   channel 1 value
    "01 00 00 00 ", // device count 1 (__unpack_device_data, 2.11+)
    "18 00 00 00 ", // devices: byte count 24 (4.1+, __unpack_data_size)
    "02 00 00 00 ", //   device id 2
    "01 00 00 00 ", //   channel count 1
    "03 00 00 00 ", //   channel 0 frame count 3
    "CD CC CC 3D CD CC 4C 3E 9A 99 99 3E ", //   channel 0 values
    "04 03 02 01 ", // timecode (__unpack_frame_suffix_data)
    "05 00 00 00 ", // timecode subframe
    "00 00 00 00 00 00 29 40 ", // timestamp 12.5 s (f64 since 2.7)
    "40 42 0F 00 00 00 00 00 ", // camera mid-exposure ticks (3.0+)
    "34 44 0F 00 00 00 00 00 ", // camera data received ticks
    "28 46 0F 00 00 00 00 00 ", // transmit ticks
    "00 F1 53 65 ", // precision timestamp seconds (4.1+, PacketClient.cpp UnpackFrameSuffixData)
    "40 E2 01 00 ", // precision timestamp fraction
    "02 00 ", // frame params 0x02 (bit 0 recording, bit 1 tracked models changed)
    "00 00 00 00 ", // end-of-data tag 0 (PacketClient.cpp)
);

/// NatNet 3.1 NAT_MODELDEF, after NatNetClient.py `__unpack_data_descriptions` and the
/// `__unpack_*_description` functions.
const MODELDEF_3_1: &str = concat!(
    "05 00 C2 00 ", // header: u16 message id 5, u16 byte count 194 (NatNetClient.py __process_message)
    "04 00 00 00 ", // dataset count 4
    "00 00 00 00 ", // description type 0: marker set
    "64 72 6F 6E 65 00 ", //   marker set name (__unpack_marker_set_description)
    "02 00 00 00 ", //   marker count 2
    "64 72 6F 6E 65 5F 31 00 ", //   marker name
    "64 72 6F 6E 65 5F 32 00 ", //   marker name
    "05 00 00 00 ", // description type 5: camera
    "50 72 69 6D 65 31 33 2D 31 00 ", //   camera name (__unpack_camera_description)
    "00 00 80 3F 00 00 20 40 00 00 80 3F ", //   camera position
    "00 00 00 00 00 00 00 00 00 00 00 00 00 00 80 3F ", //   camera orientation
    "01 00 00 00 ", // description type 1: rigid body
    "70 61 79 6C 6F 61 64 00 ", //   rigid body name "payload" (__unpack_rigid_body_description)
    "02 00 00 00 ", //   rigid body id 2
    "FF FF FF FF ", //   parent id -1
    "00 00 00 00 00 00 00 00 00 00 00 00 ", //   position offset
    "01 00 00 00 ", //   marker count 1
    "00 00 00 00 0A D7 A3 3C 00 00 00 00 ", //   marker 0 offset
    "01 00 00 00 ", //   marker 0 active label
    "01 00 00 00 ", // description type 1: rigid body
    "64 72 6F 6E 65 00 ", //   rigid body name "drone" (__unpack_rigid_body_description)
    "03 00 00 00 ", //   rigid body id 3
    "FF FF FF FF ", //   parent id -1
    "00 00 00 00 00 00 00 00 00 00 00 00 ", //   position offset
    "02 00 00 00 ", //   marker count 2
    "00 00 00 00 0A D7 A3 3C 00 00 00 00 ", //   marker 0 offset
    "0A D7 23 3C 0A D7 A3 3C 00 00 00 00 ", //   marker 1 offset
    "01 00 00 00 ", //   marker 0 active label
    "02 00 00 00 ", //   marker 1 active label
);

/// NatNet 4.1 NAT_MODELDEF, after NatNetClient.py `__unpack_data_descriptions` and the
/// `__unpack_*_description` functions, each description after its type and byte count (4.1+).
const MODELDEF_4_1: &str = concat!(
    "05 00 DB 00 ", // header: u16 message id 5, u16 byte count 219 (NatNetClient.py __process_message)
    "04 00 00 00 ", // dataset count 4
    "00 00 00 00 ", // description type 0: marker set
    "1A 00 00 00 ", //   byte count 26 (4.1+)
    "64 72 6F 6E 65 00 ", //   marker set name (__unpack_marker_set_description)
    "02 00 00 00 ", //   marker count 2
    "64 72 6F 6E 65 5F 31 00 ", //   marker name
    "64 72 6F 6E 65 5F 32 00 ", //   marker name
    "05 00 00 00 ", // description type 5: camera
    "26 00 00 00 ", //   byte count 38 (4.1+)
    "50 72 69 6D 65 31 33 2D 31 00 ", //   camera name (__unpack_camera_description)
    "00 00 80 3F 00 00 20 40 00 00 80 3F ", //   camera position
    "00 00 00 00 00 00 00 00 00 00 00 00 00 00 80 3F ", //   camera orientation
    "01 00 00 00 ", // description type 1: rigid body
    "33 00 00 00 ", //   byte count 51 (4.1+)
    "70 61 79 6C 6F 61 64 00 ", //   rigid body name "payload" (__unpack_rigid_body_description)
    "02 00 00 00 ", //   rigid body id 2
    "FF FF FF FF ", //   parent id -1
    "00 00 00 00 00 00 00 00 00 00 00 00 ", //   position offset
    "01 00 00 00 ", //   marker count 1
    "00 00 00 00 0A D7 A3 3C 00 00 00 00 ", //   marker 0 offset
    "01 00 00 00 ", //   marker 0 active label
    "6D 30 00 ",    //   marker 0 name (4.0+)
    "01 00 00 00 ", // description type 1: rigid body
    "44 00 00 00 ", //   byte count 68 (4.1+)
    "64 72 6F 6E 65 00 ", //   rigid body name "drone" (__unpack_rigid_body_description)
    "03 00 00 00 ", //   rigid body id 3
    "FF FF FF FF ", //   parent id -1
    "00 00 00 00 00 00 00 00 00 00 00 00 ", //   position offset
    "02 00 00 00 ", //   marker count 2
    "00 00 00 00 0A D7 A3 3C 00 00 00 00 ", //   marker 0 offset
    "0A D7 23 3C 0A D7 A3 3C 00 00 00 00 ", //   marker 1 offset
    "01 00 00 00 ", //   marker 0 active label
    "02 00 00 00 ", //   marker 1 active label
    "6D 30 00 ",    //   marker 0 name (4.0+)
    "6D 31 00 ",    //   marker 1 name (4.0+)
);

/// NAT_SERVERINFO of a Motive 3.1 server streaming 4.1, after NatNetClient.py
/// `__unpack_server_info` and PacketClient.cpp's `sSender_Server`.
const SERVERINFO_4_1: &str = concat!(
    "01 00 17 01 ", // header: u16 message id 1, u16 byte count 279 (NatNetClient.py __process_message)
    "4D 6F 74 69 76 65 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 00 ", // szName[256] "Motive", NUL-padded
    "03 01 00 00 ", // application version 3.1.0.0
    "04 01 00 00 ", // NatNet version 4.1.0.0
    "80 96 98 00 00 00 00 00 ", // high-resolution clock frequency (Hz)
    "E7 05 ", // data port 1511
    "01 ", // is multicast
    "EF FF 2A 63 ", // multicast group 239.255.42.99
);

const FRAMES: [(&str, NatNetVersion); 3] = [
    (FRAME_3_1, NatNetVersion::V3_1),
    (FRAME_4_0, NatNetVersion::V4_0),
    (FRAME_4_1, NatNetVersion::V4_1),
];

#[test]
fn the_header_byte_counts_of_the_fixtures_are_right() {
    for text in [
        FRAME_3_1,
        FRAME_4_0,
        FRAME_4_1,
        MODELDEF_3_1,
        MODELDEF_4_1,
        SERVERINFO_4_1,
    ] {
        let b = hex(text);
        assert_eq!(usize::from(u16::from_le_bytes([b[2], b[3]])), b.len() - 4);
    }
}

#[test]
fn sdk_frames_decode_every_section() {
    for (text, version) in FRAMES {
        let bytes = hex(text);
        let f = natnet::decode_frame(&bytes, version).unwrap_or_else(|e| panic!("{version}: {e}"));
        assert_eq!(f.frame_number, 1234);
        assert_eq!(f.timestamp, 12.5);
        assert_eq!(f.params, 0x02);
        let c = f.counts;
        assert_eq!(
            (c.marker_sets, c.legacy_markers, c.rigid_bodies, c.skeletons),
            (2, 1, 2, 1)
        );
        assert_eq!(c.assets, usize::from(version.has_assets()));
        assert_eq!((c.labeled_markers, c.force_plates, c.devices), (2, 1, 1));
        let bodies: Vec<_> = f.rigid_bodies().collect();
        assert_eq!(bodies.len(), 2);
        let b = f.rigid_body(3).expect("body 3");
        assert_eq!(b.position, [1.5, 1.0, -0.5]);
        assert_eq!(b.orientation_xyzw, [0.0, 0.0, 0.0, 1.0]);
        assert_eq!(b.mean_marker_error, 0.0005);
        assert!(b.tracking_valid());
        let b7 = f.rigid_body(7).expect("body 7");
        assert!(!b7.tracking_valid());
        assert_eq!(b7.orientation_xyzw[1], std::f32::consts::FRAC_1_SQRT_2);
        // Skeleton bones and asset bodies are not top-level rigid bodies.
        assert!(f.rigid_body(5 << 16 | 1).is_none());
        assert!(f.rigid_body(9 << 16 | 1).is_none());
        assert!(f.rigid_body(1).is_none());
        // The owning decoder agrees.
        assert_eq!(natnet::decode(&bytes, version).unwrap(), f.to_frame());
    }
}

#[test]
fn sdk_frames_refuse_the_other_layout() {
    let f31 = hex(FRAME_3_1);
    let f41 = hex(FRAME_4_1);
    // 3.1 and 4.0 share a layout; 4.1+ does not.
    assert!(natnet::decode_frame(&f31, NatNetVersion::V4_0).is_ok());
    for v in [
        NatNetVersion::V4_1,
        NatNetVersion::V4_2,
        NatNetVersion::V4_4,
    ] {
        assert!(natnet::decode_frame(&f31, v).is_err(), "{v}");
        assert!(natnet::decode_frame(&f41, v).is_ok(), "{v}");
    }
    for v in [
        NatNetVersion::V3_0,
        NatNetVersion::V3_1,
        NatNetVersion::V4_0,
    ] {
        assert!(natnet::decode_frame(&f41, v).is_err(), "{v}");
    }
    for v in ["2.9", "4.5", "5.0"] {
        assert!(v.parse::<NatNetVersion>().is_err(), "{v}");
    }
    let v = NatNetVersion { major: 2, minor: 9 };
    assert!(matches!(
        natnet::decode_frame(&f31, v),
        Err(NatNetError::UnsupportedVersion { .. })
    ));
    assert_eq!("4.1".parse(), Ok(NatNetVersion::V4_1));
    assert_eq!("4.4.0.0".parse(), Ok(NatNetVersion::V4_4));
}

#[test]
fn sdk_frames_cut_anywhere_give_errors() {
    for (text, version) in FRAMES {
        let bytes = hex(text);
        for len in 0..bytes.len() {
            assert!(natnet::decode_frame(&bytes[..len], version).is_err());
            if len >= 4 {
                // With the header made to agree, only the end tag may be missing.
                let mut cut = bytes[..len].to_vec();
                cut[2..4].copy_from_slice(&((len - 4) as u16).to_le_bytes());
                assert_eq!(
                    natnet::decode_frame(&cut, version).is_ok(),
                    len >= bytes.len() - 4,
                    "{version} cut at {len}"
                );
            }
        }
        // Every single-byte change decodes or errs, never panics.
        for at in 4..bytes.len() {
            for v in [0x00, 0x7F, 0x80, 0xFF] {
                let mut b = bytes.clone();
                b[at] = v;
                let _ = natnet::decode_frame(&b, version);
            }
        }
    }
}

#[test]
fn sdk_model_definitions_give_the_rigid_body_names() {
    for (text, version) in [
        (MODELDEF_3_1, NatNetVersion::V3_1),
        (MODELDEF_4_1, NatNetVersion::V4_1),
    ] {
        let bytes = hex(text);
        assert_eq!(cmd::find_rigid_body(&bytes, version, "drone"), Ok(Some(3)));
        assert_eq!(
            cmd::find_rigid_body(&bytes, version, "payload"),
            Ok(Some(2))
        );
        // A marker set's name is not a rigid body's.
        assert_eq!(cmd::find_rigid_body(&bytes, version, "Prime13-1"), Ok(None));
        assert_eq!(cmd::find_rigid_body(&bytes, version, "dron"), Ok(None));
        let mut seen = Vec::new();
        cmd::rigid_body_descriptions(&bytes, version, |id, name| {
            seen.push((id, String::from_utf8_lossy(name).into_owned()));
            false
        })
        .unwrap();
        assert_eq!(seen, [(2, "payload".into()), (3, "drone".into())]);
        for len in 0..bytes.len() {
            let mut cut = bytes[..len].to_vec();
            if len >= 4 {
                cut[2..4].copy_from_slice(&((len - 4) as u16).to_le_bytes());
            }
            let _ = cmd::find_rigid_body(&cut, version, "drone");
        }
    }
    // The emulator's encoder agrees with the SDK layout, in every version.
    for v in [
        NatNetVersion::V3_0,
        NatNetVersion::V4_0,
        NatNetVersion::V4_1,
        NatNetVersion::V4_2,
        NatNetVersion::V4_4,
    ] {
        let b = cmd::encode_rigid_body_descriptions(&[(4, "arm"), (1, "drone")], v);
        assert_eq!(cmd::find_rigid_body(&b, v, "drone"), Ok(Some(1)), "{v}");
    }
}

#[test]
fn sdk_server_info_gives_the_version() {
    let bytes = hex(SERVERINFO_4_1);
    let info = cmd::decode_server_info(&bytes).unwrap();
    assert_eq!(info.name, b"Motive");
    assert_eq!(info.app_version, [3, 1, 0, 0]);
    assert_eq!(info.natnet, NatNetVersion::V4_1);
    let ours = cmd::encode_server_info("Motive", NatNetVersion::V4_1, 1511, None);
    assert_eq!(ours.len(), bytes.len());
    assert_eq!(
        cmd::decode_server_info(&ours).unwrap().natnet,
        NatNetVersion::V4_1
    );
    // NAT_CONNECT as NatNetClient.py's send_request builds it: 271 payload bytes, "Ping",
    // the version at 265..269.
    let c = cmd::connect(NatNetVersion::V4_1);
    assert_eq!(c[..8], [0, 0, 0x0F, 0x01, b'P', b'i', b'n', b'g']);
    assert_eq!(c.len(), 4 + 271);
    assert_eq!(c[4 + 265..4 + 269], [4, 1, 0, 0]);
    assert_eq!(cmd::request(cmd::NAT_REQUEST_MODELDEF), [4, 0, 0, 0, 0]);
}

/// What decoding costs: the 4.1 fixture (every section present) and a 4.1 frame of 100 rigid
/// bodies searched for the last one, per call.
#[test]
fn decode_time_per_frame() {
    use std::time::Instant;
    let f41 = hex(FRAME_4_1);
    let many = natnet::encode(
        &natnet::NatNetFrame {
            frame_number: 1,
            rigid_bodies: (0..100)
                .map(|id| natnet::RigidBody {
                    id,
                    position: [0.0; 3],
                    orientation_xyzw: [0.0, 0.0, 0.0, 1.0],
                    mean_marker_error: 0.0,
                    params: 1,
                })
                .collect(),
        },
        0.0,
        NatNetVersion::V4_1,
    )
    .unwrap();
    const CALLS: u32 = 100_000;
    for (what, bytes, id) in [("SDK 4.1 fixture", &f41, 3), ("100 bodies", &many, 99)] {
        let start = Instant::now();
        for _ in 0..CALLS {
            let f = natnet::decode_frame(std::hint::black_box(bytes), NatNetVersion::V4_1).unwrap();
            assert!(f.rigid_body(id).is_some());
        }
        let ns = start.elapsed().as_nanos() as f64 / f64::from(CALLS);
        println!(
            "{what} ({} bytes): {ns:.0} ns per decode and lookup",
            bytes.len()
        );
        assert!(ns < 100_000.0);
    }
}
