//! Pinning a thread to one core (Linux `sched_setaffinity`), so that "one core" in the capacity
//! figure means one core, and the load generator and the simulated suit run beside the pipeline
//! instead of on its core; and a thread's nice value, so that the machine's other work (builds
//! of other helpers) delays the system under test less.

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

/// Sets the calling thread's nice value (Linux: per thread); false if refused (negative values
/// need the privilege).
pub fn set_thread_nice(nice: i32) -> bool {
    // SAFETY: plain syscalls on the calling thread's id.
    unsafe {
        let tid = libc::syscall(libc::SYS_gettid) as libc::id_t;
        libc::setpriority(libc::PRIO_PROCESS, tid, nice) == 0
    }
}

/// Where a thread of the benchmark runs: its cores and its nice value.
#[derive(Debug, Clone, PartialEq)]
pub struct Placement {
    pub cores: Vec<usize>,
    pub nice: i32,
}

impl Placement {
    /// Applies it to the calling thread; false if the OS refused a part.
    pub fn apply(&self) -> bool {
        pin_current_thread(&self.cores) & (self.nice == 0 || set_thread_nice(self.nice))
    }
}

/// Gives this process its own scheduling group (Linux autogroup: a new session) at `nice`, so that
/// the machine's other sessions (other helpers' builds) weigh less against it; the process stays
/// tied to its parent (it is sent SIGTERM when the parent dies, as Ctrl-C no longer reaches it).
/// False if refused or without autogroups; then only the threads' nice values apply.
pub fn own_scheduling_group(nice: i32) -> bool {
    // SAFETY: plain syscalls on this process.
    let sid_ok = unsafe {
        libc::prctl(libc::PR_SET_PDEATHSIG, libc::SIGTERM) == 0 && libc::setsid() != -1
    };
    sid_ok && std::fs::write("/proc/self/autogroup", nice.to_string()).is_ok()
}
