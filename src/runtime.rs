//! Process-wide settings that the `rpl` binary applies at start-up (and the benches with it, so
//! that they time what users run). Nothing here changes a result.

/// Asks the C allocator to keep freed memory for reuse instead of handing it back to the kernel
/// at once. A plan allocates and frees the same large buffers every SQP iteration (linearizations,
/// KKT values, sampled rows), and a sweep runs many plans in one process; with glibc's defaults
/// (blocks over 128 KB–32 MB mapped and unmapped on every allocation, the heap trimmed whenever
/// 128 KB at its top are free) each reuse costs fresh zeroed pages: about 1,300 page faults per
/// optimal plan, 10–15 % of its time (docs/benchmarks.md). With glibc on Linux this sets
/// `M_MMAP_THRESHOLD` to its maximum (32 MB) and `M_TRIM_THRESHOLD` to 256 MB, the
/// `glibc.malloc.mmap_threshold` and `glibc.malloc.trim_threshold` tunables; elsewhere it does
/// nothing. A process holds at most its peak heap use, which for rpl is tens of MB.
pub fn keep_freed_memory() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    {
        const M_TRIM_THRESHOLD: i32 = -1;
        const M_MMAP_THRESHOLD: i32 = -3;
        unsafe extern "C" {
            fn mallopt(param: i32, value: i32) -> i32;
        }
        // SAFETY: mallopt only sets allocator parameters (glibc serializes it with the
        // allocator's own lock); both values are within the documented ranges, and a refused
        // setting (return 0) leaves glibc's default in place, which is harmless.
        unsafe {
            mallopt(M_MMAP_THRESHOLD, 32 << 20);
            mallopt(M_TRIM_THRESHOLD, 256 << 20);
        }
    }
}
