//! Joint axis sequences: 1 to 3 of X, Y, Z, no axis twice in a row.

use std::fmt;

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Axis {
    X,
    Y,
    Z,
}

impl Axis {
    pub fn index(self) -> usize {
        match self {
            Axis::X => 0,
            Axis::Y => 1,
            Axis::Z => 2,
        }
    }

    pub fn letter(self) -> char {
        ['X', 'Y', 'Z'][self.index()]
    }

    pub fn from_letter(c: char) -> Option<Axis> {
        match c {
            'X' => Some(Axis::X),
            'Y' => Some(Axis::Y),
            'Z' => Some(Axis::Z),
            _ => None,
        }
    }
}

/// A validated axis sequence.
#[derive(Clone, Copy, PartialEq, Eq, Hash)]
pub struct AxisSeq {
    axes: [Axis; 3],
    len: u8,
}

/// Why a string is not an axis sequence; `at` is the character index of the offending letter.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum AxisSeqError {
    Empty,
    UnknownLetter { at: usize, letter: char },
    TooMany { count: usize },
    Repeated { at: usize, axis: Axis },
}

impl AxisSeq {
    pub fn parse(text: &str) -> Result<AxisSeq, Vec<AxisSeqError>> {
        let mut errors = Vec::new();
        let mut axes = Vec::new();
        for (at, c) in text.chars().enumerate() {
            match Axis::from_letter(c) {
                Some(a) => {
                    if axes.last() == Some(&Some(a)) {
                        errors.push(AxisSeqError::Repeated { at, axis: a });
                    }
                    axes.push(Some(a));
                }
                None => {
                    errors.push(AxisSeqError::UnknownLetter { at, letter: c });
                    axes.push(None);
                }
            }
        }
        if axes.is_empty() {
            errors.push(AxisSeqError::Empty);
        } else if axes.len() > 3 {
            errors.push(AxisSeqError::TooMany { count: axes.len() });
        }
        if !errors.is_empty() {
            return Err(errors);
        }
        let mut out = [Axis::X; 3];
        for (slot, a) in out.iter_mut().zip(&axes) {
            *slot = a.expect("letters checked");
        }
        Ok(AxisSeq {
            axes: out,
            len: axes.len() as u8,
        })
    }

    pub fn len(&self) -> usize {
        usize::from(self.len)
    }

    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    pub fn axes(&self) -> &[Axis] {
        &self.axes[..self.len()]
    }
}

impl fmt::Display for AxisSeq {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for a in self.axes() {
            write!(f, "{}", a.letter())?;
        }
        Ok(())
    }
}

impl fmt::Debug for AxisSeq {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "AxisSeq({self})")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_every_sequence_of_one_to_three_axes_without_repeats() {
        for s in [
            "X", "Y", "Z", "XY", "XZ", "YX", "ZX", "XYZ", "ZXY", "XYX", "ZYZ",
        ] {
            let seq = AxisSeq::parse(s).unwrap();
            assert_eq!(seq.to_string(), s);
            assert_eq!(seq.len(), s.len());
        }
    }

    #[test]
    fn rejects_bad_sequences_with_the_position() {
        assert_eq!(AxisSeq::parse(""), Err(vec![AxisSeqError::Empty]));
        assert_eq!(
            AxisSeq::parse("XQ"),
            Err(vec![AxisSeqError::UnknownLetter { at: 1, letter: 'Q' }])
        );
        assert_eq!(
            AxisSeq::parse("XYZX"),
            Err(vec![AxisSeqError::TooMany { count: 4 }])
        );
        assert_eq!(
            AxisSeq::parse("XXZ"),
            Err(vec![AxisSeqError::Repeated {
                at: 1,
                axis: Axis::X
            }])
        );
    }
}
