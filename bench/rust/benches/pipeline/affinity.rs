//! Pinning a thread to one core (Linux `sched_setaffinity`), so that "one core" in the capacity
//! figure means one core, and the load generator and the simulated suit run beside the pipeline
//! instead of on its core.

use std::mem::{size_of, zeroed};

/// The cores this thread may run on now (every core if the set cannot be read).
pub fn allowed_cores() -> Vec<usize> {
    // SAFETY: cpu_set_t is plain bits; sched_getaffinity writes at most its size.
    unsafe {
        let mut set: libc::cpu_set_t = zeroed();
        if libc::sched_getaffinity(0, size_of::<libc::cpu_set_t>(), &mut set) != 0 {
            return (0..std::thread::available_parallelism().map_or(1, |n| n.get())).collect();
        }
        (0..libc::CPU_SETSIZE as usize).filter(|&c| libc::CPU_ISSET(c, &set)).collect()
    }
}

/// Pins the calling thread to the cores given; false if the OS refused.
pub fn pin_current_thread(cores: &[usize]) -> bool {
    // SAFETY: as above; pid 0 is the calling thread.
    unsafe {
        let mut set: libc::cpu_set_t = zeroed();
        for &c in cores {
            libc::CPU_SET(c, &mut set);
        }
        libc::sched_setaffinity(0, size_of::<libc::cpu_set_t>(), &set) == 0
    }
}
