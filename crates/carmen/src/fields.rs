//! One line of a log split into fields, with errors that name the line and field.

use crate::error::CarmenError;

/// A line's fields (the message word is index 0) and where it came from.
pub(crate) struct Fields<'a> {
    name: &'a str,
    line: u64,
    fields: Vec<&'a str>,
}

impl<'a> Fields<'a> {
    /// Splits `text` (line `line` of log `name`) at runs of blanks.
    pub(crate) fn split(name: &'a str, line: u64, text: &'a str) -> Fields<'a> {
        Fields {
            name,
            line,
            fields: text.split_ascii_whitespace().collect(),
        }
    }

    /// The message word (empty for a blank line).
    pub(crate) fn message(&self) -> &'a str {
        self.fields.first().copied().unwrap_or("")
    }

    /// An error unless the line has at least `needed` fields.
    pub(crate) fn need(&self, needed: usize) -> Result<(), CarmenError> {
        if self.fields.len() >= needed {
            return Ok(());
        }
        Err(CarmenError::TooFewFields {
            name: self.name.to_string(),
            line: self.line,
            message: self.message().to_string(),
            found: self.fields.len(),
            needed,
        })
    }

    /// The text of field `i` (0-based), or a too-few-fields error.
    pub(crate) fn text(&self, i: usize) -> Result<&'a str, CarmenError> {
        self.need(i.saturating_add(1))?;
        Ok(self.fields[i])
    }

    /// Field `i` as a finite number.
    pub(crate) fn number(&self, i: usize) -> Result<f64, CarmenError> {
        let text = self.text(i)?;
        match text.parse::<f64>() {
            Ok(x) if x.is_finite() => Ok(x),
            Ok(_) => Err(self.not_a_number(i, "a finite number")),
            Err(_) => Err(self.not_a_number(i, "a number")),
        }
    }

    /// Field `i` as a count (a non-negative whole number).
    pub(crate) fn count(&self, i: usize) -> Result<usize, CarmenError> {
        self.text(i)?
            .parse::<usize>()
            .map_err(|_| self.not_a_number(i, "a count"))
    }

    /// Field `i` as a range: a finite, non-negative number.
    pub(crate) fn range(&self, i: usize) -> Result<f64, CarmenError> {
        let text = self.text(i)?;
        match text.parse::<f64>() {
            Ok(r) if r.is_finite() && r >= 0.0 => Ok(r),
            Ok(_) => Err(CarmenError::BadRange {
                name: self.name.to_string(),
                line: self.line,
                field: i + 1,
                message: self.message().to_string(),
                text: text.to_string(),
            }),
            Err(_) => Err(self.not_a_number(i, "a number")),
        }
    }

    /// `n` ranges starting at field `first`.
    pub(crate) fn ranges(&self, first: usize, n: usize) -> Result<Vec<f64>, CarmenError> {
        (first..first.saturating_add(n))
            .map(|i| self.range(i))
            .collect()
    }

    fn not_a_number(&self, i: usize, expected: &'static str) -> CarmenError {
        CarmenError::NotANumber {
            name: self.name.to_string(),
            line: self.line,
            field: i + 1,
            message: self.message().to_string(),
            text: self.fields.get(i).copied().unwrap_or("").to_string(),
            expected,
        }
    }
}
