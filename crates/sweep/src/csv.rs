//! `sweep.csv`: RFC 4180 text, one header line and one line per row in the
//! canonical order, `\n` line ends, written and read with the `csv` crate.
//! A field is quoted (its quotes doubled) when it holds a comma, a quote or
//! a line break.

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
    // Into memory, with every record as long as the header: nothing can fail.
    const IN_MEMORY: &str = "writing equal-length CSV records into memory cannot fail";
    let mut sorted: Vec<&Row> = rows.iter().collect();
    sorted.sort_by(|a, b| a.canonical_cmp(b));
    let mut writer = csv::Writer::from_writer(Vec::new());
    writer.write_record(COLUMNS).expect(IN_MEMORY);
    for row in sorted {
        writer.write_record(row.fields()).expect(IN_MEMORY);
    }
    let bytes = writer.into_inner().expect(IN_MEMORY);
    String::from_utf8(bytes).expect("CSV written from text fields is text")
}

/// Reads rows from CSV text with the sweep's header. Blank lines are
/// skipped, `\r\n` line ends read as `\n`, and a missing final line end
/// is accepted; an unclosed quote is not.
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

/// Splits CSV text into records, each with the line it starts on.
fn records(text: &str) -> Result<Vec<(usize, Vec<String>)>, CsvError> {
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(false)
        .flexible(true)
        .from_reader(text.as_bytes());
    let mut records = Vec::new();
    let mut last_start = 0;
    for record in reader.records() {
        let record = record.map_err(|e| CsvError {
            line: e.position().map_or(1, |p| line_number(p.line())),
            reason: e.to_string(),
        })?;
        let position = record.position();
        last_start = position.map_or(0, |p| p.byte() as usize);
        let line = line_at(text, last_start);
        records.push((line, record.iter().map(str::to_string).collect()));
    }
    // The reader ends a quoted field left open at the end of the text as if
    // it were closed; such a field swallows the rest of the text, so it is in
    // the last record, which then holds an odd number of quotes.
    if let Some((line, _)) = records.last()
        && text.get(last_start..).unwrap_or("").matches('"').count() % 2 == 1
    {
        return Err(CsvError {
            line: *line,
            reason: "a quoted field is not closed".to_string(),
        });
    }
    Ok(records)
}

/// The 1-based line of the first record that starts at or after `byte`
/// (the reader's own line count skips blank lines and `\r\n` pairs).
fn line_at(text: &str, byte: usize) -> usize {
    let rest = text.get(byte..).unwrap_or("");
    let start = byte + rest.len() - rest.trim_start_matches(['\r', '\n']).len();
    1 + text.get(..start).unwrap_or("").matches('\n').count()
}

fn line_number(line: u64) -> usize {
    usize::try_from(line).unwrap_or(usize::MAX)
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
            trials: 8,
            p_all_detected: 0.625,
            min_warning_p05_m: Some(0.0),
            false_positive_fraction_p95: 0.0123,
            phantom_drop_off_cells: 3,
            failing_targets: vec![("water_fountain".to_string(), 3)],
            outcome: "stopped".to_string(),
            collisions: 2,
            stopped_clearance_m: Some(0.375),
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
        // The closed loop's columns come last: outcome, collisions, clearance.
        assert!(
            lines[1].ends_with(",water_fountain:3,stopped,2,0.375"),
            "{}",
            lines[1]
        );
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

    #[test]
    fn errors_name_the_line_across_windows_line_ends_and_blank_lines() {
        let good = write(&[row("a", 0.0, 0.5), row("a", 10.0, 0.5)]);
        let lines: Vec<&str> = good.lines().collect();
        let bad_last = lines[2].replace(",1000,", ",lots,");
        // Header, a blank line, a good row, then the bad one on line 4.
        let text = format!("{}\r\n\r\n{}\r\n{bad_last}\r\n", lines[0], lines[1]);
        let e = read(&text).unwrap_err();
        assert_eq!(e.line, 4, "{e}");
        assert!(e.reason.contains("observed_cells"), "{e}");
        // Blank lines alone are skipped.
        assert_eq!(
            read(&format!("\n{good}\n\n")).unwrap(),
            read(&good).unwrap()
        );
    }

    #[test]
    fn a_quote_left_open_in_the_last_field_is_an_error() {
        let mut last_empty = row("a", 0.0, 0.5);
        last_empty.stopped_clearance_m = None;
        let good = write(&[last_empty]);
        // The row's last field (stopped_clearance_m) is empty: open a quote in it.
        let open = format!("{}\"0.25", good.trim_end());
        let e = read(&open).unwrap_err();
        assert_eq!(
            (e.line, e.reason.as_str()),
            (2, "a quoted field is not closed")
        );
        let closed = format!("{}\"0.250\"\n", good.trim_end());
        assert_eq!(read(&closed).unwrap()[0].stopped_clearance_m, Some(0.25));
    }
}
