//! Output buffers of the batch kernels.
//!
//! The kernels' large outputs become numpy arrays without a copy. Writing a fresh buffer
//! costs a page fault per page; on virtual machines a fault costs several microseconds,
//! as much as the kernel's own work. numpy asks Linux for transparent huge pages on its
//! large arrays (one fault per 2 MiB); [`with_capacity`] does the same for ours.

/// Buffers of at least this many bytes are advised to use huge pages.
const HUGE: usize = 4 << 20;

/// An empty vector with room for `n` items; when that is 4 MiB or more, Linux is
/// advised (`madvise(MADV_HUGEPAGE)`) to back it with transparent huge pages. The advice
/// is only a hint: where it is refused or unsupported nothing changes.
pub fn with_capacity<T>(n: usize) -> Vec<T> {
    let v: Vec<T> = Vec::with_capacity(n);
    let bytes = v.capacity().saturating_mul(std::mem::size_of::<T>());
    if bytes >= HUGE {
        advise_huge(v.as_ptr() as usize, bytes);
    }
    v
}

/// A vector of `n` copies of `value` (see [`with_capacity`]).
pub fn filled<T: Clone>(n: usize, value: T) -> Vec<T> {
    let mut v = with_capacity(n);
    v.resize(n, value);
    v
}

#[cfg(target_os = "linux")]
fn advise_huge(addr: usize, bytes: usize) {
    const PAGE: usize = 2 << 20;
    let start = addr.div_ceil(PAGE) * PAGE;
    let end = (addr + bytes) / PAGE * PAGE;
    if end > start {
        // SAFETY: madvise only changes how the kernel backs pages of this process's own,
        // live allocation [start, end); it reads and writes no memory, and a failure
        // (e.g. huge pages disabled) leaves the mapping as it was.
        unsafe {
            libc::madvise(start as *mut libc::c_void, end - start, libc::MADV_HUGEPAGE);
        }
    }
}

#[cfg(not(target_os = "linux"))]
fn advise_huge(_addr: usize, _bytes: usize) {}

/// Give the allocator's free memory back to the system (glibc's `malloc_trim`): a reader
/// that frees many small blocks while it grows a few large outputs would otherwise keep
/// the freed blocks' pages resident, as the allocator cannot reuse them for the outputs.
/// Returns whether glibc is the allocator (elsewhere this is a no-op).
pub fn release_free_memory() -> bool {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    // SAFETY: malloc_trim only returns free heap pages to the kernel; it touches no live
    // allocation.
    unsafe {
        libc::malloc_trim(0);
    }
    cfg!(all(target_os = "linux", target_env = "gnu"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn buffers_have_the_room_and_values_asked_for() {
        let v: Vec<f64> = with_capacity(1 << 20);
        assert!(v.capacity() >= 1 << 20 && v.is_empty());
        let w = filled(3, 7i64);
        assert_eq!(w, vec![7, 7, 7]);
        let big = filled(1 << 20, 0.5f64);
        assert!(big.iter().all(|&x| x == 0.5));
        assert!(filled::<u8>(0, 1).is_empty());
    }
}
