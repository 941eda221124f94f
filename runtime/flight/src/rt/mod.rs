//! Real-time pieces of the flight runtime (thesis §10.3): fixed-rate loop timing, latency
//! histograms, real-time scheduling and the latest-value exchange between threads.
//!
//! §10.3 runs three asynchronous threads: motion capture at 120 Hz (§10.3.1), the arm link at
//! 200 Hz (§10.3.2) and the main thread at the IMU rate of 340 Hz (§10.3.3), which "reads the
//! latest available" samples of the other two; "it is paramount that this entire process
//! happens with minimal latency".
//!
//! - [`clock`]: CLOCK_MONOTONIC in nanoseconds, absolute sleeps.
//! - [`timer`]: [`RateTimer`], absolute deadlines with sleep-then-spin, miss counting.
//! - [`histogram`]: [`LatencyHistogram`], fixed log-spaced buckets, percentiles, CSV.
//! - [`realtime`]: SCHED_FIFO and mlockall, reporting what was granted.
//! - [`mod@latest`]: a single-writer multi-reader seqlock for the newest sensor sample.
//! - [`measure`]: [`measure_loop`], the loop-lateness benchmark of `aerovdc bench --loop`.
//! - [`alloc_count`]: counting allocations of the real-time threads.

pub mod alloc_count;
pub mod clock;
pub mod histogram;
pub mod latest;
pub mod measure;
pub mod realtime;
pub mod timer;

pub use histogram::{LatencyHistogram, LatencySummary};
pub use latest::{latest, LatestReader, LatestWriter, Sample};
pub use measure::{measure_loop, LoopReport};
pub use realtime::{apply_realtime, Outcome, RealtimeReport, RealtimeRequest};
pub use timer::{RateTimer, Tick, TimerError, DEFAULT_SPIN_MARGIN_US};
