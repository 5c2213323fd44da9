//! One odometry sample and its line on the wire.

use scan::Pose2;
use serde::Serialize;

/// One odometry reading: where the robot was at a time.
///
/// On the wire it is one JSON object per line (or per datagram):
///
/// ```json
/// {"t_s": 1734451200.125, "x_m": 1.25, "y_m": -0.40, "yaw_deg": 3.5}
/// ```
///
/// with optional `v_mps` (forward speed) and `w_dps` (turn rate, degrees a
/// second, counter-clockwise positive), and optional `scenario_t_s`, the
/// simulated scenario's own clock at that moment (the virtual robot of
/// `lms200 serve` sends it, so that a judge knows where the robot truly
/// was). `t_s` is the host's wall clock in Unix seconds. Other keys are
/// ignored, so that a feed may carry more.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct OdomSample {
    /// The host's wall clock, Unix seconds.
    pub t_s: f64,
    /// The pose: x and y in metres, yaw in radians (on the wire, degrees).
    pub pose: Pose2,
    /// Forward speed, m/s, if sent.
    pub v_mps: Option<f64>,
    /// Turn rate, degrees a second, if sent.
    pub w_dps: Option<f64>,
    /// The scenario's clock, seconds, if sent by a simulated robot.
    pub scenario_t_s: Option<f64>,
}

/// Why a line is not an odometry sample.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum LineError {
    /// Not a JSON object with the fields of a sample.
    #[error("column {column}: {message}")]
    Malformed {
        /// 1-based column of the first bad character.
        column: usize,
        /// What is wrong.
        message: String,
    },
    /// A field is NaN, infinite or null.
    #[error("`{field}` is not a finite number")]
    NonFinite {
        /// The field.
        field: &'static str,
    },
}

/// JSON writers that do not refuse NaN write these bare words (Python's
/// `json` does); JSON has no such tokens, so a line with one is counted as
/// non-finite rather than malformed.
const NON_FINITE_WORDS: [&str; 3] = ["NaN", "Infinity", "-Infinity"];

/// Parses one line (surrounding white space allowed).
///
/// ```
/// let s = odom::parse_line(r#"{"t_s": 1734451200.125, "x_m": 1.25, "y_m": -0.40, "yaw_deg": 90}"#).unwrap();
/// assert_eq!(s.pose.x, 1.25);
/// assert!((s.pose.yaw - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
/// assert!(odom::parse_line(r#"{"t_s": 1, "x_m": NaN, "y_m": 0, "yaw_deg": 0}"#).is_err());
/// ```
pub fn parse_line(line: &str) -> Result<OdomSample, LineError> {
    let value: serde_json::Value = serde_json::from_str(line.trim()).map_err(|e| {
        match NON_FINITE_WORDS
            .iter()
            .filter(|w| contains_word(line, w))
            .find_map(|w| field_before(line, w))
        {
            Some(field) => LineError::NonFinite { field },
            None => LineError::Malformed {
                column: column_of(line, &e),
                message: e.to_string(),
            },
        }
    })?;
    let Some(object) = value.as_object() else {
        return Err(LineError::Malformed {
            column: 1,
            message: "not a JSON object".into(),
        });
    };
    let optional = |field: &'static str| match object.get(field) {
        None => Ok(None),
        Some(serde_json::Value::Number(n)) => match n.as_f64() {
            Some(v) if v.is_finite() => Ok(Some(v)),
            _ => Err(LineError::NonFinite { field }),
        },
        Some(serde_json::Value::Null) => Err(LineError::NonFinite { field }),
        Some(_) => Err(LineError::Malformed {
            column: 1,
            message: format!("`{field}` is not a number"),
        }),
    };
    let required = |field: &'static str| {
        optional(field)?.ok_or_else(|| LineError::Malformed {
            column: 1,
            message: format!("missing `{field}`"),
        })
    };
    Ok(OdomSample {
        t_s: required("t_s")?,
        pose: Pose2::new(
            required("x_m")?,
            required("y_m")?,
            required("yaw_deg")?.to_radians(),
        ),
        v_mps: optional("v_mps")?,
        w_dps: optional("w_dps")?,
        scenario_t_s: optional("scenario_t_s")?,
    })
}

/// True when `word` stands in `line` as a bare token (not inside a name).
fn contains_word(line: &str, word: &str) -> bool {
    line.match_indices(word).any(|(i, _)| {
        let before = line[..i].chars().next_back();
        let after = line[i + word.len()..].chars().next();
        let bare = |c: Option<char>| c.is_none_or(|c| !c.is_alphanumeric() && c != '"');
        bare(before) && bare(after)
    })
}

/// The known field whose value is `word`, if the line says `"field": word`.
fn field_before(line: &str, word: &str) -> Option<&'static str> {
    const FIELDS: [&str; 7] = [
        "t_s",
        "x_m",
        "y_m",
        "yaw_deg",
        "v_mps",
        "w_dps",
        "scenario_t_s",
    ];
    FIELDS.into_iter().find(|f| {
        line.match_indices(&format!("\"{f}\"")).any(|(i, m)| {
            let rest = line[i + m.len()..].trim_start();
            rest.strip_prefix(':')
                .is_some_and(|v| v.trim_start().starts_with(word))
        })
    })
}

/// serde_json's 1-based column, counted in characters of the untrimmed line.
fn column_of(line: &str, e: &serde_json::Error) -> usize {
    let leading = line.len() - line.trim_start().len();
    e.column().max(1) + line[..leading].chars().count()
}

/// The wire form of a sample (one line, without its newline).
#[derive(Serialize)]
struct WireOut {
    t_s: f64,
    x_m: f64,
    y_m: f64,
    yaw_deg: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    v_mps: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    w_dps: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    scenario_t_s: Option<f64>,
}

impl OdomSample {
    /// A sample of `pose` at `t_s`, without speeds or a scenario clock.
    pub fn new(t_s: f64, pose: Pose2) -> OdomSample {
        OdomSample {
            t_s,
            pose,
            v_mps: None,
            w_dps: None,
            scenario_t_s: None,
        }
    }

    /// The sample as one JSON line, without the newline; [`parse_line`]
    /// reads it back (to the microsecond and the micrometre).
    pub fn to_line(&self) -> String {
        let r = |x: f64, scale: f64| (x * scale).round() / scale;
        let out = WireOut {
            t_s: r(self.t_s, 1e6),
            x_m: r(self.pose.x, 1e6),
            y_m: r(self.pose.y, 1e6),
            yaw_deg: r(self.pose.yaw.to_degrees(), 1e6),
            v_mps: self.v_mps.map(|v| r(v, 1e6)),
            w_dps: self.w_dps.map(|w| r(w, 1e6)),
            scenario_t_s: self.scenario_t_s.map(|t| r(t, 1e6)),
        };
        serde_json::to_string(&out).unwrap_or_default()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_issue_example_parses() {
        let s = parse_line(
            r#"{"t_s": 1734451200.125, "x_m": 1.25, "y_m": -0.40, "yaw_deg": 3.5, "v_mps": 0.5, "w_dps": -2}"#,
        )
        .unwrap();
        assert_eq!(s.t_s, 1734451200.125);
        assert_eq!(s.pose.y, -0.40);
        assert!((s.pose.yaw.to_degrees() - 3.5).abs() < 1e-12);
        assert_eq!(
            (s.v_mps, s.w_dps, s.scenario_t_s),
            (Some(0.5), Some(-2.0), None)
        );
    }

    #[test]
    fn non_finite_values_are_named() {
        for (line, field) in [
            (r#"{"t_s": 1, "x_m": NaN, "y_m": 0, "yaw_deg": 0}"#, "x_m"),
            (
                r#"{"t_s": 1, "x_m": 0, "y_m": Infinity, "yaw_deg": 0}"#,
                "y_m",
            ),
            (
                r#"{"t_s": 1, "x_m": 0, "y_m": 0, "yaw_deg": -Infinity}"#,
                "yaw_deg",
            ),
            (r#"{"t_s": null, "x_m": 0, "y_m": 0, "yaw_deg": 0}"#, "t_s"),
            (r#"{"t_s": 1e999, "x_m": 0, "y_m": 0, "yaw_deg": 0}"#, "t_s"),
        ] {
            match parse_line(line) {
                Err(LineError::NonFinite { field: f }) => assert_eq!(f, field, "{line}"),
                // serde_json refuses 1e999 as out of range: malformed is
                // acceptable for it, but not for the others.
                Err(LineError::Malformed { .. }) if line.contains("1e999") => {}
                other => panic!("{line}: {other:?}"),
            }
        }
    }

    #[test]
    fn malformed_lines_say_where() {
        let e = parse_line(r#"  {"t_s": 1, "x_m": 0 "y_m": 0}"#).unwrap_err();
        let LineError::Malformed { column, .. } = e else {
            panic!("{e:?}")
        };
        // The missing comma: the `"` of "y_m" is the 23rd character.
        assert_eq!(column, 23);
        assert!(matches!(
            parse_line(r#"{"t_s": 1, "x_m": 0, "y_m": 0}"#),
            Err(LineError::Malformed { message, .. }) if message.contains("yaw_deg")
        ));
        assert!(parse_line(r#"{"t_s": "1", "x_m": 0, "y_m": 0, "yaw_deg": 0}"#).is_err());
        assert!(parse_line("").is_err());
        assert!(parse_line("[1, 2, 3]").is_err());
        // A key that only contains a non-finite word is not a NaN.
        assert!(matches!(
            parse_line(r#"{"NaNx": 1"#),
            Err(LineError::Malformed { .. })
        ));
    }

    #[test]
    fn lines_round_trip() {
        let mut s = OdomSample::new(1734451200.125, Pose2::new(1.25, -0.4, 0.3));
        s.v_mps = Some(0.5);
        s.scenario_t_s = Some(12.5);
        let back = parse_line(&s.to_line()).unwrap();
        assert_eq!(back.t_s, s.t_s);
        assert!((back.pose.yaw - s.pose.yaw).abs() < 1e-7);
        assert_eq!(back.v_mps, Some(0.5));
        assert_eq!(back.w_dps, None);
        assert_eq!(back.scenario_t_s, Some(12.5));
    }
}
