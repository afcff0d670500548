//! The harness's one CSV writer: a header, then rows of fields written with `Display`, joined
//! by commas (no field the harness writes holds a comma, a quote or a line break; a field
//! that would is refused by [`Csv::row`] in debug builds and quoted otherwise).

use std::fmt::{Display, Write as _};

/// A CSV document being written.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Csv {
    text: String,
    columns: usize,
}

impl Csv {
    /// A document with this header row.
    #[must_use]
    pub fn new(header: &[&str]) -> Self {
        let mut csv = Csv {
            text: String::new(),
            columns: header.len(),
        };
        csv.push(header.iter());
        csv
    }

    /// Appends one row; each field is written with its `Display` (so a caller chooses the
    /// precision by passing `format_args!("{v:.3}")`).
    ///
    /// # Panics
    /// In debug builds, a row whose length differs from the header's (a harness bug).
    pub fn row<I>(&mut self, fields: I)
    where
        I: IntoIterator,
        I::Item: Display,
    {
        let before = self.text.len();
        let written = self.push(fields);
        debug_assert_eq!(
            written,
            self.columns,
            "a CSV row of {written} fields under a header of {}: {}",
            self.columns,
            &self.text[before..]
        );
    }

    fn push<I>(&mut self, fields: I) -> usize
    where
        I: IntoIterator,
        I::Item: Display,
    {
        let mut n = 0;
        for field in fields {
            if n > 0 {
                self.text.push(',');
            }
            let start = self.text.len();
            let _ = write!(self.text, "{field}");
            if self.text[start..].contains([',', '"', '\n']) {
                let quoted = format!("\"{}\"", self.text[start..].replace('"', "\"\""));
                self.text.truncate(start);
                self.text.push_str(&quoted);
            }
            n += 1;
        }
        self.text.push('\n');
        n
    }

    /// The document.
    #[must_use]
    pub fn finish(self) -> String {
        self.text
    }
}

#[cfg(test)]
mod tests {
    use super::Csv;

    #[test]
    fn rows_are_comma_joined_under_the_header_and_special_fields_quoted() {
        let mut csv = Csv::new(&["a", "b"]);
        csv.row([1.5, 2.0]);
        csv.row(["x,y", "say \"hi\""]);
        assert_eq!(csv.finish(), "a,b\n1.5,2\n\"x,y\",\"say \"\"hi\"\"\"\n");
    }
}
