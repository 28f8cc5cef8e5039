//! The monotonic clock both processes share (`CLOCK_MONOTONIC`), absolute sleeps on it, and
//! real-time scheduling for the 1 kHz loops.

use crate::error::HwError;

/// Nanoseconds on `CLOCK_MONOTONIC`: the same clock in every process of the machine, so
/// timestamps in messages compare across processes.
pub fn now_ns() -> u64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: `ts` is a valid timespec to write into; CLOCK_MONOTONIC always exists on Linux.
    unsafe { libc::clock_gettime(libc::CLOCK_MONOTONIC, &mut ts) };
    ts.tv_sec as u64 * 1_000_000_000 + ts.tv_nsec as u64
}

/// Sleeps until `deadline_ns` on `CLOCK_MONOTONIC` (an absolute sleep: no drift).
pub fn sleep_until(deadline_ns: u64) {
    let ts = libc::timespec {
        tv_sec: (deadline_ns / 1_000_000_000) as libc::time_t,
        tv_nsec: (deadline_ns % 1_000_000_000) as libc::c_long,
    };
    // SAFETY: `ts` is a valid timespec; a signal only ends the sleep early, which the caller's
    // loop tolerates.
    unsafe {
        libc::clock_nanosleep(
            libc::CLOCK_MONOTONIC,
            libc::TIMER_ABSTIME,
            &ts,
            std::ptr::null_mut(),
        )
    };
}

/// Runs the calling thread under `SCHED_FIFO` at `priority` (1–99) with its memory locked, as
/// a 1 kHz control loop should run; an error says why the system refused.
pub fn make_realtime(priority: i32) -> Result<(), HwError> {
    if !(1..=99).contains(&priority) {
        return Err(HwError::Config(format!(
            "real-time priority {priority} outside 1–99"
        )));
    }
    let param = libc::sched_param {
        sched_priority: priority,
    };
    // SAFETY: plain system calls on the calling thread with a valid parameter struct.
    let rc = unsafe { libc::sched_setscheduler(0, libc::SCHED_FIFO, &param) };
    if rc != 0 {
        return Err(HwError::Config(format!(
            "SCHED_FIFO priority {priority} refused: {} (needs CAP_SYS_NICE or an rtprio limit)",
            std::io::Error::last_os_error()
        )));
    }
    // SAFETY: as above; locking fails only for lack of privilege or memory.
    let rc = unsafe { libc::mlockall(libc::MCL_CURRENT | libc::MCL_FUTURE) };
    if rc != 0 {
        return Err(HwError::Config(format!(
            "mlockall refused: {}",
            std::io::Error::last_os_error()
        )));
    }
    Ok(())
}

/// Lets the calling thread's sleeps end within a microsecond of their deadline (Linux
/// rounds a normal thread's sleeps up by 50 µs of "timer slack" to batch wake-ups).
pub fn tighten_timer_slack() {
    // SAFETY: PR_SET_TIMERSLACK takes one integer argument and only affects this thread.
    unsafe { libc::prctl(libc::PR_SET_TIMERSLACK, 1000 as libc::c_ulong) };
}
