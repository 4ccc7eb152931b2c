//! Waiting for a message by polling, before a process blocks.
//!
//! Waking a blocked process costs far more (measured: 12 to over 100 us here) than a
//! message, so a process that expects its next message within microseconds polls first.
//! The group runs three processes on two cores, so a poller gives its core away between
//! polls (`sched_yield`): a process the group woke never waits behind a poller for the
//! scheduler's time slice (measured: without the yield, 1 % of back-to-back queries took
//! 1 to 2 ms instead of 30 us).

use std::time::{Duration, Instant};

/// Polls `ready` until it says yes (true) or `patience` has passed (false).
pub fn poll_for<E>(
    patience: Duration,
    mut ready: impl FnMut() -> Result<bool, E>,
) -> Result<bool, E> {
    let until = Instant::now() + patience;
    loop {
        if ready()? {
            return Ok(true);
        }
        if Instant::now() >= until {
            return Ok(false);
        }
        std::thread::yield_now();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stops_when_ready_or_out_of_patience() {
        let mut polls = 0;
        let ready = poll_for(Duration::from_secs(5), || -> Result<bool, ()> {
            polls += 1;
            Ok(polls == 3)
        });
        assert_eq!((ready, polls), (Ok(true), 3));
        let started = Instant::now();
        assert_eq!(
            poll_for(Duration::from_millis(5), || -> Result<bool, ()> {
                Ok(false)
            }),
            Ok(false)
        );
        assert!(started.elapsed() >= Duration::from_millis(5));
        assert_eq!(
            poll_for(Duration::from_secs(5), || Err::<bool, _>("broken")),
            Err("broken")
        );
    }
}
