//! `sweep.csv`: RFC 4180 text, one header line and one line per row in the
//! canonical order, `\n` line ends.

use crate::row::{COLUMNS, Row};

/// Why CSV text could not be read as sweep rows.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("line {line}: {reason}")]
pub struct CsvError {
    /// 1-based line of the text.
    pub line: usize,
    /// What is wrong.
    pub reason: String,
}

/// The header line (without its line end).
pub fn header() -> String {
    COLUMNS.join(",")
}

/// The CSV text of `rows`, sorted into the canonical order.
pub fn write(rows: &[Row]) -> String {
    let mut sorted: Vec<&Row> = rows.iter().collect();
    sorted.sort_by(|a, b| a.canonical_cmp(b));
    let mut out = header();
    out.push('\n');
    for row in sorted {
        let fields: Vec<String> = row.fields().iter().map(|f| quote(f)).collect();
        out.push_str(&fields.join(","));
        out.push('\n');
    }
    out
}

/// A field as written: quoted (with quotes doubled) when it holds a comma,
/// a quote, a line break or surrounding space.
fn quote(field: &str) -> String {
    let needs = field.contains([',', '"', '\n', '\r']) || field.trim() != field;
    if needs {
        format!("\"{}\"", field.replace('"', "\"\""))
    } else {
        field.to_string()
    }
}

/// Reads rows from CSV text with the sweep's header.
pub fn read(text: &str) -> Result<Vec<Row>, CsvError> {
    let records = records(text)?;
    let Some((header_line, header)) = records.first() else {
        return Err(CsvError {
            line: 1,
            reason: "empty: no header".to_string(),
        });
    };
    if header.len() != COLUMNS.len() || header.iter().zip(COLUMNS).any(|(a, b)| a != b) {
        return Err(CsvError {
            line: *header_line,
            reason: format!(
                "the header is not the sweep's: expected `{}`",
                self::header()
            ),
        });
    }
    records[1..]
        .iter()
        .map(|(line, fields)| {
            if fields.len() != COLUMNS.len() {
                return Err(CsvError {
                    line: *line,
                    reason: format!("{} fields, expected {}", fields.len(), COLUMNS.len()),
                });
            }
            Row::from_fields(fields).map_err(|e| CsvError {
                line: *line,
                reason: e.to_string(),
            })
        })
        .collect()
}

/// Splits CSV text into records, each with the line it starts on. A
/// missing final line end is accepted; an unclosed quote is not.
fn records(text: &str) -> Result<Vec<(usize, Vec<String>)>, CsvError> {
    let mut records = Vec::new();
    let mut fields = Vec::new();
    let mut field = String::new();
    let (mut line, mut start_line) = (1, 1);
    let mut quoted = false;
    let mut chars = text.chars().peekable();
    while let Some(c) = chars.next() {
        match (quoted, c) {
            (true, '"') if chars.peek() == Some(&'"') => {
                chars.next();
                field.push('"');
            }
            (true, '"') => quoted = false,
            (true, c) => {
                line += usize::from(c == '\n');
                field.push(c);
            }
            (false, '"') if field.is_empty() => quoted = true,
            (false, ',') => fields.push(std::mem::take(&mut field)),
            (false, '\r') if chars.peek() == Some(&'\n') => {}
            (false, '\n') => {
                fields.push(std::mem::take(&mut field));
                records.push((start_line, std::mem::take(&mut fields)));
                line += 1;
                start_line = line;
            }
            (false, c) => field.push(c),
        }
    }
    if quoted {
        return Err(CsvError {
            line: start_line,
            reason: "a quoted field is not closed".to_string(),
        });
    }
    if !field.is_empty() || !fields.is_empty() {
        fields.push(field);
        records.push((start_line, fields));
    }
    Ok(records)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(scenario: &str, tilt: f64, height: f64) -> Row {
        Row {
            scenario: scenario.to_string(),
            tilt_deg: tilt,
            height_m: height,
            obstacles: 4,
            detected: 3,
            missed: 1,
            unobservable: 0,
            min_warning_distance_m: None,
            false_positive_cells: 2,
            blind_zone_m: Some(4.875),
            lookahead_m: None,
            speed_mps: 0.5,
            stopping_distance_m: 0.5,
            targets: 2,
            targets_detected: 1,
            in_time: false,
            passed: true,
            observed_cells: 1000,
            ghost_cells: 0,
            nearest_target: None,
            undetected_targets: vec!["water_fountain".to_string()],
            late_targets: vec![],
        }
    }

    #[test]
    fn rows_are_written_sorted_and_read_back_unchanged() {
        let rows = vec![
            row("b", 0.0, 0.5),
            row("a", 20.0, 0.5),
            row("a", 5.0, 1.1),
            row("a", 5.0, 0.5),
        ];
        let text = write(&rows);
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines[0], header());
        assert!(lines[1].starts_with(
            "a,5.000,0.500,4,3,1,0,,2,4.875,,0.500,0.500,2,1,false,true,1000,0,,water_fountain,"
        ));
        assert!(lines[2].starts_with("a,5.000,1.100,"));
        assert!(lines[3].starts_with("a,20.000,0.500,"));
        assert!(lines[4].starts_with("b,0.000,"));
        let back = read(&text).unwrap();
        assert_eq!(write(&back), text);
        assert_eq!(back[0], row("a", 5.0, 0.5));
    }

    #[test]
    fn awkward_names_are_quoted_and_survive() {
        let rows = vec![row("hall, \"north\"", 10.0, 1.0), row(" lead", 10.0, 1.0)];
        let text = write(&rows);
        assert!(text.contains("\"hall, \"\"north\"\"\""), "{text}");
        let back = read(&text).unwrap();
        assert_eq!(back[0].scenario, " lead");
        assert_eq!(back[1].scenario, "hall, \"north\"");
    }

    #[test]
    fn broken_csv_names_the_line() {
        let good = write(&[row("a", 0.0, 0.5)]);
        let e = read("").unwrap_err();
        assert_eq!(e.line, 1);
        let e = read("scenario,tilt\n").unwrap_err();
        assert!(e.reason.contains("header"), "{e}");
        let truncated = &good[..good.len() - 20];
        let e = read(truncated).unwrap_err();
        assert_eq!(e.line, 2);
        assert!(e.reason.contains("fields"), "{e}");
        let bad = good.replace(",1000,", ",lots,");
        let e = read(&bad).unwrap_err();
        assert_eq!(
            (e.line, e.reason.as_str()),
            (2, "column `observed_cells`: `lots` is not a whole number")
        );
        let e = read(&format!("{}\n\"open", header())).unwrap_err();
        assert_eq!(
            (e.line, e.reason.as_str()),
            (2, "a quoted field is not closed")
        );
        let nan = good.replace(",4.875,", ",NaN,");
        assert!(read(&nan).unwrap_err().reason.contains("blind_zone_m"));
        // Windows line ends read the same.
        assert_eq!(
            read(&good.replace('\n', "\r\n")).unwrap(),
            read(&good).unwrap()
        );
    }
}
