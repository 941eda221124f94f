//! The resynchronising frame scanner shared by the serial links (MSP §10.3.3, arm MCU §10.3.2).
//!
//! A serial line delivers bytes, not frames: a read may end mid-frame, the link may start
//! mid-frame, and noise may corrupt any byte. [`StreamParser`] buffers the bytes and asks the
//! protocol ([`Framing::scan`]) what the front of the buffer holds:
//!
//! - **garbage** — the first byte cannot start a frame: drop it;
//! - **need more** — a frame may start here: wait for exactly the bytes needed to decide;
//! - **reject** — a frame starts here but is invalid (bad header, oversize, checksum): drop the
//!   *first byte only* and scan again from the next one, so that a frame hidden behind a
//!   corrupted length field is still found;
//! - **frame** — a valid frame: consume it and hand it out.
//!
//! Nothing is lost silently. [`StreamStats`] counts every byte as received, in a frame, or
//! discarded, and every reject by reason; at any moment
//! `bytes_received == bytes_in_frames + bytes_discarded + buffered()`.
//!
//! The buffer never holds more than the protocol asked for: one maximal frame. Bytes are pulled
//! from the caller's slice only as the scan needs them.

/// Why a candidate frame was rejected.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RejectKind {
    /// Start byte found, but the bytes after it are not a valid header.
    BadHeader,
    /// The header declares a payload above the configured maximum.
    Oversize,
    /// The checksum does not match.
    Checksum,
}

/// What a protocol finds at the front of the buffer (see the module doc).
#[derive(Debug)]
pub enum Scan<F, E> {
    /// The first byte cannot begin a frame.
    Garbage,
    /// Undecided until the buffer holds at least this many bytes in all.
    NeedMore(usize),
    /// A frame begins here but is invalid.
    Reject(E, RejectKind),
    /// A valid frame occupying the first `len` bytes.
    Frame(F, usize),
}

/// A byte-stream protocol: how to recognise a frame, and how to write one.
pub trait Framing {
    type Frame;
    type Error;

    /// Examines `bytes` (never empty), which start at a possible frame. `NeedMore(n)` must ask for
    /// `n > bytes.len()` and no more than one maximal frame; `Frame(_, len)` must have
    /// `1 <= len <= bytes.len()`.
    fn scan(&self, bytes: &[u8]) -> Scan<Self::Frame, Self::Error>;

    /// Appends the wire form of `frame` to `out`.
    fn encode(&self, frame: &Self::Frame, out: &mut Vec<u8>) -> Result<(), Self::Error>;
}

/// Counters of a [`StreamParser`]; see the module doc for the invariant they keep.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct StreamStats {
    /// Bytes taken from the input.
    pub bytes_received: u64,
    /// Bytes of valid frames handed out.
    pub bytes_in_frames: u64,
    /// Bytes dropped: garbage between frames and the start bytes of rejected candidates.
    pub bytes_discarded: u64,
    /// Valid frames handed out.
    pub frames: u64,
    /// Candidates rejected for a bad header.
    pub bad_header: u64,
    /// Candidates rejected for declaring too large a payload.
    pub oversize: u64,
    /// Candidates rejected for a checksum mismatch.
    pub checksum: u64,
}

impl StreamStats {
    /// All rejected candidates.
    pub fn rejected(&self) -> u64 {
        self.bad_header + self.oversize + self.checksum
    }

    fn count(&mut self, kind: RejectKind) {
        match kind {
            RejectKind::BadHeader => self.bad_header += 1,
            RejectKind::Oversize => self.oversize += 1,
            RejectKind::Checksum => self.checksum += 1,
        }
    }
}

/// Compaction threshold: consumed bytes are moved out of the buffer once this many pile up.
const COMPACT_AT: usize = 4096;

/// A streaming parser for one protocol; see the module doc.
#[derive(Debug, Clone)]
pub struct StreamParser<P> {
    framing: P,
    buf: Vec<u8>,
    /// Start of the unconsumed bytes in `buf`.
    start: usize,
    stats: StreamStats,
}

impl<P: Framing + Default> Default for StreamParser<P> {
    fn default() -> Self {
        StreamParser::new(P::default())
    }
}

impl<P: Framing> StreamParser<P> {
    pub fn new(framing: P) -> Self {
        StreamParser {
            framing,
            buf: Vec::new(),
            start: 0,
            stats: StreamStats::default(),
        }
    }

    /// The protocol (and its limits).
    pub fn framing(&self) -> &P {
        &self.framing
    }

    pub fn stats(&self) -> StreamStats {
        self.stats
    }

    /// Bytes held for an incomplete candidate frame.
    pub fn buffered(&self) -> usize {
        self.buf.len() - self.start
    }

    /// Drops a held incomplete frame (counting its bytes as discarded), e.g. after a link timeout.
    pub fn reset(&mut self) {
        self.stats.bytes_discarded += self.buffered() as u64;
        self.buf.clear();
        self.start = 0;
    }

    /// Feeds `input` and iterates over the frames and rejects it completes. Bytes of an incomplete
    /// frame stay buffered for the next call. Dropping the iterator early leaves the rest of
    /// `input` unread (and uncounted).
    pub fn feed<'p, 'i>(&'p mut self, input: &'i [u8]) -> Feed<'p, 'i, P> {
        Feed {
            parser: self,
            input,
        }
    }

    fn next_event(&mut self, input: &mut &[u8]) -> Option<Result<P::Frame, P::Error>> {
        loop {
            let pending = &self.buf[self.start..];
            let scan = if pending.is_empty() {
                Scan::NeedMore(1)
            } else {
                self.framing.scan(pending)
            };
            match scan {
                Scan::NeedMore(total) => {
                    if input.is_empty() {
                        return None;
                    }
                    let want = total.saturating_sub(pending.len()).max(1);
                    let take = want.min(input.len());
                    self.compact();
                    self.buf.extend_from_slice(&input[..take]);
                    *input = &input[take..];
                    self.stats.bytes_received += take as u64;
                }
                Scan::Garbage => {
                    self.start += 1;
                    self.stats.bytes_discarded += 1;
                }
                Scan::Reject(error, kind) => {
                    self.start += 1;
                    self.stats.bytes_discarded += 1;
                    self.stats.count(kind);
                    return Some(Err(error));
                }
                Scan::Frame(frame, len) => {
                    let len = len.max(1).min(pending.len());
                    self.start += len;
                    self.stats.bytes_in_frames += len as u64;
                    self.stats.frames += 1;
                    return Some(Ok(frame));
                }
            }
        }
    }

    fn compact(&mut self) {
        if self.start == self.buf.len() {
            self.buf.clear();
            self.start = 0;
        } else if self.start >= COMPACT_AT {
            self.buf.drain(..self.start);
            self.start = 0;
        }
    }
}

/// The iterator of [`StreamParser::feed`].
pub struct Feed<'p, 'i, P: Framing> {
    parser: &'p mut StreamParser<P>,
    input: &'i [u8],
}

impl<P: Framing> Iterator for Feed<'_, '_, P> {
    type Item = Result<P::Frame, P::Error>;

    fn next(&mut self) -> Option<Self::Item> {
        self.parser.next_event(&mut self.input)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two-byte frames `AA x`; any other first byte is garbage.
    struct Pairs;

    impl Framing for Pairs {
        type Frame = u8;
        type Error = ();
        fn scan(&self, b: &[u8]) -> Scan<u8, ()> {
            match b {
                [0xAA] => Scan::NeedMore(2),
                [0xAA, x, ..] => Scan::Frame(*x, 2),
                _ => Scan::Garbage,
            }
        }
        fn encode(&self, x: &u8, out: &mut Vec<u8>) -> Result<(), ()> {
            out.extend_from_slice(&[0xAA, *x]);
            Ok(())
        }
    }

    /// The buffer holds at most one frame's bytes however long the stream: consumed bytes are
    /// dropped (the module doc's bound), whether the reads end on a frame boundary or inside a
    /// frame. Kills `compact` → `()`.
    #[test]
    fn consumed_bytes_do_not_pile_up_in_the_buffer() {
        let mut wire = Vec::new();
        for i in 0..5000u32 {
            Pairs.encode(&(i as u8), &mut wire).unwrap();
            wire.push(0x00);
        }
        let mut p = StreamParser::new(Pairs);
        let mut got = 0usize;
        for chunk in wire.chunks(7) {
            for f in p.feed(chunk) {
                assert_eq!(f, Ok(got as u8));
                got += 1;
            }
            assert!(p.buf.len() <= 2, "{} bytes held", p.buf.len());
        }
        assert_eq!(got, 5000);
        let s = p.stats();
        assert_eq!(s.bytes_in_frames, 10_000);
        assert_eq!(s.bytes_discarded, 5000);
    }
}
