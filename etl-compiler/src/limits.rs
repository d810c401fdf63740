//! The compiler's limits, each stated once (docs/LANGUAGE.md, "Limits", lists
//! them for users). Every one is checked where it can first be exceeded and
//! reported there as an error with a location, never as a crash.

/// How deeply formulas may nest: parentheses, prefix operators (`!`, `F`, `G`,
/// `O`, `H`), `->` and `U`/`S` (both right-associative), and the levels that
/// `let` references add once expanded. Every pass after the parser recurses
/// on this depth, so the limit is what keeps them inside the stack, in debug
/// builds and on small threads too. A chain of `&&` or `||` is nested as a
/// balanced tree, so a chain of n operands adds ⌈log₂ n⌉ levels.
pub const MAX_NESTING: usize = 256;

/// Diagnostics reported per file; the rest are counted ("and N more").
pub const MAX_DIAGNOSTICS: usize = 50;

/// Characters of a source line quoted in a diagnostic (a longer line is cut
/// around the place reported).
pub const MAX_QUOTED_LINE: usize = 200;

/// Bytes of monitor state (the larger of the plain and the early-verdict
/// mode) that `etlc compile` accepts by default; `--max-state` raises it.
pub const DEFAULT_MAX_STATE_BYTES: u64 = 64 << 20;

/// Runs `f`, a step of a pass that recurses on a formula's depth, on a
/// stack with room for it: when less than 256 KiB of the current stack is
/// left, on a fresh 8 MiB segment from the heap. With [`MAX_NESTING`] this
/// bounds the memory too, in debug builds and on small threads alike.
pub(crate) fn with_stack<R>(f: impl FnOnce() -> R) -> R {
    stacker::maybe_grow(256 << 10, 8 << 20, f)
}
