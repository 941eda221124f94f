//! Bounds-checked little-endian reading of a byte slice. Every link is little-endian.
//!
//! A [`Reader`] never panics: each read returns `None` when the slice is too short, and the
//! caller turns that into its own error with context (which field, how many bytes).

/// A cursor over a byte slice.
#[derive(Debug, Clone)]
pub struct Reader<'a> {
    bytes: &'a [u8],
    pos: usize,
}

impl<'a> Reader<'a> {
    pub fn new(bytes: &'a [u8]) -> Self {
        Reader { bytes, pos: 0 }
    }

    /// Bytes read so far.
    pub fn position(&self) -> usize {
        self.pos
    }

    /// Bytes left.
    pub fn remaining(&self) -> usize {
        self.bytes.len() - self.pos
    }

    /// The next `n` bytes, or `None` (and nothing consumed) if fewer are left.
    pub fn take(&mut self, n: usize) -> Option<&'a [u8]> {
        if n > self.remaining() {
            return None;
        }
        let out = &self.bytes[self.pos..self.pos + n];
        self.pos += n;
        Some(out)
    }

    fn array<const N: usize>(&mut self) -> Option<[u8; N]> {
        self.take(N)?.try_into().ok()
    }

    pub fn u8(&mut self) -> Option<u8> {
        self.array::<1>().map(|b| b[0])
    }

    pub fn u16(&mut self) -> Option<u16> {
        self.array().map(u16::from_le_bytes)
    }

    pub fn i16(&mut self) -> Option<i16> {
        self.array().map(i16::from_le_bytes)
    }

    pub fn u32(&mut self) -> Option<u32> {
        self.array().map(u32::from_le_bytes)
    }

    pub fn i32(&mut self) -> Option<i32> {
        self.array().map(i32::from_le_bytes)
    }

    pub fn f32(&mut self) -> Option<f32> {
        self.array().map(f32::from_le_bytes)
    }

    pub fn f64(&mut self) -> Option<f64> {
        self.array().map(f64::from_le_bytes)
    }

    /// A NUL-terminated string: the bytes before the NUL, consuming the NUL too. `None` if no NUL
    /// is left in the slice.
    pub fn cstr(&mut self) -> Option<&'a [u8]> {
        let rest = &self.bytes[self.pos..];
        let len = rest.iter().position(|&b| b == 0)?;
        self.pos += len + 1;
        Some(&rest[..len])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `position` and `remaining` follow every read, a refused read consumes nothing, and the
    /// fields are little-endian.
    #[test]
    fn position_follows_each_read_and_a_short_read_consumes_nothing() {
        let bytes = [1, 0x34, 0x12, 0x78, 0x56, 0x34, 0x12, b'h', b'i', 0, 9];
        let mut r = Reader::new(&bytes);
        assert_eq!((r.position(), r.remaining()), (0, 11));
        assert_eq!(r.u8(), Some(1));
        assert_eq!(r.position(), 1);
        assert_eq!(r.u16(), Some(0x1234));
        assert_eq!(r.position(), 3);
        assert_eq!(r.u32(), Some(0x1234_5678));
        assert_eq!(r.position(), 7);
        assert_eq!(r.cstr(), Some(&b"hi"[..]));
        assert_eq!((r.position(), r.remaining()), (10, 1));
        assert_eq!(r.u16(), None);
        assert_eq!(r.cstr(), None);
        assert_eq!(r.position(), 10);
        assert_eq!(r.take(1), Some(&[9][..]));
        assert_eq!((r.position(), r.remaining()), (11, 0));
    }
}
