//! The workspace's one integration-test binary.

mod bad_frames;
mod bikes;
mod cli;
mod compiled;
mod conformance;
mod diagnostics;
mod differential;
mod early;
mod early_oracle;
mod encoder;
mod explain;
mod hostile;
#[cfg(feature = "iceoryx2")]
mod ipc;
mod mcap;
mod naive;
mod patches;
mod planning;
mod python;
mod table_loader;

/// A fresh directory for one test's files: `$TMPDIR/etl-<module>-<pid>-<name>`.
pub fn scratch_dir(module: &str, name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("etl-{module}-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Counts this thread's heap allocations, so a test can show a code path
/// makes none, and the bytes it holds, so a test can bound its peak.
struct CountingAllocator;

thread_local! {
    static ALLOCATIONS: std::cell::Cell<u64> = const { std::cell::Cell::new(0) };
    /// Bytes allocated by this thread and not yet freed by it, and their peak.
    static LIVE: std::cell::Cell<(i64, i64)> = const { std::cell::Cell::new((0, 0)) };
}

fn track(delta: i64) {
    let _ = LIVE.try_with(|l| {
        let (live, peak) = l.get();
        l.set((live + delta, peak.max(live + delta)));
    });
}

// SAFETY: every call is forwarded unchanged to the system allocator, which
// upholds GlobalAlloc's contract; the counter is a const-initialised
// thread-local Cell without a destructor, so touching it never allocates or
// re-enters the allocator.
unsafe impl std::alloc::GlobalAlloc for CountingAllocator {
    unsafe fn alloc(&self, layout: std::alloc::Layout) -> *mut u8 {
        let _ = ALLOCATIONS.try_with(|n| n.set(n.get() + 1));
        track(layout.size() as i64);
        // SAFETY: the caller's layout is passed through.
        unsafe { std::alloc::System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: std::alloc::Layout) {
        track(-(layout.size() as i64));
        // SAFETY: `ptr` came from `alloc` above, i.e. from System, with this layout.
        unsafe { std::alloc::System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: std::alloc::Layout, new_size: usize) -> *mut u8 {
        let _ = ALLOCATIONS.try_with(|n| n.set(n.get() + 1));
        track(new_size as i64 - layout.size() as i64);
        // SAFETY: as for dealloc; the new size is the caller's.
        unsafe { std::alloc::System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static ALLOCATOR: CountingAllocator = CountingAllocator;

/// Heap allocations made by this thread so far.
pub fn allocations() -> u64 {
    ALLOCATIONS.with(|n| n.get())
}

/// The most heap bytes this thread has held at once (counting only what it
/// allocated itself), since it started.
pub fn peak_heap_bytes() -> u64 {
    LIVE.with(|l| l.get().1.max(0) as u64)
}
