//! Pile notation (README, "Examples"): stacks separated by spaces, each written bottom to top in
//! the letters `r`, `g`, `b`. `"gr b"` is a green block with a red one on it, and a blue block
//! alone. A held block may be written as a last token `hand:x`, so that every [`Scene`] prints and
//! parses back the same.

use crate::scene::{BlockId, Color, Scene};
use std::str::FromStr;

/// Why a pile string is not a valid pile.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum PileParseError {
    /// The string has no blocks.
    #[error("empty pile: write stacks of the letters r, g, b separated by spaces, e.g. \"gr b\"")]
    Empty,
    /// A character other than `r`, `g`, `b`, a space or a `hand:` token.
    #[error("unknown block letter {letter:?} at position {position}: allowed letters are r (red), g (green), b (blue)")]
    UnknownLetter {
        /// The offending character.
        letter: char,
        /// Its character position in the string (0-based).
        position: usize,
    },
    /// `hand:` not followed by exactly one letter, or given twice, or not last.
    #[error(
        "bad hand token {0:?}: write at most one `hand:x` as the last token, x one of r, g, b"
    )]
    BadHand(String),
    /// The green task needs a green block.
    #[error("the pile has no green block (g): the green task needs exactly one")]
    NoGreen,
    /// The green task needs exactly one green block.
    #[error("the pile has {0} green blocks (g): the green task needs exactly one")]
    SeveralGreens(usize),
    /// The green task's green block is written in the hand (`hand:g`): holding it is already the
    /// goal, so there is nothing to solve.
    #[error("the green block is in the hand (hand:g): holding it is already the goal of the green task; write g in a stack (a held block, if any, must be r or b)")]
    GreenInHand,
    /// More blocks than a scene can index.
    #[error("too many blocks: {0} (at most 65535)")]
    TooManyBlocks(usize),
}

/// Parses pile notation into a scene (any colors, any number of green blocks).
///
/// ```
/// use deictic_blocks::{parse_pile, Color};
///
/// let scene = parse_pile("gr b").unwrap();
/// assert_eq!(scene.colors(), [Color::Green, Color::Red, Color::Blue]);
/// assert_eq!(scene.stacks().len(), 2);
/// assert!(parse_pile("gx").is_err());
/// ```
pub fn parse_pile(text: &str) -> Result<Scene, PileParseError> {
    let mut colors = Vec::new();
    let mut stacks = Vec::new();
    let mut held = None;
    let mut offset = 0;
    let tokens: Vec<(usize, &str)> = text
        .split(' ')
        .map(|t| {
            let start = offset;
            offset += t.chars().count() + 1;
            (start, t)
        })
        .filter(|(_, t)| !t.is_empty())
        .collect();
    for (k, &(start, token)) in tokens.iter().enumerate() {
        if let Some(rest) = token.strip_prefix("hand:") {
            let mut letters = rest.chars();
            let (Some(letter), None, true) =
                (letters.next(), letters.next(), k + 1 == tokens.len())
            else {
                return Err(PileParseError::BadHand(token.to_string()));
            };
            let color = Color::from_letter(letter).ok_or(PileParseError::UnknownLetter {
                letter,
                position: start + 5,
            })?;
            if colors.len() >= u16::MAX as usize {
                return Err(PileParseError::TooManyBlocks(colors.len() + 1));
            }
            held = Some(BlockId(colors.len() as u16));
            colors.push(color);
            continue;
        }
        let mut stack = Vec::new();
        for (i, letter) in token.chars().enumerate() {
            let color = Color::from_letter(letter).ok_or(PileParseError::UnknownLetter {
                letter,
                position: start + i,
            })?;
            if colors.len() >= u16::MAX as usize {
                return Err(PileParseError::TooManyBlocks(colors.len() + 1));
            }
            stack.push(BlockId(colors.len() as u16));
            colors.push(color);
        }
        stacks.push(stack);
    }
    if let Some((position, letter)) = text
        .chars()
        .enumerate()
        .find(|&(_, c)| c.is_whitespace() && c != ' ')
    {
        return Err(PileParseError::UnknownLetter { letter, position });
    }
    if colors.is_empty() {
        return Err(PileParseError::Empty);
    }
    Ok(Scene::new(colors, stacks, held)
        .expect("parsed stacks are non-empty and hold each block once"))
}

/// Parses a pile for the paper's task: like [`parse_pile`], and the pile must have exactly one
/// green block, not in the hand.
pub fn parse_green_task_pile(text: &str) -> Result<Scene, PileParseError> {
    let scene = parse_pile(text)?;
    match scene
        .colors()
        .iter()
        .filter(|&&c| c == Color::Green)
        .count()
    {
        0 => return Err(PileParseError::NoGreen),
        1 => {}
        n => return Err(PileParseError::SeveralGreens(n)),
    }
    if scene.holds_green() {
        return Err(PileParseError::GreenInHand);
    }
    Ok(scene)
}

impl FromStr for Scene {
    type Err = PileParseError;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        parse_pile(s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_and_prints_back() {
        for text in ["gr b", "g", "rgb", "r g b", "rb gr hand:b", "hand:r"] {
            assert_eq!(parse_pile(text).unwrap().to_string(), text);
        }
        let s = parse_pile("  gr   b ").unwrap();
        assert_eq!(s.to_string(), "gr b");
        assert_eq!(s.stacks().len(), 2);
    }

    #[test]
    fn bad_piles_are_refused_with_a_reason() {
        assert_eq!(parse_pile(""), Err(PileParseError::Empty));
        assert_eq!(parse_pile("   "), Err(PileParseError::Empty));
        assert_eq!(
            parse_pile("gr x"),
            Err(PileParseError::UnknownLetter {
                letter: 'x',
                position: 3
            })
        );
        assert_eq!(
            parse_pile("G"),
            Err(PileParseError::UnknownLetter {
                letter: 'G',
                position: 0
            })
        );
        assert!(matches!(
            parse_pile("g\tr"),
            Err(PileParseError::UnknownLetter { letter: '\t', .. })
        ));
        assert!(matches!(
            parse_pile("hand:r g"),
            Err(PileParseError::BadHand(_))
        ));
        assert!(matches!(
            parse_pile("g hand:rb"),
            Err(PileParseError::BadHand(_))
        ));
        assert_eq!(parse_green_task_pile("rb r"), Err(PileParseError::NoGreen));
        assert_eq!(
            parse_green_task_pile("gg r"),
            Err(PileParseError::SeveralGreens(2))
        );
        assert_eq!(
            parse_green_task_pile("r hand:g"),
            Err(PileParseError::GreenInHand)
        );
        assert!(
            parse_pile("r hand:g").is_ok(),
            "any scene parses; only the task refuses"
        );
        assert!(parse_green_task_pile("rg hand:b").is_ok());
    }
}
