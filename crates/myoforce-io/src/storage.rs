//! OpenSim Storage files (`.sto`, `.mot`): a header ending with `endheader`, a tab-separated
//! row of column names starting with `time`, then rows of numbers. Older `.mot` files without
//! `endheader` (name, `nRows=`, `nColumns=`, then the names) are read too.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// A table read from a Storage file.
#[derive(Debug, Clone, PartialEq)]
pub struct Storage {
    /// the first header line (the table's name)
    pub name: String,
    /// `inDegrees=` from the header, if given: `yes` or `y` (any case) is true, anything else
    /// false (OpenSim's reading); see [`crate::motion::in_degrees`] for the rule without it
    pub in_degrees: Option<bool>,
    /// the header's `version=` (0 without one, as OpenSim counts it)
    pub file_version: i64,
    /// column names, without `time`
    pub labels: Vec<String>,
    pub times: Vec<f64>,
    /// one vector per label
    pub columns: Vec<Vec<f64>>,
    /// the file the table was read from (names it in errors)
    pub source: PathBuf,
    /// the 1-based line of the row of column names
    pub labels_line: usize,
    /// what the header says that the data contradict (`nRows`, `nColumns`), and readings of
    /// the header that may surprise (each a whole sentence naming the file)
    pub warnings: Vec<String>,
}

/// The I/O error is part of the message, not a `source()`, so that an error chain (`{:#}`)
/// does not print it twice.
#[derive(Debug, thiserror::Error)]
pub enum StorageError {
    #[error("{path}: cannot read: {error}")]
    Io {
        path: PathBuf,
        error: std::io::Error,
    },
    #[error("{path}, line {line}: {problem}")]
    Parse {
        path: PathBuf,
        line: usize,
        problem: String,
    },
}

/// What the header lines say, read the way OpenSim 4.6's `Storage::parseHeaders` reads them:
/// a line's key runs to its first space, tab or `=`, its value starts after them.
#[derive(Default)]
struct Header {
    in_degrees: Option<bool>,
    file_version: i64,
    rows: Option<String>,
    columns: Option<String>,
}

impl Header {
    fn read(lines: &[&str]) -> Header {
        let mut h = Header::default();
        for l in lines.iter().skip(1) {
            let t = l.trim();
            let key_end = t.find([' ', '\t', '=']).unwrap_or(t.len());
            let (key, rest) = t.split_at(key_end);
            let value = rest.trim_start_matches([' ', '\t', '=']);
            match key {
                "nRows" | "nr" | "datarows" => h.rows = Some(value.to_string()),
                "nColumns" | "nc" | "datacolumns" => h.columns = Some(value.to_string()),
                "version" => h.file_version = leading_integer(value),
                "inDegrees" => {
                    let v = value.to_ascii_lowercase();
                    h.in_degrees = Some(v == "yes" || v == "y");
                }
                "Angles" if h.file_version == 0 => match t {
                    "Angles are in degrees." => h.in_degrees = Some(true),
                    "Angles are in radians." => h.in_degrees = Some(false),
                    _ => {}
                },
                _ => {}
            }
        }
        h
    }

    /// `nRows` and `nColumns` against the table read (OpenSim warns about a wrong
    /// `nColumns`; a wrong `nRows` makes its reader drop or garble rows).
    fn warnings(&self, path: &Path, rows: usize, columns: usize) -> Vec<String> {
        let mut w = Vec::new();
        for (key, said, found, what) in [
            ("nRows", &self.rows, rows, "rows of values follow"),
            (
                "nColumns",
                &self.columns,
                columns,
                "columns are named (time included)",
            ),
        ] {
            let Some(said) = said else { continue };
            if said.trim().parse::<usize>().ok() != Some(found) {
                w.push(format!(
                    "{}: the header says {key}={said} but {found} {what}; the {found} are read (fix or remove {key})",
                    path.display()
                ));
            }
        }
        w
    }
}

/// C's `atoi`: the optional sign and digits a text starts with, 0 without any.
fn leading_integer(text: &str) -> i64 {
    let t = text.trim_start();
    let (sign, digits) = match t.strip_prefix('-') {
        Some(d) => (-1, d),
        None => (1, t.strip_prefix('+').unwrap_or(t)),
    };
    let end = digits
        .find(|c: char| !c.is_ascii_digit())
        .unwrap_or(digits.len());
    digits[..end.min(18)].parse::<i64>().map_or(0, |v| sign * v)
}

impl Storage {
    /// Reads a file.
    pub fn read(path: &Path) -> Result<Storage, StorageError> {
        let text = std::fs::read_to_string(path).map_err(|error| StorageError::Io {
            path: path.to_path_buf(),
            error,
        })?;
        Storage::parse(&text, path)
    }

    /// Reads a result file this program wrote: as [`Storage::read`], but `NaN` is a value
    /// (what a frame that was not solved holds).
    pub fn read_results(path: &Path) -> Result<Storage, StorageError> {
        let text = std::fs::read_to_string(path).map_err(|error| StorageError::Io {
            path: path.to_path_buf(),
            error,
        })?;
        Storage::parse_with(&text, path, true)
    }

    /// Parses text; `path` names the source in errors (and its extension decides the default
    /// of `inDegrees`, see [`crate::motion::in_degrees`]).
    pub fn parse(text: &str, path: &Path) -> Result<Storage, StorageError> {
        Storage::parse_with(text, path, false)
    }

    /// [`Storage::parse`]; with `nan_allowed`, `NaN` is a value (infinities never are).
    fn parse_with(text: &str, path: &Path, nan_allowed: bool) -> Result<Storage, StorageError> {
        let err = |line: usize, problem: String| StorageError::Parse {
            path: path.to_path_buf(),
            line,
            problem,
        };
        let lines: Vec<&str> = text.lines().collect();
        let name = lines
            .first()
            .map(|s| s.trim().to_string())
            .unwrap_or_default();
        // The end of the header: the `endheader` line, or (older `.mot` files) the first line
        // whose first field is "time".
        let header_end = lines
            .iter()
            .position(|l| l.trim().eq_ignore_ascii_case("endheader"));
        let names_line = match header_end {
            Some(i) => i + 1,
            None => {
                lines
                    .iter()
                    .position(|l| l.split_whitespace().next().is_some_and(|f| f.eq_ignore_ascii_case("time")))
                    .ok_or_else(|| err(1, "no 'endheader' line and no row of column names starting with 'time'; is this an OpenSim .sto/.mot file?".into()))?
            }
        };
        let header = Header::read(&lines[..header_end.unwrap_or(names_line)]);
        // Skip blank lines before the names.
        let mut names_line = names_line;
        while names_line < lines.len() && lines[names_line].trim().is_empty() {
            names_line += 1;
        }
        let names: Vec<&str> = lines
            .get(names_line)
            .ok_or_else(|| {
                err(
                    names_line + 1,
                    "the header ends but no row of column names follows".into(),
                )
            })?
            .split('\t')
            .map(|s| s.trim())
            .filter(|s| !s.is_empty())
            .collect();
        let names: Vec<&str> = if names.len() <= 1 {
            lines[names_line].split_whitespace().collect()
        } else {
            names
        };
        if names.first().map(|s| s.eq_ignore_ascii_case("time")) != Some(true) {
            return Err(err(
                names_line + 1,
                format!(
                    "the first column must be 'time', found '{}'",
                    names.first().unwrap_or(&"")
                ),
            ));
        }
        let labels: Vec<String> = names[1..].iter().map(|s| s.to_string()).collect();
        // OpenSim writes files with repeated labels (two force plates' columns in one IK
        // file); they are kept, and a repeated label cannot be looked up (see `column`)
        let (times, columns) = parse_rows(&lines, names_line + 1, &names, path, nan_allowed)?;
        let mut warnings = header.warnings(path, times.len(), labels.len() + 1);
        if header.in_degrees == Some(false) && crate::motion::legacy_mot(path, header.file_version)
        {
            warnings.push(format!(
                "{}: a .mot file without a version line (or version=0) is in degrees for OpenSim 4.6 whatever its inDegrees says; read in degrees as OpenSim does (add version=1 to mean radians)",
                path.display()
            ));
        }
        Ok(Storage {
            name,
            in_degrees: header.in_degrees,
            file_version: header.file_version,
            labels,
            times,
            columns,
            source: path.to_path_buf(),
            labels_line: names_line + 1,
            warnings,
        })
    }

    /// The column labelled `label`; `None` where there is none, or more than one (ambiguous).
    pub fn column(&self, label: &str) -> Option<&[f64]> {
        let mut found = self.labels.iter().enumerate().filter(|(_, l)| *l == label);
        match (found.next(), found.next()) {
            (Some((i, _)), None) => Some(self.columns[i].as_slice()),
            _ => None,
        }
    }

    /// The column labelled `label`, `None` where there is none; an error naming the columns
    /// (1-based, `time` being column 1) where more than one has the label.
    pub fn unique_column(&self, label: &str) -> Result<Option<&[f64]>, StorageError> {
        let found: Vec<usize> = (0..self.labels.len())
            .filter(|&i| self.labels[i] == label)
            .collect();
        match found.as_slice() {
            [] => Ok(None),
            [i] => Ok(Some(self.columns[*i].as_slice())),
            [..] => Err(StorageError::Parse {
                path: self.source.clone(),
                line: self.labels_line,
                problem: {
                    let numbers: Vec<String> = found.iter().map(|i| (i + 2).to_string()).collect();
                    let (last, rest) = numbers.split_last().unwrap_or((&numbers[0], &[]));
                    format!(
                        "columns {} and {last} are {} labelled '{label}'; which one is meant? (rename or remove the others; column 1 is time)",
                        rest.join(", "),
                        if found.len() == 2 { "both" } else { "all" }
                    )
                },
            }),
        }
    }

    /// Whether more than one column is labelled `label`.
    pub fn is_repeated(&self, label: &str) -> bool {
        self.labels.iter().filter(|l| *l == label).count() > 1
    }
}

/// Data rows of a file larger than this many lines are parsed in parallel chunks.
const PARALLEL_ROWS: usize = 4096;

/// The rows from line index `first` on: times and one column per label. A large table is cut
/// into consecutive chunks of lines parsed on their own threads (the machine's cores, at most
/// 4) and joined in order: the same numbers, and the first error by line, as one pass.
fn parse_rows(
    lines: &[&str],
    first: usize,
    names: &[&str],
    path: &Path,
    nan_allowed: bool,
) -> Result<(Vec<f64>, Vec<Vec<f64>>), StorageError> {
    let rows = lines.len().saturating_sub(first);
    let threads = std::thread::available_parallelism()
        .map_or(1, |n| n.get())
        .min(4);
    if rows <= PARALLEL_ROWS || threads < 2 {
        return parse_chunk(lines, (first, lines.len()), names, path, nan_allowed);
    }
    let per = rows.div_ceil(threads);
    let parts: Vec<_> = std::thread::scope(|scope| {
        let handles: Vec<_> = (0..threads)
            .map(|k| {
                let (a, b) = (first + k * per, (first + (k + 1) * per).min(lines.len()));
                scope.spawn(move || parse_chunk(lines, (a, b), names, path, nan_allowed))
            })
            .collect();
        handles
            .into_iter()
            .map(|h| h.join().expect("a parsing thread panicked"))
            .collect()
    });
    let mut times = Vec::with_capacity(rows);
    let mut columns: Vec<Vec<f64>> = (1..names.len()).map(|_| Vec::with_capacity(rows)).collect();
    for part in parts {
        let (t, c) = part?;
        times.extend_from_slice(&t);
        for (all, chunk) in columns.iter_mut().zip(&c) {
            all.extend_from_slice(chunk);
        }
    }
    Ok((times, columns))
}

/// The rows of lines `first..end` (indices; errors give line numbers from 1); `names` the
/// column names, `time` first.
fn parse_chunk(
    lines: &[&str],
    (first, end): (usize, usize),
    names: &[&str],
    path: &Path,
    nan_allowed: bool,
) -> Result<(Vec<f64>, Vec<Vec<f64>>), StorageError> {
    let err = |line: usize, problem: String| StorageError::Parse {
        path: path.to_path_buf(),
        line,
        problem,
    };
    let mut times = Vec::with_capacity(end.saturating_sub(first));
    let mut columns = vec![Vec::with_capacity(end.saturating_sub(first)); names.len() - 1];
    for (i, l) in lines.iter().enumerate().take(end).skip(first) {
        if l.trim_ascii().is_empty() {
            continue;
        }
        let mut fields = fields(l);
        let line = i + 1;
        let mut parse = |what: &str| -> Result<f64, StorageError> {
            let f = fields.next().ok_or_else(|| {
                let problem = match empty_field(l, names) {
                    Some(empty) => format!(
                        "the value of column '{empty}' is empty (two tabs with nothing between); every row needs {} values",
                        names.len()
                    ),
                    None => format!(
                        "row ends before column '{what}'; every row needs {} values",
                        names.len()
                    ),
                };
                err(line, problem)
            })?;
            let v: f64 = f
                .parse()
                .map_err(|_| err(line, format!("'{f}' in column '{what}' is not a number")))?;
            if !(v.is_finite() || nan_allowed && v.is_nan()) {
                return Err(err(
                    line,
                    format!("column '{what}' is {f}; every value must be a finite number"),
                ));
            }
            Ok(v)
        };
        times.push(parse("time")?);
        for (c, label) in names[1..].iter().enumerate() {
            columns[c].push(parse(label)?);
        }
        if fields.next().is_some() {
            return Err(err(
                line,
                format!(
                    "row has more than the {} values the header names",
                    names.len()
                ),
            ));
        }
    }
    Ok((times, columns))
}

/// The name of the first column whose value is empty in a tab-separated row (two tabs with
/// at most spaces between), if the row has one.
fn empty_field<'n>(line: &str, names: &[&'n str]) -> Option<&'n str> {
    let line = line.trim_end_matches(['\r', '\n']);
    let line = line.strip_suffix('\t').unwrap_or(line);
    line.split('\t')
        .position(|f| f.trim_matches([' ', '\r']).is_empty())
        .and_then(|k| names.get(k).copied())
}

/// The fields of a row: the runs of bytes between ASCII spaces, tabs and carriage returns
/// (what Storage files separate their values with).
fn fields(line: &str) -> impl Iterator<Item = &str> {
    let bytes = line.as_bytes();
    let separator = |b: u8| b == b' ' || b == b'\t' || b == b'\r' || b == b'\x0c';
    let mut at = 0;
    std::iter::from_fn(move || {
        while at < bytes.len() && separator(bytes[at]) {
            at += 1;
        }
        if at == bytes.len() {
            return None;
        }
        let start = at;
        while at < bytes.len() && !separator(bytes[at]) {
            at += 1;
        }
        // the separators are ASCII, so both ends are character boundaries
        line.get(start..at)
    })
}

/// A table to write in Storage format.
#[derive(Debug, Clone, Default)]
pub struct StorageWriter {
    pub name: String,
    pub in_degrees: bool,
    pub labels: Vec<String>,
    /// row-major, `times.len() * labels.len()` values
    pub values: Vec<f64>,
    pub times: Vec<f64>,
}

impl StorageWriter {
    /// The file's text: OpenSim's header, then one row per time (8 decimals) with every value
    /// in the shortest decimal form that reads back to the same double (ryu).
    pub fn to_text(&self) -> String {
        let mut s = String::with_capacity(64 + self.times.len() * (self.labels.len() + 1) * 16);
        s.push_str(&storage_header(
            &self.name,
            self.in_degrees,
            &self.labels,
            self.times.len(),
        ));
        let n = self.labels.len();
        let mut digits = ryu::Buffer::new();
        for (r, t) in self.times.iter().enumerate() {
            push_storage_row(&mut s, &mut digits, *t, &self.values[r * n..(r + 1) * n]);
        }
        s
    }
}

/// A Storage file's header and column names, for `n_rows` rows: what
/// [`StorageWriter::to_text`] writes before the rows (a file can be streamed row by row with
/// [`push_storage_row`] after it).
pub fn storage_header(name: &str, in_degrees: bool, labels: &[String], n_rows: usize) -> String {
    let mut s = String::with_capacity(64 + labels.iter().map(|l| l.len() + 1).sum::<usize>());
    let _ = writeln!(s, "{name}");
    let _ = writeln!(s, "version=1");
    let _ = writeln!(s, "nRows={n_rows}");
    let _ = writeln!(s, "nColumns={}", labels.len() + 1);
    let _ = writeln!(s, "inDegrees={}", if in_degrees { "yes" } else { "no" });
    let _ = writeln!(s, "endheader");
    s.push_str("time");
    for l in labels {
        s.push('\t');
        s.push_str(l);
    }
    s.push('\n');
    s
}

/// One row of a Storage file: the time (8 decimals), then every value in the shortest
/// decimal form that reads back to the same double (ryu), `NaN` as such.
pub fn push_storage_row(s: &mut String, digits: &mut ryu::Buffer, time: f64, values: &[f64]) {
    let _ = write!(s, "{time:.8}");
    for v in values {
        if v.is_nan() {
            s.push_str("\tNaN");
        } else {
            s.push('\t');
            s.push_str(digits.format(*v));
        }
    }
    s.push('\n');
}

/// Writes a file whole or not at all: to a temporary file beside it, then renamed.
pub fn write_atomic(path: &Path, contents: &[u8]) -> std::io::Result<()> {
    let dir = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    std::fs::create_dir_all(dir)?;
    let file_name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let prefix = format!(".{file_name}.tmp");
    remove_stale_temporaries(dir, &prefix);
    let tmp = dir.join(format!("{prefix}{}", std::process::id()));
    std::fs::write(&tmp, contents)?;
    std::fs::rename(&tmp, path).inspect_err(|_| {
        let _ = std::fs::remove_file(&tmp);
    })
}

/// Removes `<prefix><pid>` files in `dir` that processes no longer running left (killed while
/// writing); where `/proc` does not tell which processes run, nothing is removed.
fn remove_stale_temporaries(dir: &Path, prefix: &str) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for e in entries.flatten() {
        let name = e.file_name();
        let pid = name
            .to_str()
            .and_then(|n| n.strip_prefix(prefix))
            .and_then(|p| p.parse::<u32>().ok());
        if pid.is_some_and(|p| p != std::process::id() && !crate::results_folder::alive(p)) {
            let _ = std::fs::remove_file(e.path());
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn write_atomic_removes_what_dead_writers_left() {
        let dir = std::env::temp_dir().join(format!("myoforce-atomic-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        // a pid above any the kernel gives (pid_max is at most 2^22)
        let dead = dir.join(".runs.csv.tmp4294967295");
        let other = dir.join(".other.csv.tmp4294967295");
        std::fs::write(&dead, b"partial").unwrap();
        std::fs::write(&other, b"partial").unwrap();
        write_atomic(&dir.join("runs.csv"), b"whole").unwrap();
        assert_eq!(std::fs::read(dir.join("runs.csv")).unwrap(), b"whole");
        assert_eq!(dead.exists(), !Path::new("/proc/self").exists());
        assert!(
            other.exists(),
            "another file's temporary is not this writer's"
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn round_trip() {
        let w = StorageWriter {
            name: "test".into(),
            in_degrees: true,
            labels: vec!["a".into(), "b".into()],
            values: vec![1.0, 2.0, 3.5, -4.25e-7],
            times: vec![0.0, 0.01],
        };
        let s = Storage::parse(&w.to_text(), Path::new("x.sto")).unwrap();
        assert_eq!(s.labels, vec!["a", "b"]);
        assert_eq!(s.in_degrees, Some(true));
        assert_eq!(s.columns[1], vec![2.0, -4.25e-7]);
        assert_eq!(s.times, vec![0.0, 0.01]);
        // every value reads back to the same double, however many digits it needs
        let hard = [
            0.1 + 0.2,
            1.0 / 3.0,
            -2.2250738585072014e-308,
            1e-300,
            123456789.12345679,
            -0.0,
            9007199254740993.0,
            std::f64::consts::PI * 1e21,
        ];
        let w = StorageWriter {
            name: "test".into(),
            in_degrees: false,
            labels: vec!["v".into()],
            values: hard.to_vec(),
            times: (0..hard.len()).map(|k| k as f64 * 0.01).collect(),
        };
        let s = Storage::parse(&w.to_text(), Path::new("x.sto")).unwrap();
        for (a, b) in s.columns[0].iter().zip(&hard) {
            assert_eq!(a.to_bits(), b.to_bits(), "{a:e} vs {b:e}");
        }
    }

    #[test]
    fn bad_number_names_line_and_column() {
        let text = "x\nendheader\ntime\tq\n0\t1\n0.1\tabc\n";
        let e = Storage::parse(text, Path::new("m.mot"))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("m.mot, line 5") && e.contains("'abc'") && e.contains("'q'"),
            "{e}"
        );
        let text = "x\nendheader\ntime\tq\n0\t1\n0.1\tnan\n";
        let e = Storage::parse(text, Path::new("m.mot"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("line 5") && e.contains("finite"), "{e}");
    }

    /// A header of a few hundred thousand columns (a 1 MB line) with a repeated label reads
    /// in linear time; the repeated label cannot be looked up.
    #[test]
    fn a_repeated_column_among_many_is_kept_and_ambiguous() {
        let n = 200_000;
        let mut text = String::from("x\nendheader\ntime");
        for i in 0..n {
            text.push_str(&format!("\tc{i}"));
        }
        text.push_str("\tc7\n");
        let s = Storage::parse(&text, Path::new("wide.sto")).unwrap();
        assert_eq!(s.labels.len(), n + 1);
        assert!(s.is_repeated("c7") && s.column("c7").is_none());
        assert!(!s.is_repeated("c8") && s.column("c8").is_some());
    }

    /// Rows separated by tabs, runs of spaces and CRLF line ends, as OpenSim and
    /// spreadsheets write them.
    #[test]
    fn fields_split_on_spaces_tabs_and_carriage_returns() {
        let text = "x\r\nendheader\r\ntime\tq\tr\r\n0\t  1.5 \t-2e-3\r\n 0.01   2\t\t3 \r\n";
        let s = Storage::parse(text, Path::new("m.mot")).unwrap();
        assert_eq!(s.times, vec![0.0, 0.01]);
        assert_eq!(s.columns, vec![vec![1.5, 2.0], vec![-2e-3, 3.0]]);
    }

    #[test]
    fn short_row_is_an_error() {
        let text = "x\nendheader\ntime\tq\tr\n0\t1\n";
        let e = Storage::parse(text, Path::new("m.mot"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("line 4") && e.contains("'r'"), "{e}");
    }

    /// An empty field between two tabs is reported against its own column, not the next.
    #[test]
    fn empty_field_names_its_column() {
        let text = "x\nendheader\ntime\tq\tr\ts\n0\t1\t2\t3\n0.1\t1\t\t3\n";
        let e = Storage::parse(text, Path::new("m.mot"))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("line 5") && e.contains("column 'r' is empty") && !e.contains("'s'"),
            "{e}"
        );
    }

    /// A wrong nRows or nColumns is read past with a warning naming the file and both counts.
    #[test]
    fn wrong_counts_in_the_header_are_warned() {
        let text = "x\nversion=1\nnRows=5\nnColumns=7\nendheader\ntime\tq\n0\t1\n0.1\t2\n";
        let s = Storage::parse(text, Path::new("m.mot")).unwrap();
        assert_eq!(s.times.len(), 2);
        assert_eq!(s.warnings.len(), 2, "{:?}", s.warnings);
        assert!(s.warnings[0].contains("m.mot") && s.warnings[0].contains("nRows=5 but 2"));
        assert!(s.warnings[1].contains("nColumns=7 but 2"));
        let text = "x\nversion=1\nnRows=2\nnColumns=2\nendheader\ntime\tq\n0\t1\n0.1\t2\n";
        assert!(Storage::parse(text, Path::new("m.mot"))
            .unwrap()
            .warnings
            .is_empty());
    }

    /// A repeated label looked up is an error naming both columns and the file's line.
    #[test]
    fn a_repeated_label_looked_up_names_both_columns() {
        let text = "x\nendheader\ntime\tq\tr\tq\n0\t1\t2\t3\n";
        let s = Storage::parse(text, Path::new("m.mot")).unwrap();
        let e = s.unique_column("q").unwrap_err().to_string();
        assert!(
            e.contains("m.mot, line 3") && e.contains("columns 2 and 4 are both labelled 'q'"),
            "{e}"
        );
        assert_eq!(s.unique_column("r").unwrap(), Some(&[2.0][..]));
        assert_eq!(s.unique_column("z").unwrap(), None);
    }

    /// A long table is parsed in chunks on several threads: the same numbers, the first error by line.
    #[test]
    fn long_tables_parse_in_chunks_like_one_pass() {
        let n = 3 * PARALLEL_ROWS + 7;
        let mut text = String::from("t\nendheader\ntime\ta\tb\n");
        for k in 0..n {
            text.push_str(&format!(
                "{}\t{}\t{}\n",
                k as f64 * 1e-3,
                (k as f64).sin(),
                k
            ));
        }
        let s = Storage::parse(&text, Path::new("long.sto")).unwrap();
        assert_eq!(s.times.len(), n);
        for k in 0..n {
            assert_eq!(
                s.times[k],
                format!("{}", k as f64 * 1e-3).parse::<f64>().unwrap()
            );
            assert_eq!(s.columns[0][k], (k as f64).sin());
            assert_eq!(s.columns[1][k], k as f64);
        }
        let mut lines: Vec<String> = text.lines().map(|l| l.to_string()).collect();
        let (early, late) = (3 + PARALLEL_ROWS / 2, 3 + 2 * PARALLEL_ROWS + 5);
        lines[late] = "1\t2\tx".into();
        let e = Storage::parse(&lines.join("\n"), Path::new("long.sto"))
            .unwrap_err()
            .to_string();
        assert!(e.contains(&format!("line {}", late + 1)), "{e}");
        lines[early] = "1\ty\t2".into();
        let e = Storage::parse(&lines.join("\n"), Path::new("long.sto"))
            .unwrap_err()
            .to_string();
        assert!(e.contains(&format!("line {}", early + 1)), "{e}");
    }
}
