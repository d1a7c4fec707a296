//! Splitting lines into cells that remember their 1-based character column.

/// A cell of a line and the 1-based character column where it starts.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Cell<'a> {
    pub text: &'a str,
    pub column: usize,
}

/// Cells separated by runs of whitespace (tabs or spaces); no empty cells.
pub(crate) fn whitespace_cells(line: &str) -> Vec<Cell<'_>> {
    let mut cells = Vec::new();
    let mut start: Option<(usize, usize)> = None; // (byte, column)
    let mut column = 0usize;
    for (byte, ch) in line.char_indices() {
        column += 1;
        if ch.is_whitespace() {
            if let Some((b, c)) = start.take() {
                cells.push(Cell {
                    text: line.get(b..byte).unwrap_or(""),
                    column: c,
                });
            }
        } else if start.is_none() {
            start = Some((byte, column));
        }
    }
    if let Some((b, c)) = start {
        cells.push(Cell {
            text: line.get(b..).unwrap_or(""),
            column: c,
        });
    }
    cells
}

/// Cells separated by single tabs, empty cells kept, each trimmed of surrounding spaces (the
/// column is the one of the cell's first character after the tab).
pub(crate) fn tab_cells(line: &str) -> Vec<Cell<'_>> {
    let mut cells = Vec::new();
    let mut column = 1usize;
    for part in line.split('\t') {
        let lead = part.chars().take_while(|c| c.is_whitespace()).count();
        cells.push(Cell {
            text: part.trim(),
            column: column + lead,
        });
        column += part.chars().count() + 1;
    }
    cells
}

/// The lines of a text, without their line ending (`\n` or `\r\n`), numbered from 1.
pub(crate) fn numbered_lines(text: &str) -> impl Iterator<Item = (usize, &str)> {
    text.lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l.strip_suffix('\r').unwrap_or(l)))
}
