//! Positions: the protocol's (line, UTF-16 column) against byte offsets into a text.

use lsp_types::{Position, Range};

/// The byte offsets at which the lines of a text start.
#[derive(Debug, Clone)]
pub struct Lines {
    starts: Vec<usize>,
}

impl Lines {
    /// The line starts of `text`.
    pub fn new(text: &str) -> Lines {
        let mut starts = vec![0];
        starts.extend(text.match_indices('\n').map(|(i, _)| i + 1));
        Lines { starts }
    }

    /// The protocol position of byte `offset` (clamped to the text, moved back to a
    /// character boundary).
    pub fn position(&self, text: &str, offset: usize) -> Position {
        let mut offset = offset.min(text.len());
        while !text.is_char_boundary(offset) {
            offset -= 1;
        }
        let line = self.starts.partition_point(|&s| s <= offset) - 1;
        let col: usize = text[self.starts[line]..offset]
            .chars()
            .map(char::len_utf16)
            .sum();
        Position::new(line as u32, col as u32)
    }

    /// The byte offset of a protocol position (a column past the line's end is its end; a
    /// line past the last is the text's end).
    pub fn offset(&self, text: &str, pos: Position) -> usize {
        let Some(&start) = self.starts.get(pos.line as usize) else {
            return text.len();
        };
        let end = self
            .starts
            .get(pos.line as usize + 1)
            .map_or(text.len(), |&e| e.saturating_sub(1));
        let mut units = 0usize;
        for (i, c) in text[start..end].char_indices() {
            if units >= pos.character as usize {
                return start + i;
            }
            units += c.len_utf16();
        }
        end
    }

    /// The protocol range of a byte range.
    pub fn range(&self, text: &str, span: std::ops::Range<usize>) -> Range {
        Range::new(
            self.position(text, span.start),
            self.position(text, span.end),
        )
    }
}

/// A `file://` URI's path, percent-decoded; `None` for another scheme.
pub fn uri_path(uri: &str) -> Option<std::path::PathBuf> {
    let rest = uri.strip_prefix("file://")?;
    // `file:///path` (empty authority) or `file://localhost/path`
    let rest = rest.strip_prefix("localhost").unwrap_or(rest);
    let bytes = rest.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' && i + 2 < bytes.len() + 1 {
            let hex = rest
                .get(i + 1..i + 3)
                .and_then(|h| u8::from_str_radix(h, 16).ok());
            if let Some(b) = hex {
                out.push(b);
                i += 3;
                continue;
            }
        }
        out.push(bytes[i]);
        i += 1;
    }
    String::from_utf8(out).ok().map(std::path::PathBuf::from)
}

/// The `file://` URI of an absolute path, percent-encoding what a URI path cannot hold.
pub fn path_uri(path: &std::path::Path) -> String {
    let mut s = String::from("file://");
    for b in path.to_string_lossy().bytes() {
        if b.is_ascii_alphanumeric() || b"/-._~".contains(&b) {
            s.push(b as char);
        } else {
            s.push_str(&format!("%{b:02X}"));
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn positions_count_utf16_units_and_round_trip() {
        let text = "ab\nτ𝄞x\n\nend";
        let l = Lines::new(text);
        // `x` is after τ (1 unit, 2 bytes) and 𝄞 (2 units, 4 bytes)
        let x = text.find('x').unwrap();
        assert_eq!(l.position(text, x), Position::new(1, 3));
        assert_eq!(l.offset(text, Position::new(1, 3)), x);
        assert_eq!(
            l.offset(text, Position::new(1, 99)),
            text.find("\n\n").unwrap()
        );
        assert_eq!(l.offset(text, Position::new(9, 0)), text.len());
        assert_eq!(l.position(text, text.len()), Position::new(3, 3));
        for off in 0..=text.len() {
            if text.is_char_boundary(off) {
                assert_eq!(l.offset(text, l.position(text, off)), off, "{off}");
            }
        }
    }

    #[test]
    fn uris_and_paths() {
        let p = std::path::Path::new("/tmp/a world/ü.tw");
        let u = path_uri(p);
        assert_eq!(u, "file:///tmp/a%20world/%C3%BC.tw");
        assert_eq!(uri_path(&u).as_deref(), Some(p));
        assert_eq!(uri_path("untitled:1"), None);
    }
}
