//! The checksums of the links, written from their catalogue definitions (width, polynomial,
//! initial value, reflection, final XOR). Each is bitwise: the frames are short and a table
//! would be one more thing to get wrong.
//!
//! | name | used by | poly | init | reflected | xorout | check("123456789") |
//! |---|---|---|---|---|---|---|
//! | 8-bit XOR | MSP v1 (§10.3.3) | – | 0 | – | – | 0x31 |
//! | CRC-8/DVB-S2 | MSP v2 | 0xD5 | 0x00 | no | 0x00 | 0xBC |
//! | CRC-16/CCITT-FALSE | arm MCU link (§10.3.2) | 0x1021 | 0xFFFF | no | 0x0000 | 0x29B1 |
//! | CRC-32 (ISO-HDLC) | "AVP1" pose datagram | 0x04C11DB7 | 0xFFFFFFFF | yes | 0xFFFFFFFF | 0xCBF43926 |

/// XOR of all bytes: the MSP v1 checksum (thesis §10.3.3: "a single 1-byte XOR checksum").
pub fn xor8(bytes: &[u8]) -> u8 {
    bytes.iter().fold(0, |acc, b| acc ^ b)
}

/// CRC-8/DVB-S2: polynomial x⁸+x⁷+x⁶+x⁴+x²+1 (0xD5), init 0, MSB first, no final XOR.
pub fn crc8_dvb_s2(bytes: &[u8]) -> u8 {
    bytes.iter().fold(0u8, |crc, &b| crc8_dvb_s2_update(crc, b))
}

/// One byte of CRC-8/DVB-S2.
pub fn crc8_dvb_s2_update(crc: u8, byte: u8) -> u8 {
    let mut crc = crc ^ byte;
    for _ in 0..8 {
        crc = if crc & 0x80 != 0 {
            (crc << 1) ^ 0xD5
        } else {
            crc << 1
        };
    }
    crc
}

/// CRC-16/CCITT-FALSE: polynomial 0x1021, init 0xFFFF, MSB first, no final XOR.
pub fn crc16_ccitt_false(bytes: &[u8]) -> u16 {
    let mut crc: u16 = 0xFFFF;
    for &b in bytes {
        crc ^= u16::from(b) << 8;
        for _ in 0..8 {
            crc = if crc & 0x8000 != 0 {
                (crc << 1) ^ 0x1021
            } else {
                crc << 1
            };
        }
    }
    crc
}

/// CRC-32 (ISO-HDLC, the Ethernet/zlib one): reflected polynomial 0xEDB88320, init and final
/// XOR 0xFFFFFFFF.
pub fn crc32(bytes: &[u8]) -> u32 {
    let mut crc: u32 = 0xFFFF_FFFF;
    for &b in bytes {
        crc ^= u32::from(b);
        for _ in 0..8 {
            crc = if crc & 1 != 0 {
                (crc >> 1) ^ 0xEDB8_8320
            } else {
                crc >> 1
            };
        }
    }
    !crc
}
