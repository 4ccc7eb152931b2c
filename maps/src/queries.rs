//! The query lines of `twinstar serve`: `SX SY GX GY` a line, read with a bound on its
//! length so that no input (a stream of zeros, a line of ten megabytes, bytes that are not
//! UTF-8) can exhaust memory or stop the server. (Scenario files, the other form queries
//! come in, are `movingai`'s.)

use search::Cell;
use std::io::{BufRead, Read};

/// Longest line accepted, in bytes: a query is four numbers.
pub const MAX_LINE: usize = 4096;
/// How much of a bad token an error message repeats.
const ECHO: usize = 32;

/// One line of input, bounded.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Line {
    Text(String),
    /// Not UTF-8; the line is skipped whole.
    NotText,
    /// Longer than [`MAX_LINE`]; the rest of it is read and dropped.
    TooLong,
}

/// Reads the next line (without its newline); `None` at the end of the input. Never holds
/// more than [`MAX_LINE`] bytes of a line.
pub fn read_line(input: &mut impl BufRead) -> std::io::Result<Option<Line>> {
    let mut line = Vec::new();
    // The line and its newline, or one byte more than a line may have.
    let mut bounded = Read::take(&mut *input, MAX_LINE as u64 + 1);
    if bounded.read_until(b'\n', &mut line)? == 0 {
        return Ok(None);
    }
    if line.last() == Some(&b'\n') {
        line.pop();
    } else if line.len() > MAX_LINE {
        input.skip_until(b'\n')?;
        return Ok(Some(Line::TooLong));
    }
    if line.last() == Some(&b'\r') {
        line.pop();
    }
    Ok(Some(
        String::from_utf8(line).map_or(Line::NotText, Line::Text),
    ))
}

/// Why a line is not a query.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum LineError {
    #[error("`{0}` is not a cell coordinate (a whole number >= 0)")]
    Coordinate(String),
    #[error("expected `SX SY GX GY`, found {0} numbers")]
    Count(usize),
    #[error("the line is not UTF-8 text")]
    NotText,
    #[error("the line is longer than {MAX_LINE} bytes")]
    TooLong,
}

/// Parses `SX SY GX GY`.
pub fn parse_query(text: &str) -> Result<(Cell, Cell), LineError> {
    let mut numbers = [0u32; 4];
    let mut count = 0;
    for word in text.split_whitespace() {
        let value = word
            .parse::<u32>()
            .map_err(|_| LineError::Coordinate(echo(word)))?;
        if count < 4 {
            numbers[count] = value;
        }
        count += 1;
    }
    match (count, numbers) {
        (4, [sx, sy, gx, gy]) => Ok((Cell::new(sx, sy), Cell::new(gx, gy))),
        _ => Err(LineError::Count(count)),
    }
}

/// At most [`ECHO`] characters of `word`, marked when cut.
fn echo(word: &str) -> String {
    match word.char_indices().nth(ECHO) {
        Some((at, _)) => format!("{}...", &word[..at]),
        None => word.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lines(input: &[u8]) -> Vec<Line> {
        let mut reader = std::io::BufReader::with_capacity(16, input);
        std::iter::from_fn(|| read_line(&mut reader).unwrap()).collect()
    }

    #[test]
    fn lines_are_bounded_and_bad_bytes_cost_one_line() {
        let mut input = b"0 0 0 2\n\xff\n".to_vec();
        input.extend(std::iter::repeat_n(b'7', MAX_LINE + 1));
        input.extend(b"\n0 0 0 1\r\nlast");
        assert_eq!(
            lines(&input),
            [
                Line::Text("0 0 0 2".into()),
                Line::NotText,
                Line::TooLong,
                Line::Text("0 0 0 1".into()),
                Line::Text("last".into()),
            ]
        );
        // A line of exactly the limit is still a line.
        let exact = vec![b'1'; MAX_LINE];
        assert_eq!(lines(&exact), [Line::Text("1".repeat(MAX_LINE))]);
    }

    #[test]
    fn queries_parse_and_bad_tokens_are_echoed_short() {
        assert_eq!(
            parse_query(" 1 2\t3 4 "),
            Ok((Cell::new(1, 2), Cell::new(3, 4)))
        );
        assert_eq!(parse_query("1 2 3"), Err(LineError::Count(3)));
        assert_eq!(parse_query("1 2 3 4 5"), Err(LineError::Count(5)));
        let long = "x".repeat(10_000);
        let Err(LineError::Coordinate(echoed)) = parse_query(&long) else {
            panic!("a bad token is refused");
        };
        assert_eq!(echoed, format!("{}...", "x".repeat(ECHO)));
        assert!(parse_query("-1 0 0 0").is_err());
    }
}
