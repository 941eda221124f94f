//! Fault injection for the tests (`aerovdc hil --corrupt-rate P`): random bit flips and bursts
//! of garbage bytes on every link, in both directions. Each serial read or write is corrupted
//! with probability P (one random bit flipped) and each write is preceded, with probability P,
//! by 1–4 random bytes. Everything injected is counted, so the tests can check that every
//! corruption was rejected by a checksum and counted by the receiver.

use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use serde::Serialize;
use std::io::{self, Read, Write};

/// What was injected.
#[derive(Clone, Copy, Debug, Default, Serialize, PartialEq, Eq)]
pub struct Injected {
    pub bits_flipped_in: u64,
    pub bits_flipped_out: u64,
    pub garbage_bytes_out: u64,
}

/// A random source of faults at rate `p`.
#[derive(Clone, Debug)]
pub struct Corrupter {
    p: f64,
    rng: StdRng,
    pub injected: Injected,
}

impl Corrupter {
    pub fn new(p: f64, seed: u64) -> Self {
        Corrupter {
            p: if p.is_finite() {
                p.clamp(0.0, 1.0)
            } else {
                0.0
            },
            rng: StdRng::seed_from_u64(seed),
            injected: Injected::default(),
        }
    }

    fn hit(&mut self) -> bool {
        self.p > 0.0 && self.rng.random::<f64>() < self.p
    }

    /// Flips one random bit of `bytes` with probability p; true when it did.
    pub fn flip(&mut self, bytes: &mut [u8]) -> bool {
        if bytes.is_empty() || !self.hit() {
            return false;
        }
        let i = self.rng.random_range(0..bytes.len());
        bytes[i] ^= 1 << self.rng.random_range(0..8);
        true
    }

    /// With probability p, 1–4 random bytes.
    pub fn garbage(&mut self) -> Vec<u8> {
        if !self.hit() {
            return Vec::new();
        }
        let n = self.rng.random_range(1..=4);
        (0..n).map(|_| self.rng.random::<u8>()).collect()
    }
}

/// A byte stream with the corrupter on both directions.
pub struct CorruptIo<T> {
    pub inner: T,
    pub corrupter: Corrupter,
}

impl<T: Read> Read for CorruptIo<T> {
    fn read(&mut self, buf: &mut [u8]) -> io::Result<usize> {
        let n = self.inner.read(buf)?;
        if self.corrupter.flip(&mut buf[..n]) {
            self.corrupter.injected.bits_flipped_in += 1;
        }
        Ok(n)
    }
}

impl<T: Write> Write for CorruptIo<T> {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        let garbage = self.corrupter.garbage();
        if !garbage.is_empty() && self.inner.write(&garbage).is_ok() {
            self.corrupter.injected.garbage_bytes_out += garbage.len() as u64;
        }
        let mut copy = buf.to_vec();
        if self.corrupter.flip(&mut copy) {
            self.corrupter.injected.bits_flipped_out += 1;
        }
        self.inner.write(&copy)
    }

    fn flush(&mut self) -> io::Result<()> {
        self.inner.flush()
    }
}
