//! Byte offsets to line:column.

use crate::error::Location;

/// The start offsets of the lines of a text.
pub(crate) struct LineIndex<'a> {
    text: &'a str,
    starts: Vec<usize>,
}

impl<'a> LineIndex<'a> {
    pub(crate) fn new(text: &'a str) -> Self {
        let mut starts = vec![0];
        starts.extend(text.match_indices('\n').map(|(i, _)| i + 1));
        LineIndex { text, starts }
    }

    /// The location of byte `offset` (clamped to the text, and moved back to
    /// a character boundary if it falls inside a character).
    pub(crate) fn location(&self, offset: usize) -> Location {
        let mut offset = offset.min(self.text.len());
        while !self.text.is_char_boundary(offset) {
            offset -= 1;
        }
        let line = self.starts.partition_point(|&s| s <= offset); // >= 1
        let start = self.starts[line - 1];
        let mut column = self.text[start..offset].chars().count() + 1;
        // A byte-order mark is not a column.
        if start == 0 && offset > 0 && self.text.starts_with('\u{feff}') {
            column -= 1;
        }
        Location {
            line,
            column,
            offset,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lines_and_columns() {
        let idx = LineIndex::new("ab\ncé\n\nx");
        assert_eq!((idx.location(0).line, idx.location(0).column), (1, 1));
        assert_eq!((idx.location(2).line, idx.location(2).column), (1, 3));
        assert_eq!((idx.location(3).line, idx.location(3).column), (2, 1));
        // 'é' is two bytes: offset 6 is after it, column 3.
        assert_eq!((idx.location(6).line, idx.location(6).column), (2, 3));
        // inside 'é' -> back to its start
        assert_eq!(idx.location(5).column, 2);
        assert_eq!((idx.location(7).line, idx.location(7).column), (3, 1));
        assert_eq!((idx.location(8).line, idx.location(8).column), (4, 1));
        assert_eq!((idx.location(999).line, idx.location(999).column), (4, 2));
        let bom = LineIndex::new("\u{feff}ab");
        assert_eq!(bom.location(4).column, 2);
        let empty = LineIndex::new("");
        assert_eq!((empty.location(0).line, empty.location(0).column), (1, 1));
    }
}
