//! Which of its layouts a closed spec's state has: the first word of every
//! closed state ([`super::closed::KIND`]) names a [`ClosedKind`], and the
//! closed pass, its verdicts and [`super::Monitor::interval`] dispatch on
//! it with exhaustive `match`es — a new kind fails to compile at each place
//! that must handle it. The words themselves are written here alone.

use super::closed::Shape;

/// How a closed spec keeps its root's open times (each kind its module).
/// Its discriminant is its word: decoding one is a range check, and a
/// dispatch on it the jump it was on the word.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
#[repr(u32)]
pub(super) enum ClosedKind {
    /// A single window over operands of delay 0 ([`super::closed`]): `F`.
    Eventually = 1,
    /// `G`.
    Always = 2,
    /// `U`.
    Until = 3,
    /// A combination of such windows under `∧`, `∨`, `¬`
    /// ([`super::closed_tree`]).
    Tree = 4,
    /// An `F`/`G` window over an operand with open times
    /// ([`super::closed_nested`]).
    Nested = 5,
    /// A past window over an implicit inner window ([`super::closed_past`]).
    Past = 6,
    /// Two windows under one `∧` or `∨`, read from the spec's words
    /// ([`super::closed_pair`]; a [`ClosedKind::Tree`]'s layout, its
    /// verdicts without witnesses of its own).
    Pair = 7,
    /// A response over values, `G[a,b] (c ∨ F[0,d] q)`
    /// ([`super::closed_response`]). Four kinds, not one, so that the
    /// closed pass runs each its own tick and the commonest pays for none
    /// of the others.
    Response = 8,
    /// Its dual, `F[a,b] (c ∧ G[0,d] q)`.
    DualResponse = 9,
    /// A response whose `F` starts later, `F[e,d]` with `e > 0`.
    LaterResponse = 10,
    /// A dual whose `G` starts later.
    LaterDualResponse = 11,
}

impl ClosedKind {
    /// Every kind, each once (the words' round trip is tested over it).
    #[cfg(test)]
    const ALL: [ClosedKind; 11] = [
        ClosedKind::Eventually,
        ClosedKind::Always,
        ClosedKind::Until,
        ClosedKind::Tree,
        ClosedKind::Nested,
        ClosedKind::Past,
        ClosedKind::Pair,
        ClosedKind::Response,
        ClosedKind::DualResponse,
        ClosedKind::LaterResponse,
        ClosedKind::LaterDualResponse,
    ];

    /// Its word in a closed state (never 0: a state not set up has no kind).
    pub(super) const fn word(self) -> u32 {
        self as u32
    }

    /// The kind word `w` names, if it names one ([`ClosedKind::word`]'s inverse).
    #[inline(always)]
    pub(super) const fn of_word(w: u32) -> Option<ClosedKind> {
        Some(match w {
            1 => ClosedKind::Eventually,
            2 => ClosedKind::Always,
            3 => ClosedKind::Until,
            4 => ClosedKind::Tree,
            5 => ClosedKind::Nested,
            6 => ClosedKind::Past,
            7 => ClosedKind::Pair,
            8 => ClosedKind::Response,
            9 => ClosedKind::DualResponse,
            10 => ClosedKind::LaterResponse,
            11 => ClosedKind::LaterDualResponse,
            _ => return None,
        })
    }

    /// The kind of a single window of `shape`.
    pub(super) const fn window(shape: Shape) -> ClosedKind {
        match shape {
            Shape::Eventually => ClosedKind::Eventually,
            Shape::Always => ClosedKind::Always,
            Shape::Until => ClosedKind::Until,
        }
    }

    /// A single window's shape, if this is one.
    #[inline(always)]
    pub(super) const fn shape(self) -> Option<Shape> {
        match self {
            ClosedKind::Eventually => Some(Shape::Eventually),
            ClosedKind::Always => Some(Shape::Always),
            ClosedKind::Until => Some(Shape::Until),
            ClosedKind::Tree
            | ClosedKind::Nested
            | ClosedKind::Past
            | ClosedKind::Pair
            | ClosedKind::Response
            | ClosedKind::DualResponse
            | ClosedKind::LaterResponse
            | ClosedKind::LaterDualResponse => None,
        }
    }

    /// The kind of a response: its dual (`dual`), and either with a later
    /// window (`later`).
    pub(super) const fn response(dual: bool, later: bool) -> ClosedKind {
        match (dual, later) {
            (false, false) => ClosedKind::Response,
            (true, false) => ClosedKind::DualResponse,
            (false, true) => ClosedKind::LaterResponse,
            (true, true) => ClosedKind::LaterDualResponse,
        }
    }

    /// A response's `(dual, later)` ([`ClosedKind::response`]'s inverse), if
    /// this is one.
    pub(super) const fn response_parts(self) -> Option<(bool, bool)> {
        match self {
            ClosedKind::Response => Some((false, false)),
            ClosedKind::DualResponse => Some((true, false)),
            ClosedKind::LaterResponse => Some((false, true)),
            ClosedKind::LaterDualResponse => Some((true, true)),
            ClosedKind::Eventually
            | ClosedKind::Always
            | ClosedKind::Until
            | ClosedKind::Tree
            | ClosedKind::Nested
            | ClosedKind::Past
            | ClosedKind::Pair => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::ClosedKind;

    #[test]
    fn every_kind_has_its_own_word_and_reads_back() {
        for (i, kind) in ClosedKind::ALL.into_iter().enumerate() {
            assert_ne!(kind.word(), 0, "{kind:?}: 0 is a state not set up");
            assert_eq!(ClosedKind::of_word(kind.word()), Some(kind));
            match (kind.shape(), kind.response_parts()) {
                (Some(shape), None) => assert_eq!(ClosedKind::window(shape), kind),
                (None, Some((dual, later))) => assert_eq!(ClosedKind::response(dual, later), kind),
                (None, None) => {}
                (Some(_), Some(_)) => panic!("{kind:?} is a window and a response"),
            }
            for other in &ClosedKind::ALL[..i] {
                assert_ne!(other.word(), kind.word(), "{other:?} and {kind:?}");
            }
        }
        // Every word that names a kind names one in `ALL`.
        for w in 0..=u32::from(u8::MAX) {
            if let Some(kind) = ClosedKind::of_word(w) {
                assert!(ClosedKind::ALL.contains(&kind), "{kind:?} (word {w}) is not in ALL");
                assert_eq!(kind.word(), w);
            }
        }
        assert_eq!(ClosedKind::of_word(0), None);
    }
}
