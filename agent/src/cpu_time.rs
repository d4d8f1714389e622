//! CPU time for benches: on a shared machine the wall clock measures the scheduler as much as
//! the code, so figures also say how many CPU seconds the work took. Read with `getrusage`
//! (through `libc`, already in the tree under candle and rayon) rather than by parsing `/proc`
//! text: one system call, microsecond resolution, no clock-tick constant to assume.

fn rusage(who: libc::c_int) -> Option<f64> {
    let mut usage = std::mem::MaybeUninit::<libc::rusage>::uninit();
    // SAFETY: `getrusage` only writes the struct it is given and reports failure by its return.
    let usage = unsafe {
        if libc::getrusage(who, usage.as_mut_ptr()) != 0 {
            return None;
        }
        usage.assume_init()
    };
    let secs = |t: libc::timeval| t.tv_sec as f64 + t.tv_usec as f64 * 1e-6;
    Some(secs(usage.ru_utime) + secs(usage.ru_stime))
}

/// User + system CPU seconds of the whole process so far.
pub fn process_cpu_s() -> Option<f64> {
    rusage(libc::RUSAGE_SELF)
}

/// User + system CPU seconds of the calling thread so far (Linux); `None` where the platform
/// has no per-thread figure.
pub fn thread_cpu_s() -> Option<f64> {
    #[cfg(target_os = "linux")]
    {
        rusage(libc::RUSAGE_THREAD)
    }
    #[cfg(not(target_os = "linux"))]
    {
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cpu_time_grows_with_work() {
        let before = thread_cpu_s().unwrap();
        let p_before = process_cpu_s().unwrap();
        let mut x = 0u64;
        for i in 0..30_000_000u64 {
            x = std::hint::black_box(x.wrapping_mul(31).wrapping_add(i));
        }
        std::hint::black_box(x);
        assert!(thread_cpu_s().unwrap() > before);
        assert!(process_cpu_s().unwrap() > p_before);
    }
}
