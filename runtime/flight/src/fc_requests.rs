//! The MSP requests in flight, in the order sent, with their send times: MSP answers every
//! request in order (one port, one command at a time), so a reply belongs to the oldest
//! outstanding request of its command. Telemetry is stamped with that request's send time, so
//! its age (`fly`'s stale-IMU check) includes the time the request waited in the firmware's
//! queue: a flight controller that serves fewer commands than `fly` sends falls behind, the
//! ages grow and the fail-safe trips, where stamping the arrival would hide it.
//!
//! A reply whose request was lost (or whose own reply was) skips the older requests before its
//! match; those count as unanswered. The ring is fixed (no allocation); when full, the oldest
//! entry is dropped and counted.

/// Entries kept.
pub const CAPACITY: usize = 512;

/// The ring of outstanding requests.
#[derive(Clone, Debug)]
pub struct Outstanding {
    ring: [(u16, u64); CAPACITY],
    head: usize,
    len: usize,
    /// Requests skipped by a later reply (lost request or reply).
    pub unanswered: u64,
    /// Entries dropped because the ring was full.
    pub dropped: u64,
}

impl Default for Outstanding {
    fn default() -> Self {
        Outstanding {
            ring: [(0, 0); CAPACITY],
            head: 0,
            len: 0,
            unanswered: 0,
            dropped: 0,
        }
    }
}

impl Outstanding {
    /// A request for `command` sent at `ns`.
    pub fn sent(&mut self, command: u16, ns: u64) {
        if self.len == CAPACITY {
            self.head = (self.head + 1) % CAPACITY;
            self.len -= 1;
            self.dropped += 1;
        }
        self.ring[(self.head + self.len) % CAPACITY] = (command, ns);
        self.len += 1;
    }

    /// A reply (or error reply) to `command`: the send time of its request, or `None` when
    /// no request for it is outstanding (the ring is left as it was).
    pub fn answered(&mut self, command: u16) -> Option<u64> {
        let k = (0..self.len).find(|&k| self.ring[(self.head + k) % CAPACITY].0 == command)?;
        let sent = self.ring[(self.head + k) % CAPACITY].1;
        self.unanswered += k as u64;
        self.head = (self.head + k + 1) % CAPACITY;
        self.len -= k + 1;
        Some(sent)
    }

    /// Requests outstanding.
    pub fn len(&self) -> usize {
        self.len
    }

    pub fn is_empty(&self) -> bool {
        self.len == 0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn replies_match_in_order_and_a_lost_reply_resyncs() {
        let mut o = Outstanding::default();
        for (c, t) in [(214, 1), (108, 2), (102, 3), (214, 4), (108, 5), (102, 6)] {
            o.sent(c, t);
        }
        assert_eq!(o.answered(214), Some(1));
        // The reply to 108 at t = 2 was lost: 102 skips it.
        assert_eq!(o.answered(102), Some(3));
        assert_eq!(o.unanswered, 1);
        assert_eq!(o.answered(108), Some(5));
        assert_eq!(o.unanswered, 2);
        assert_eq!(o.answered(110), None);
        assert_eq!(o.len(), 1);
    }

    #[test]
    fn a_full_ring_drops_the_oldest() {
        let mut o = Outstanding::default();
        for t in 0..(CAPACITY as u64 + 10) {
            o.sent(108, t);
        }
        assert_eq!(o.dropped, 10);
        assert_eq!(o.answered(108), Some(10));
    }
}
