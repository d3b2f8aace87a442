//! Comma-separated tables of numbers with a header line of column names (the Knee Grand
//! Challenge's measured knee forces and EMG). Lines end in `\n`, `\r\n` or a bare `\r` (the
//! Grand Challenge squat's file); empty lines, empty header fields and the fields past the
//! named columns are ignored; every named column needs a number on every line.

use std::path::{Path, PathBuf};

/// A problem of a CSV file: the file, the line (1-based) and what is wrong.
#[derive(Debug, thiserror::Error)]
#[error("{}, line {line}: {message}", path.display())]
pub struct CsvError {
    pub path: PathBuf,
    pub line: usize,
    pub message: String,
}

/// The column names and the columns (each as long as the table).
#[derive(Debug, Clone, PartialEq)]
pub struct CsvTable {
    pub header: Vec<String>,
    pub columns: Vec<Vec<f64>>,
}

/// Parses CSV text; `path` names it in errors.
pub fn parse(text: &str, path: &Path) -> Result<CsvTable, CsvError> {
    let err = |line: usize, message: String| CsvError {
        path: path.to_path_buf(),
        line,
        message,
    };
    let text = text.replace("\r\n", "\n");
    let mut lines = text.split(['\n', '\r']);
    let header: Vec<String> = lines
        .next()
        .unwrap_or("")
        .split(',')
        .map(|s| s.trim().to_string())
        .filter(|s| !s.is_empty())
        .collect();
    if header.is_empty() {
        return Err(err(
            1,
            "no column names: the first line is the header (names separated by commas)".into(),
        ));
    }
    let mut seen = std::collections::HashMap::new();
    for (k, h) in header.iter().enumerate() {
        if let Some(first) = seen.insert(h.as_str(), k) {
            return Err(err(
                1,
                format!("columns {} and {} are both named '{h}'", first + 1, k + 1),
            ));
        }
    }
    let mut columns = vec![Vec::new(); header.len()];
    for (i, l) in lines.enumerate() {
        if l.trim().is_empty() {
            continue;
        }
        let mut fields = l.split(',');
        for (name, col) in header.iter().zip(columns.iter_mut()) {
            let s = fields.next().map_or("", str::trim);
            let v: f64 = s
                .parse()
                .map_err(|_| err(i + 2, format!("column '{name}' is '{s}', not a number")))?;
            col.push(v);
        }
    }
    Ok(CsvTable { header, columns })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn line_ends_of_every_kind_give_the_same_table_and_lines() {
        let p = Path::new("t.csv");
        let want = CsvTable {
            header: vec!["t".into(), "a".into()],
            columns: vec![vec![0.0, 0.5], vec![1.0, 2.0]],
        };
        for text in [
            "t,a\n0,1\n0.5,2\n",
            "t,a\r\n0,1\r\n0.5,2\r\n",
            "t,a\r0,1\r0.5,2\r",
            "t, a,\n0,1,x\n\n0.5,2\n",
        ] {
            assert_eq!(parse(text, p).unwrap(), want, "{text:?}");
        }
        // the line of a bad field counts \r\n as one line end
        for text in ["t,a\r\n0,1\r\n0.5,q\r\n", "t,a\n0,1\n0.5,q\n"] {
            let e = parse(text, p).unwrap_err().to_string();
            assert_eq!(e, "t.csv, line 3: column 'a' is 'q', not a number");
        }
    }

    #[test]
    fn a_missing_header_a_repeated_name_and_a_short_line_are_named() {
        let p = Path::new("t.csv");
        let e = parse("\n1,2\n", p).unwrap_err().to_string();
        assert!(e.starts_with("t.csv, line 1: no column names"), "{e}");
        let e = parse("t,a,a\n", p).unwrap_err().to_string();
        assert_eq!(e, "t.csv, line 1: columns 2 and 3 are both named 'a'");
        let e = parse("t,a\n0\n", p).unwrap_err().to_string();
        assert_eq!(e, "t.csv, line 2: column 'a' is '', not a number");
    }
}
