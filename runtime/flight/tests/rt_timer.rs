//! Tests of `aerovdc_flight::rt`: the fixed-rate timer's structure (counts, deadlines, miss
//! counting on a deliberate overrun), the latency histogram on synthetic data, the real-time
//! setup report and the latest-value exchange across threads.
//!
//! Timings are never asserted tightly (shared CI machine): a test checks what the timer
//! counted and scheduled, with generous margins on sleeps. Lateness numbers belong to
//! `aerovdc bench --loop`.

use aerovdc_flight::rt::clock::now_ns;
use aerovdc_flight::rt::{
    apply_realtime, latest, measure_loop, LatencyHistogram, Outcome, RateTimer, RealtimeRequest,
    TimerError,
};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::thread;
use std::time::Duration;

// ---------------------------------------------------------------- allocation counting

#[path = "common/counting_alloc.rs"]
mod counting_alloc;
use counting_alloc::allocations_in;

// ---------------------------------------------------------------- timer

#[test]
fn deadlines_are_absolute_and_monotonic() {
    let mut timer = RateTimer::new(1000.0)
        .unwrap()
        .with_spin_margin_us(50.0)
        .unwrap();
    let period = timer.period_ns();
    assert_eq!(period, 1_000_000);
    let first = timer.wait();
    assert_eq!(first.cycle, 0);
    let mut previous = first;
    for _ in 0..40 {
        let tick = timer.wait();
        assert!(tick.start_ns >= tick.deadline_ns);
        assert_eq!(tick.lateness_ns, tick.start_ns - tick.deadline_ns);
        // On schedule: the next deadline; after a miss, a whole number of periods later.
        let steps = tick.cycle - previous.cycle;
        assert_eq!(steps, tick.skipped + 1);
        assert_eq!(tick.deadline_ns - previous.deadline_ns, steps * period);
        previous = tick;
    }
    assert_eq!(timer.cycles(), 41);
    assert_eq!(timer.lateness().count(), 41);
    assert_eq!(previous.cycle, 40 + timer.skipped());
}

#[test]
fn an_overrun_is_a_miss_and_skips_to_the_next_future_deadline() {
    let mut timer = RateTimer::new(500.0).unwrap(); // 2 ms
    let period = timer.period_ns();
    let before = timer.wait();
    thread::sleep(Duration::from_millis(9)); // > 4 periods of work
    let work_end = now_ns();
    let tick = timer.wait();
    assert!(timer.misses() >= 1);
    assert!(tick.skipped >= 4, "skipped {}", tick.skipped);
    assert_eq!(timer.skipped(), tick.skipped);
    assert!(
        tick.deadline_ns > work_end,
        "no catch-up burst: the deadline is in the future"
    );
    assert!(tick.deadline_ns - work_end <= period);
    assert_eq!(tick.cycle, before.cycle + tick.skipped + 1);
    assert_eq!(
        tick.deadline_ns - before.deadline_ns,
        (tick.skipped + 1) * period
    );
    // Back on schedule afterwards.
    let next = timer.wait();
    assert_eq!(next.deadline_ns, tick.deadline_ns + period);
}

#[test]
fn late_by_less_than_a_period_is_not_a_miss() {
    let mut timer = RateTimer::new(20.0).unwrap(); // 50 ms
    let period = timer.period_ns();
    let before = timer.wait();
    thread::sleep(Duration::from_millis(60)); // 10 ms past the next deadline
    let tick = timer.wait();
    if timer.misses() == 0 {
        assert_eq!(tick.skipped, 0);
        assert_eq!(tick.deadline_ns, before.deadline_ns + period);
        assert!(tick.lateness_ns >= 10_000_000, "ran at once, late");
    } else {
        // The sleep overshot by a whole period on a very busy machine: then it is a miss.
        assert!(now_ns() - before.deadline_ns > 2 * period);
    }
}

#[test]
fn reset_restarts_the_schedule() {
    let mut timer = RateTimer::new(2000.0).unwrap();
    for _ in 0..5 {
        timer.wait();
    }
    timer.reset();
    assert_eq!(
        (timer.cycles(), timer.misses(), timer.lateness().count()),
        (0, 0, 0)
    );
    let t0 = now_ns();
    let tick = timer.wait();
    assert_eq!(tick.cycle, 0);
    assert!(tick.deadline_ns >= t0 + timer.period_ns());
}

#[test]
fn bad_rates_and_margins_are_errors() {
    for rate in [0.0, -340.0, f64::NAN, f64::INFINITY, 1e9] {
        assert!(matches!(RateTimer::new(rate), Err(TimerError::BadRate(_))));
    }
    let timer = RateTimer::new(340.0).unwrap();
    assert_eq!(timer.period_ns(), 2_941_176);
    assert_eq!(timer.spin_margin_ns(), 100_000);
    for margin in [-1.0, f64::NAN, 3000.0] {
        assert!(matches!(
            timer.clone().with_spin_margin_us(margin),
            Err(TimerError::BadSpinMargin { .. })
        ));
    }
    assert!(measure_loop(f64::NAN, 10, 0.0).is_err());
}

#[test]
fn measure_loop_reports_ordered_percentiles() {
    let report = measure_loop(1000.0, 30, 50.0).unwrap();
    assert_eq!(report.cycles, 30);
    assert_eq!(report.histogram.count(), 30);
    let p = [
        report.p50_us,
        report.p90_us,
        report.p99_us,
        report.p999_us,
        report.max_us,
    ];
    assert!(p.windows(2).all(|w| w[0] <= w[1]), "{p:?}");
    assert!(p.iter().all(|x| x.is_finite() && *x >= 0.0));
    assert!(report.to_string().contains("p99.9"));
}

// ---------------------------------------------------------------- histogram

#[test]
fn histogram_percentiles_on_synthetic_data() {
    let mut h = LatencyHistogram::new();
    assert_eq!(h.percentile_ns(0.5), 0);
    assert_eq!(h.summary().count, 0);
    // 1 µs .. 10 ms in 1 µs steps, shuffled order does not matter.
    for k in (1..=10_000u64).rev() {
        h.record(k * 1000);
    }
    let s = h.summary();
    assert_eq!(s.count, 10_000);
    assert_eq!((s.min_ns, s.max_ns), (1000, 10_000_000));
    assert!((s.mean_ns - 5_000_500.0).abs() < 1e-6);
    // Upper bounds within one bucket (≤ 12.5 %) of the exact quantiles.
    for (got, exact) in [
        (s.p50_ns, 5_000_000.0),
        (s.p90_ns, 9_000_000.0),
        (s.p99_ns, 9_900_000.0),
        (s.p999_ns, 9_990_000.0),
    ] {
        let got = got as f64;
        assert!(got >= exact && got <= exact * 1.125, "{got} vs {exact}");
    }
    assert_eq!(h.percentile_ns(1.0), 10_000_000);
    assert!((1000..=1125).contains(&h.percentile_ns(0.0)));
    assert_eq!(h.percentile_ns(f64::NAN), 10_000_000);

    // Small values are exact, huge ones land in the overflow bucket with an exact max.
    let mut small = LatencyHistogram::new();
    for v in [3, 3, 3, 7] {
        small.record(v);
    }
    assert_eq!(small.percentile_ns(0.5), 3);
    assert_eq!(small.percentile_ns(1.0), 7);
    small.record(5_000_000_000);
    assert_eq!(small.max_ns(), 5_000_000_000);
    assert_eq!(small.percentile_ns(1.0), 5_000_000_000);

    let mut merged = h.clone();
    merged.merge(&small);
    assert_eq!(merged.count(), 10_005);
    assert_eq!(merged.min_ns(), 3);
}

#[test]
fn histogram_csv_has_every_count() {
    let mut h = LatencyHistogram::new();
    for k in 0..1000u64 {
        h.record(k * k * 37);
    }
    let path = std::env::temp_dir().join(format!("aerovdc-hist-{}.csv", std::process::id()));
    h.write_csv(&path).unwrap();
    let text = std::fs::read_to_string(&path).unwrap();
    std::fs::remove_file(&path).ok();
    let mut lines = text.lines();
    assert!(lines.next().unwrap().starts_with("# count=1000"));
    assert_eq!(lines.next().unwrap(), "lower_ns,upper_ns,count");
    let mut total = 0;
    let mut last_upper = 0;
    for line in lines {
        let f: Vec<u64> = line.split(',').map(|x| x.parse().unwrap()).collect();
        assert!(f[0] >= last_upper && f[1] > f[0]);
        last_upper = f[1];
        total += f[2];
    }
    assert_eq!(total, 1000);
}

// ---------------------------------------------------------------- real-time setup

#[test]
fn realtime_setup_reports_instead_of_failing() {
    let nothing = apply_realtime(&RealtimeRequest::default());
    assert_eq!(nothing.scheduling, Outcome::NotRequested);
    assert_eq!(nothing.memory_lock, Outcome::NotRequested);
    assert_eq!(nothing.timer_slack, Outcome::NotRequested);
    let out_of_range = apply_realtime(&RealtimeRequest {
        fifo_priority: Some(1000),
        ..RealtimeRequest::default()
    });
    assert!(matches!(out_of_range.scheduling, Outcome::Denied(_)));
    // In a throw-away thread: granted with privileges, denied (EPERM) without.
    let report = thread::spawn(|| {
        apply_realtime(&RealtimeRequest {
            fifo_priority: Some(1),
            lock_memory: false,
            timer_slack_ns: Some(1),
        })
    })
    .join()
    .unwrap();
    assert_ne!(report.scheduling, Outcome::NotRequested);
    assert_eq!(report.timer_slack, Outcome::Granted, "no privilege needed");
    assert!(report.to_string().contains("SCHED_FIFO priority 1"));
}

// ---------------------------------------------------------------- latest value

#[derive(Clone, Copy, Debug, PartialEq)]
struct Mocap {
    sequence: u64,
    position: [u64; 6],
    check: u64,
}

impl Mocap {
    fn new(sequence: u64) -> Self {
        Mocap {
            sequence,
            position: [sequence; 6],
            check: !sequence,
        }
    }
    fn consistent(&self) -> bool {
        self.position.iter().all(|&p| p == self.sequence) && self.check == !self.sequence
    }
}

#[test]
fn latest_value_basics() {
    let (mut writer, mut reader) = latest::<Mocap>();
    assert_eq!(reader.read(), None);
    assert_eq!(writer.publish_at(Mocap::new(1), 1_000), 1);
    let s = reader.read().unwrap();
    assert_eq!(
        (s.value, s.timestamp_ns, s.sequence),
        (Mocap::new(1), 1_000, 1)
    );
    assert_eq!(s.age_ns(1_500), 500);
    assert_eq!(s.age_ns(10), 0);
    writer.publish(Mocap::new(2));
    let mut second = writer.reader();
    let s2 = second.read().unwrap();
    assert_eq!(s2.sequence, 2);
    assert!(s2.age_ns(now_ns()) < 1_000_000_000);
    assert_eq!(reader.published(), 2);
}

#[test]
fn latest_value_is_never_torn_across_threads() {
    const N: u64 = 200_000;
    let (mut writer, reader) = latest::<Mocap>();
    let done = Arc::new(AtomicBool::new(false));
    let readers: Vec<_> = (0..3)
        .map(|_| {
            let mut reader = reader.clone();
            let done = done.clone();
            thread::spawn(move || {
                let mut reads = 0u64;
                let mut last = 0;
                loop {
                    let finished = done.load(Ordering::Acquire);
                    if let Some(s) = reader.read() {
                        assert!(s.value.consistent(), "torn read {:?}", s.value);
                        assert_eq!(s.value.sequence, s.sequence);
                        assert!(s.sequence >= last, "went back in time");
                        last = s.sequence;
                        reads += 1;
                    }
                    if finished {
                        return (reads, last);
                    }
                }
            })
        })
        .collect();
    for k in 1..=N {
        let seq = writer.publish(Mocap::new(k));
        assert_eq!(seq, k);
    }
    done.store(true, Ordering::Release);
    for r in readers {
        let (reads, last) = r.join().unwrap();
        assert!(reads > 0);
        assert_eq!(last, N, "the final value is seen after the writer is done");
    }
}

#[test]
fn per_cycle_paths_do_not_allocate() {
    let counted = allocations_in(|| {
        std::hint::black_box(vec![1u8; 8]);
    });
    assert_eq!(counted, 1, "the counter works");
    let mut timer = RateTimer::new(5000.0).unwrap();
    let (mut writer, mut reader) = latest::<Mocap>();
    let mut histogram = LatencyHistogram::new();
    let n = allocations_in(|| {
        for k in 0..20 {
            let tick = timer.wait();
            writer.publish(Mocap::new(k));
            let sample = reader.read().unwrap();
            histogram.record(sample.age_ns(tick.start_ns));
            std::hint::black_box(histogram.percentile_ns(0.99));
        }
    });
    assert_eq!(n, 0, "heap allocations in wait / publish / read / record");
}
