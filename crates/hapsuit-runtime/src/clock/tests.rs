use super::*;
use std::thread;

#[test]
fn stepped_sleeper_wakes_exactly_when_time_reaches_its_deadline() {
    let clock = Clock::stepped(0);
    let sleeper = {
        let clock = clock.clone();
        thread::spawn(move || {
            clock.sleep_until_us(1000).unwrap();
            clock.now_us()
        })
    };
    clock.advance_us(500).unwrap();
    clock.advance_us(499).unwrap();
    clock.advance_us(1).unwrap();
    // The sleeper cannot have returned at 999: it saw the time at or past 1000, which is
    // where the clock stays.
    assert_eq!(sleeper.join().unwrap(), 1000);
}

#[test]
fn stepped_clock_never_goes_back() {
    let clock = Clock::stepped(50);
    assert_eq!(clock.set_us(70), Ok(70));
    assert_eq!(
        clock.set_us(60),
        Err(ClockError::Backwards {
            requested_us: 60,
            now_us: 70
        })
    );
    assert_eq!(clock.now_us(), 70);
    assert_eq!(clock.to_real(1_000_000), Duration::ZERO);
    // Sleeping to a time already passed returns at once.
    assert_eq!(clock.sleep_until_us(10), Ok(()));
}

#[test]
fn stop_wakes_every_sleeper() {
    let clock = Clock::stepped(0);
    let sleepers: Vec<_> = (0..3)
        .map(|_| {
            let clock = clock.clone();
            thread::spawn(move || clock.sleep_until_us(i64::MAX))
        })
        .collect();
    clock.stop();
    for s in sleepers {
        assert_eq!(s.join().unwrap(), Err(ClockStopped));
    }
    assert!(clock.is_stopped());
    assert_eq!(clock.sleep_us(0), Err(ClockStopped));
}

#[test]
fn scaled_clock_runs_scale_times_faster_than_real_time() {
    let clock = Clock::scaled(10.0).unwrap();
    assert_eq!(clock.scale(), Some(10.0));
    let real_before = Instant::now();
    let before_us = clock.now_us();
    clock.sleep_us(100_000).unwrap(); // 0.1 pipeline s = 10 ms real
    let after_us = clock.now_us();
    let real_us = real_before.elapsed().as_nanos() as f64 / 1000.0;
    // Never wakes early, and the pipeline time passed is 10× the real time that passed (up to
    // the 1 µs truncation of each reading).
    assert!(after_us - before_us >= 100_000);
    let passed = (after_us - before_us) as f64;
    assert!(passed <= 10.0 * real_us + 1.0, "{passed} vs 10 × {real_us}");
    assert_eq!(clock.to_real(100_000), Duration::from_millis(10));
}

#[test]
fn real_clock_starts_at_unix_time_and_cannot_be_stepped() {
    let unix_before = unix_now_us();
    let clock = Clock::real();
    assert!(clock.now_us() >= unix_before);
    assert_eq!(
        clock.advance_us(1),
        Err(ClockError::NotStepped("in real time"))
    );
    assert!(matches!(Clock::scaled(0.0), Err(ClockError::BadScale(_))));
    assert!(matches!(
        Clock::scaled(f64::NAN),
        Err(ClockError::BadScale(_))
    ));
}

#[test]
fn a_stopwatch_on_a_stepped_clock_measures_what_the_clock_is_moved() {
    let clock = Clock::stepped(5_000);
    let watch = Stopwatch::on(clock.clone());
    let start = watch.now_ns();
    assert_eq!(watch.us_since(start), 0);
    clock.advance_us(37).unwrap();
    assert_eq!(watch.us_since(start), 37);
    let real = Stopwatch::monotonic();
    let t0 = real.now_ns();
    assert!(real.now_ns() >= t0 && real.us_since(t0) >= 0);
}
