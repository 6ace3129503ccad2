//! Wall and CPU time of the step's phases.

/// Wall time per phase \[s\] (`timings_s` in the run summary, in this order).
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Timings {
    /// Scene setup (seeding, initial update).
    pub setup: f64,
    /// Particle-to-grid transfer.
    pub p2g: f64,
    /// Grid update and boundary faces.
    pub grid: f64,
    /// Pair contact: search, forces and their scatter to the grid.
    pub contact: f64,
    /// Grid-to-particle transfer.
    pub g2p: f64,
    /// XPIC smoothing (projection and re-scatter).
    pub xpic: f64,
    /// Material update (library batch calls), heating, sums.
    pub material: f64,
    /// CPU time of the process (user + system, all threads) in the material phase \[s\]: less
    /// sensitive than the wall time to other jobs on a shared machine.
    pub material_cpu: f64,
    /// Thread time of the material retries (summed over threads) \[s\]: the balance books it
    /// (`retry_s`); the run summary copies it here.
    pub material_retries_thread_s: f64,
    /// Output writing.
    pub output: f64,
}

/// CPU time of this process so far, user + system, all threads \[s\] (getrusage).
pub fn process_cpu_seconds() -> f64 {
    // SAFETY: getrusage writes into the zero-initialised struct we own; RUSAGE_SELF is valid.
    unsafe {
        let mut u: libc::rusage = std::mem::zeroed();
        if libc::getrusage(libc::RUSAGE_SELF, &mut u) != 0 {
            return f64::NAN;
        }
        let tv = |t: libc::timeval| t.tv_sec as f64 + t.tv_usec as f64 * 1e-6;
        tv(u.ru_utime) + tv(u.ru_stime)
    }
}
