//! Typed, position-aware views of a parsed TOML document.

use std::cell::RefCell;
use std::ops::Range;

use toml::Spanned;
use toml::de::{DeTable, DeValue};

use crate::number::{to_f64, to_i64};
use crate::{Check, Document, Error, Errors};

/// The longest quotation of source text in a message.
const SNIPPET_CHARS: usize = 40;

/// A parsed document and the errors found while reading it.
///
/// Getters on [`Table`] and [`Value`] record what is wrong here and go on,
/// so one pass reports every problem in a file; [`Reader::finish`] hands
/// them over.
#[derive(Debug)]
pub struct Reader<'d> {
    doc: &'d Document,
    root: Spanned<DeTable<'d>>,
    errors: RefCell<Vec<Error>>,
}

impl<'d> Reader<'d> {
    pub(crate) fn new(doc: &'d Document, root: Spanned<DeTable<'d>>) -> Reader<'d> {
        Reader {
            doc,
            root,
            errors: RefCell::new(Vec::new()),
        }
    }

    /// The document being read.
    pub fn document(&self) -> &'d Document {
        self.doc
    }

    /// The top-level table, described in messages as "the top level".
    pub fn root(&self) -> Table<'_> {
        Table::new(self, self.root.get_ref(), 0..0, "the top level".to_string())
    }

    /// Records an error at the start of `span`.
    pub fn error(&self, span: Range<usize>, message: impl Into<String>) {
        let error = self.doc.error_at(span, message);
        self.errors.borrow_mut().push(error);
    }

    /// Whether any error has been recorded so far.
    pub fn has_errors(&self) -> bool {
        !self.errors.borrow().is_empty()
    }

    /// The errors recorded, if any, sorted by position.
    pub fn finish(self) -> Result<(), Errors> {
        let errors = self.errors.into_inner();
        if errors.is_empty() {
            Ok(())
        } else {
            Err(Errors::new(errors))
        }
    }

    fn snippet(&self, span: &Range<usize>) -> String {
        self.doc.snippet(span.clone(), SNIPPET_CHARS)
    }
}

/// A key as written in the file.
#[derive(Clone, Debug)]
pub struct Key<'a> {
    /// The key's name (unquoted).
    pub name: &'a str,
    /// Where the key is written.
    pub span: Range<usize>,
}

/// A table of the document (the top level, a `[header]` table, an entry of
/// an `[[array]]`, or an inline `{ ... }`), with getters that record which
/// keys were asked for.
///
/// Call [`Table::finish`] when done: every key in the table that no getter
/// asked for is reported as unknown, by name, with the keys that would
/// have been understood.
#[derive(Debug)]
#[must_use = "call finish() so unknown keys are reported"]
pub struct Table<'a> {
    reader: &'a Reader<'a>,
    table: &'a DeTable<'a>,
    span: Range<usize>,
    context: String,
    queried: RefCell<Vec<String>>,
}

impl<'a> Table<'a> {
    fn new(
        reader: &'a Reader<'a>,
        table: &'a DeTable<'a>,
        span: Range<usize>,
        context: String,
    ) -> Table<'a> {
        Table {
            reader,
            table,
            span,
            context,
            queried: RefCell::new(Vec::new()),
        }
    }

    /// How messages name this table, e.g. "obstacle `t1`".
    pub fn context(&self) -> &str {
        &self.context
    }

    /// Renames the table in messages (once its id is known, say).
    pub fn set_context(&mut self, context: impl Into<String>) {
        self.context = context.into();
    }

    /// Where the table starts: its `[header]`, its `{`, or the file's start.
    pub fn span(&self) -> Range<usize> {
        self.span.clone()
    }

    /// The reader this table belongs to.
    pub fn reader(&self) -> &'a Reader<'a> {
        self.reader
    }

    /// Records an error at the table's start.
    pub fn error(&self, message: impl Into<String>) {
        self.reader.error(self.span(), message);
    }

    /// Whether the key is present (and marks it as known).
    pub fn contains(&self, key: &str) -> bool {
        self.mark(key);
        self.lookup(key).is_some()
    }

    /// The value of a key, if present (and marks the key as known).
    pub fn get(&self, key: &str) -> Option<Value<'a>> {
        self.mark(key);
        self.lookup(key)
            .map(|value| Value::new(self.reader, value, format!("`{key}`")))
    }

    /// The value of a key that must be present: a missing key is an error
    /// at the table's start.
    pub fn req(&self, key: &str) -> Option<Value<'a>> {
        let value = self.get(key);
        if value.is_none() {
            self.error(format!("missing key `{key}` in {}", self.context));
        }
        value
    }

    /// Every key and value of the table, in file order (all marked known);
    /// for tables whose keys are names chosen by the user.
    pub fn entries(&self) -> Vec<(Key<'a>, Value<'a>)> {
        let mut entries: Vec<_> = self
            .table
            .iter()
            .map(|(key, value)| {
                self.mark(key.get_ref());
                let name: &'a str = key.get_ref();
                let key = Key {
                    name,
                    span: key.span(),
                };
                let value = Value::new(self.reader, value, format!("`{name}`"));
                (key, value)
            })
            .collect();
        entries.sort_by_key(|(key, _)| key.span.start);
        entries
    }

    /// A required number passing `check`.
    pub fn req_f64(&self, key: &str, check: Check) -> Option<f64> {
        self.req(key)?.f64(check)
    }

    /// An optional number passing `check` (`None` when absent or wrong).
    pub fn opt_f64(&self, key: &str, check: Check) -> Option<f64> {
        self.get(key)?.f64(check)
    }

    /// A number passing `check`, or `default` when absent (or wrong: the
    /// error is recorded and reading goes on with the default).
    pub fn f64_or(&self, key: &str, default: f64, check: Check) -> f64 {
        self.opt_f64(key, check).unwrap_or(default)
    }

    /// A required integer in `min..=max`.
    pub fn req_i64(&self, key: &str, min: i64, max: i64) -> Option<i64> {
        self.req(key)?.i64(min, max)
    }

    /// An integer in `min..=max`, or `default` when absent (or wrong).
    pub fn i64_or(&self, key: &str, default: i64, min: i64, max: i64) -> i64 {
        self.get(key)
            .and_then(|v| v.i64(min, max))
            .unwrap_or(default)
    }

    /// A required string.
    pub fn req_str(&self, key: &str) -> Option<&'a str> {
        self.req(key)?.str()
    }

    /// An optional string (`None` when absent or not a string).
    pub fn opt_str(&self, key: &str) -> Option<&'a str> {
        self.get(key)?.str()
    }

    /// A boolean, or `default` when absent (or wrong).
    pub fn bool_or(&self, key: &str, default: bool) -> bool {
        self.get(key).and_then(|v| v.bool()).unwrap_or(default)
    }

    /// A required string that must be one of `choices`.
    pub fn req_choice(&self, key: &str, choices: &[&'static str]) -> Option<&'static str> {
        self.req(key)?.choice(choices)
    }

    /// A string that must be one of `choices`, or `default` when absent (or wrong).
    pub fn choice_or(
        &self,
        key: &str,
        choices: &[&'static str],
        default: &'static str,
    ) -> &'static str {
        self.get(key)
            .and_then(|v| v.choice(choices))
            .unwrap_or(default)
    }

    /// A required `[x, y]` whose coordinates pass `check`.
    pub fn req_point2(&self, key: &str, check: Check) -> Option<[f64; 2]> {
        self.req(key)?.point2(check)
    }

    /// An optional `[x, y]`.
    pub fn opt_point2(&self, key: &str, check: Check) -> Option<[f64; 2]> {
        self.get(key)?.point2(check)
    }

    /// A required `[x, y, z]` whose coordinates pass `check`.
    pub fn req_point3(&self, key: &str, check: Check) -> Option<[f64; 3]> {
        self.req(key)?.point3(check)
    }

    /// An optional `[x, y, z]`.
    pub fn opt_point3(&self, key: &str, check: Check) -> Option<[f64; 3]> {
        self.get(key)?.point3(check)
    }

    /// A required array of at least `min_len` points `[x, y]`.
    pub fn req_points2(&self, key: &str, min_len: usize, check: Check) -> Option<Vec<[f64; 2]>> {
        self.req(key)?.points2(min_len, check)
    }

    /// A required sub-table, named `context` in messages.
    pub fn req_table(&self, key: &str, context: impl Into<String>) -> Option<Table<'a>> {
        self.req(key)?.table(context)
    }

    /// An optional sub-table, named `context` in messages.
    pub fn opt_table(&self, key: &str, context: impl Into<String>) -> Option<Table<'a>> {
        self.get(key)?.table(context)
    }

    /// The tables of an array of tables (`[[key]]` or `key = [{..}, {..}]`);
    /// none when the key is absent. Each is named "`key` #n" (1-based) in
    /// messages until renamed with [`Table::set_context`].
    pub fn tables(&self, key: &str) -> Vec<Table<'a>> {
        let Some(value) = self.get(key) else {
            return Vec::new();
        };
        let Some(items) = value.array() else {
            return Vec::new();
        };
        items
            .into_iter()
            .enumerate()
            .filter_map(|(i, item)| item.table(format!("`{key}` #{}", i + 1)))
            .collect()
    }

    /// Reports every key that no getter asked for, by name, with a
    /// suggestion when one of the known keys is close.
    pub fn finish(self) {
        let queried = self.queried.borrow();
        let mut unknown: Vec<_> = self
            .table
            .iter()
            .filter(|(key, _)| !queried.iter().any(|q| q == key.get_ref().as_ref()))
            .collect();
        unknown.sort_by_key(|(key, _)| key.span().start);
        for (key, _) in unknown {
            let name = key.get_ref();
            let mut message = format!("unknown key `{name}` in {}", self.context);
            if let Some(near) = nearest(name, &queried) {
                message.push_str(&format!(" (did you mean `{near}`?)"));
            }
            if queried.is_empty() {
                message.push_str("; this table takes no keys");
            } else {
                let expected: Vec<String> = queried.iter().map(|q| format!("`{q}`")).collect();
                message.push_str(&format!("; expected one of: {}", expected.join(", ")));
            }
            self.reader.error(key.span(), message);
        }
    }

    fn mark(&self, key: &str) {
        let mut queried = self.queried.borrow_mut();
        if !queried.iter().any(|q| q == key) {
            queried.push(key.to_string());
        }
    }

    fn lookup(&self, key: &str) -> Option<&'a Spanned<DeValue<'a>>> {
        self.table.get(key)
    }
}

/// The known key closest to a misspelt one, if any is close: the fewest
/// character edits (Levenshtein), at most a third of the name's length
/// (but 2 for short names); the first known key on a tie.
fn nearest<'q>(name: &str, known: &'q [String]) -> Option<&'q str> {
    let limit = (name.chars().count() / 3).max(2);
    known
        .iter()
        .map(|k| (strsim::levenshtein(name, k), k))
        .filter(|(d, _)| *d <= limit)
        .min_by_key(|(d, _)| *d)
        .map(|(_, k)| k.as_str())
}

/// One value of the document, with its position and its name in messages
/// ("`height_m`", "`path[2]`").
///
/// The typed accessors return `None` and record an error at the value when
/// it has the wrong type or fails its check.
#[derive(Clone, Debug)]
pub struct Value<'a> {
    reader: &'a Reader<'a>,
    value: &'a DeValue<'a>,
    span: Range<usize>,
    name: String,
}

impl<'a> Value<'a> {
    fn new(reader: &'a Reader<'a>, value: &'a Spanned<DeValue<'a>>, name: String) -> Value<'a> {
        Value {
            reader,
            value: value.get_ref(),
            span: value.span(),
            name,
        }
    }

    /// Where the value is written.
    pub fn span(&self) -> Range<usize> {
        self.span.clone()
    }

    /// The value's name in messages, e.g. "`walk.path[1]`".
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The value's TOML type: "string", "integer", "float", "boolean",
    /// "datetime", "array" or "table" (for values that may take one of
    /// several types).
    pub fn type_name(&self) -> &'static str {
        self.value.type_str()
    }

    /// The parsed TOML value, for anything the typed accessors do not cover.
    pub fn raw(&self) -> &'a DeValue<'a> {
        self.value
    }

    /// Records an error at this value.
    pub fn error(&self, message: impl Into<String>) {
        self.reader.error(self.span(), message);
    }

    /// Records "`name` COMPLAINT, found SOURCE-TEXT" (the value quoted from the file).
    pub fn complain(&self, complaint: &str) {
        let found = self.reader.snippet(&self.span);
        self.error(format!("{} {complaint}, found {found}", self.name));
    }

    /// The value as a string.
    pub fn str(&self) -> Option<&'a str> {
        match self.value {
            DeValue::String(s) => Some(s.as_ref()),
            other => {
                self.error(format!(
                    "{} must be a string, found {}",
                    self.name,
                    other.type_str()
                ));
                None
            }
        }
    }

    /// The value as a boolean.
    pub fn bool(&self) -> Option<bool> {
        match self.value {
            DeValue::Boolean(b) => Some(*b),
            other => {
                self.error(format!(
                    "{} must be true or false, found {}",
                    self.name,
                    other.type_str()
                ));
                None
            }
        }
    }

    /// The value as a number (integer or float) that passes `check`.
    pub fn f64(&self, check: Check) -> Option<f64> {
        let number = match to_f64(self.value) {
            Ok(number) => number,
            Err(why) => {
                self.error(format!("{} {why}", self.name));
                return None;
            }
        };
        match check.test(number) {
            Ok(()) => Some(number),
            Err(why) => {
                self.complain(&why);
                None
            }
        }
    }

    /// The value as an integer in `min..=max`.
    pub fn i64(&self, min: i64, max: i64) -> Option<i64> {
        let number = match to_i64(self.value) {
            Ok(number) => number,
            Err(why) => {
                self.error(format!("{} {why}", self.name));
                return None;
            }
        };
        if (min..=max).contains(&number) {
            Some(number)
        } else {
            self.complain(&format!("must be an integer from {min} to {max}"));
            None
        }
    }

    /// The value as a string that must be one of `choices`.
    pub fn choice(&self, choices: &[&'static str]) -> Option<&'static str> {
        let s = self.str()?;
        let found = choices.iter().copied().find(|c| *c == s);
        if found.is_none() {
            let list: Vec<String> = choices.iter().map(|c| format!("\"{c}\"")).collect();
            self.error(format!(
                "{} must be one of {}, found \"{s}\"",
                self.name,
                list.join(", ")
            ));
        }
        found
    }

    /// The value as an array of values named "`name[i]`" (0-based).
    pub fn array(&self) -> Option<Vec<Value<'a>>> {
        match self.value {
            DeValue::Array(items) => Some(
                items
                    .iter()
                    .enumerate()
                    .map(|(i, item)| Value::new(self.reader, item, self.element_name(i)))
                    .collect(),
            ),
            other => {
                self.error(format!(
                    "{} must be an array, found {}",
                    self.name,
                    other.type_str()
                ));
                None
            }
        }
    }

    /// The value as a table, named `context` in messages.
    pub fn table(&self, context: impl Into<String>) -> Option<Table<'a>> {
        match self.value {
            DeValue::Table(table) => {
                Some(Table::new(self.reader, table, self.span(), context.into()))
            }
            other => {
                self.error(format!(
                    "{} must be a table, found {}",
                    self.name,
                    other.type_str()
                ));
                None
            }
        }
    }

    /// The value as `N` numbers `[a, b, ...]`, each passing `check`.
    pub fn numbers<const N: usize>(&self, check: Check) -> Option<[f64; N]> {
        let shape = || {
            let letters = ["x", "y", "z", "w"];
            let names: Vec<&str> = (0..N)
                .map(|i| letters.get(i).copied().unwrap_or("_"))
                .collect();
            format!("must be an array of {N} numbers [{}]", names.join(", "))
        };
        let Some(items) = self.array_quiet() else {
            self.complain(&shape());
            return None;
        };
        if items.len() != N {
            self.complain(&shape());
            return None;
        }
        let mut out = [0.0; N];
        let mut ok = true;
        for (slot, item) in out.iter_mut().zip(items) {
            match item.f64(check) {
                Some(v) => *slot = v,
                None => ok = false,
            }
        }
        ok.then_some(out)
    }

    /// The value as a point `[x, y]`.
    pub fn point2(&self, check: Check) -> Option<[f64; 2]> {
        self.numbers::<2>(check)
    }

    /// The value as a point `[x, y, z]`.
    pub fn point3(&self, check: Check) -> Option<[f64; 3]> {
        self.numbers::<3>(check)
    }

    /// The value as an array of at least `min_len` points `[x, y]`.
    pub fn points2(&self, min_len: usize, check: Check) -> Option<Vec<[f64; 2]>> {
        let items = self.array()?;
        if items.len() < min_len {
            self.complain(&format!("must hold at least {min_len} points [x, y]"));
            return None;
        }
        let points: Vec<Option<[f64; 2]>> = items.iter().map(|p| p.point2(check)).collect();
        points.into_iter().collect()
    }

    fn array_quiet(&self) -> Option<Vec<Value<'a>>> {
        match self.value {
            DeValue::Array(_) => self.array(),
            _ => None,
        }
    }

    fn element_name(&self, i: usize) -> String {
        let base = self.name.trim_end_matches('`');
        format!("{base}[{i}]`")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_suggestion_is_at_most_a_third_of_the_name_away_in_characters() {
        // Nine characters allow three edits, not four.
        let known = vec!["abcdefghi".to_string()];
        assert_eq!(nearest("xyzdefghi", &known), Some("abcdefghi"));
        assert_eq!(nearest("wxyzefghi", &known), None);
        // Short names still allow two edits (a swap of two letters).
        let known = vec!["id".to_string()];
        assert_eq!(nearest("di", &known), Some("id"));
        // Edits count characters, not bytes: `é` for `e` is one edit.
        let known = vec!["hohe_m".to_string()];
        assert_eq!(nearest("höhé_m", &known), Some("hohe_m"));
        assert_eq!(nearest("ööéé_m", &known), None);
    }

    #[test]
    fn the_closest_known_key_wins_and_the_first_on_a_tie() {
        let known = vec!["width_m".to_string(), "height_m".to_string()];
        assert_eq!(nearest("heigth_m", &known), Some("height_m"));
        let known = vec!["ab_x".to_string(), "ab_y".to_string()];
        assert_eq!(nearest("ab_z", &known), Some("ab_x"));
    }

    #[test]
    fn a_misspelt_key_gets_a_suggestion_and_far_ones_do_not() {
        let known = vec!["height_m".to_string(), "points".to_string()];
        assert_eq!(nearest("heigth_m", &known), Some("height_m"));
        assert_eq!(nearest("colour", &known), None);
    }
}
