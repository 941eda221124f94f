//! The latency of a sensor: a fixed-capacity ring buffer of timestamped samples, released
//! `latency` seconds after they were taken. It allocates once, at construction.

use aerovdc_core::error::SimError;

/// Tolerance of time comparisons (s): a sample is due when `time + latency ≤ now + TIME_EPS`.
pub const TIME_EPS: f64 = 1e-9;

/// One measurement: acquisition time, sequence number (0, 1, … per sensor) and value.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample<T> {
    pub time: f64,
    pub seq: u64,
    pub value: T,
}

/// Samples in flight between a sensor and its reader.
#[derive(Clone, Debug)]
pub struct DelayLine<T> {
    latency: f64,
    slots: Vec<Option<Sample<T>>>,
    head: usize,
    len: usize,
    delivered: Option<Sample<T>>,
    dropped: u64,
}

impl<T: Copy> DelayLine<T> {
    /// A line holding up to `capacity` samples in flight (≥ 1).
    pub fn new(latency: f64, capacity: usize) -> Result<Self, SimError> {
        if !(latency.is_finite() && latency >= 0.0) || capacity == 0 {
            return Err(SimError::BadConfig(format!(
                "latency {latency} s must be finite and ≥ 0, capacity {capacity} ≥ 1"
            )));
        }
        Ok(DelayLine {
            latency,
            slots: vec![None; capacity],
            head: 0,
            len: 0,
            delivered: None,
            dropped: 0,
        })
    }

    /// The capacity a sensor at `rate_hz` with this latency needs.
    pub fn capacity_for(latency: f64, rate_hz: f64) -> usize {
        let n = (latency * rate_hz).ceil();
        if n.is_finite() && n >= 0.0 {
            n as usize + 2
        } else {
            2
        }
    }

    pub fn latency(&self) -> f64 {
        self.latency
    }

    /// Samples lost because the line was full (0 with [`Self::capacity_for`]).
    pub fn dropped(&self) -> u64 {
        self.dropped
    }

    /// Enqueues a new sample (the oldest in flight is dropped when full).
    pub fn push(&mut self, sample: Sample<T>) {
        let cap = self.slots.len();
        if self.len == cap {
            self.head = (self.head + 1) % cap;
            self.len -= 1;
            self.dropped += 1;
        }
        self.slots[(self.head + self.len) % cap] = Some(sample);
        self.len += 1;
    }

    /// Delivers every sample that is due at `now`; returns the newest delivered one.
    pub fn release(&mut self, now: f64) -> Option<&Sample<T>> {
        let cap = self.slots.len();
        while self.len > 0 {
            match self.slots[self.head] {
                Some(s) if s.time + self.latency <= now + TIME_EPS => {
                    self.delivered = Some(s);
                    self.slots[self.head] = None;
                    self.head = (self.head + 1) % cap;
                    self.len -= 1;
                }
                _ => break,
            }
        }
        self.delivered.as_ref()
    }

    /// The newest delivered sample.
    pub fn latest(&self) -> Option<&Sample<T>> {
        self.delivered.as_ref()
    }
}
