//! Limits that keep a bad input from exhausting the machine.

/// The default largest image, in pixels: 2^28 = 268 million, 1 GiB as RGBA8.
pub const DEFAULT_MAX_PIXELS: u64 = 1 << 28;

/// Whether `bytes` of memory can be had now: checked before a large buffer is made, because an
/// allocation that fails later aborts the process instead of returning an error.
pub fn can_allocate(bytes: u64) -> bool {
    usize::try_from(bytes)
        .ok()
        .is_some_and(|n| Vec::<u8>::new().try_reserve_exact(n).is_ok())
}
