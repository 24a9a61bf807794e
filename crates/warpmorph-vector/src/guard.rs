//! Panics inside dependencies turned into errors.
//!
//! A few malformed documents reach `unwrap`s inside usvg and tiny-skia (found by the fuzz test:
//! an embedded image whose header claims a size that overflows a rectangle). Those calls run
//! through [`quietly`], which catches the unwind and keeps the panic message off standard error,
//! so the command can report one line and exit 2.

use std::cell::Cell;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::Once;

thread_local! {
    static QUIET: Cell<u32> = const { Cell::new(0) };
}

/// Installs (once) a panic hook that stays silent on threads inside [`quietly`] and defers to
/// the previous hook everywhere else.
fn install_hook() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        let previous = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            if QUIET.with(|q| q.get()) == 0 {
                previous(info);
            }
        }));
    });
}

/// Runs `f`; a panic inside it comes back as `Err` with its message, printed nowhere.
pub(crate) fn quietly<T>(f: impl FnOnce() -> T) -> Result<T, String> {
    install_hook();
    QUIET.with(|q| q.set(q.get() + 1));
    let r = catch_unwind(AssertUnwindSafe(f));
    QUIET.with(|q| q.set(q.get() - 1));
    r.map_err(|payload| {
        payload
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| payload.downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "an internal error".into())
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_panic_becomes_an_error_and_values_pass_through() {
        assert_eq!(quietly(|| 7), Ok(7));
        let e = quietly(|| -> u32 { panic!("boom {}", 3) }).unwrap_err();
        assert_eq!(e, "boom 3");
        // Nested use keeps the outer section quiet.
        let outer = quietly(|| {
            let _ = quietly(|| panic!("inner"));
            panic!("outer")
        });
        assert_eq!(outer.unwrap_err(), "outer");
    }
}
