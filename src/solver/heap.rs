//! The allocator's freed memory handed back to the system.
//!
//! glibc's allocator keeps a freed block that lies inside its heap — most arrays do, once its
//! mmap threshold has grown past them — as resident memory for later allocations. A process
//! that makes a large world (10⁶ spheres: the packing's statistics, the bond search, a rig's
//! areas) or a rank that drops the arrays it no longer keeps (issue 38) holds what it freed
//! besides what it keeps, and a later allocation adds to it rather than reusing it wherever
//! the free blocks are too small or too scattered; `malloc_trim` releases every whole free
//! page. Measured at 10⁶ spheres on 4 ranks: a rank but rank 0 held 28 MB freed by the
//! packing's statistics when its world was made, and its peak fell 348 → 340 MB.

/// Release the allocator's whole free pages to the system (nothing off glibc).
pub fn give_back_freed_memory() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    // SAFETY: malloc_trim only returns free pages of the allocator's own heap to the system.
    unsafe {
        libc::malloc_trim(0);
    }
}
