//! CSV time histories: one header line naming each column with its unit (`time_s,fx_N,…`),
//! then one row of numbers per sample.
//!
//! Numbers are written by [`format_f64`](super::format_f64), so reading a file back gives the
//! written bits exactly, and two runs with identical results give identical files.

use std::io::{self, Write};
use std::path::Path;

use super::atomic::{PartialFile, StreamMark};
use super::lines::{parse_f64, LineReader};
use super::number::push_f64;
use super::OutputError;

/// Streams a CSV time history to `<path>.partial`; [`finish`](TimeSeriesWriter::finish)
/// gives it its final name.
#[derive(Debug)]
pub struct TimeSeriesWriter {
    file: PartialFile,
    columns: usize,
    line: String,
}

impl TimeSeriesWriter {
    /// Creates the file and writes the header line (the column names joined by `,`).
    ///
    /// A column name that is empty or holds `,`, `"` or a line break is refused
    /// (`InvalidInput`): it would make the header unreadable.
    pub fn new(path: &Path, columns: &[&str]) -> io::Result<Self> {
        if columns.is_empty() {
            return Err(io::Error::new(
                io::ErrorKind::InvalidInput,
                "a time series needs at least one column",
            ));
        }
        if let Some(bad) = columns
            .iter()
            .find(|c| c.trim().is_empty() || c.contains([',', '"', '\n', '\r']))
        {
            return Err(io::Error::new(
                io::ErrorKind::InvalidInput,
                format!("bad CSV column name {bad:?}"),
            ));
        }
        let mut file = PartialFile::create(path)?;
        let mut header = columns.join(",");
        header.push('\n');
        file.write_all(header.as_bytes())?;
        Ok(Self {
            file,
            columns: columns.len(),
            line: String::with_capacity(256),
        })
    }

    /// Reopens a file this writer streamed, to append after `mark` (a checkpoint's record of
    /// it): see [`PartialFile::reopen`].
    pub fn reopen(path: &Path, columns: usize, mark: StreamMark) -> io::Result<Self> {
        Ok(Self {
            file: PartialFile::reopen(path, mark)?,
            columns,
            line: String::with_capacity(256),
        })
    }

    /// Syncs the file to the disk and returns where it stands (for a checkpoint).
    pub fn sync(&mut self) -> io::Result<StreamMark> {
        self.file.sync()
    }

    /// Appends one row and flushes it, so the `.partial` file is complete up to its last
    /// line whenever the run stops; `values` must have one number per column (else
    /// `InvalidInput`).
    pub fn write_row(&mut self, values: &[f64]) -> io::Result<()> {
        debug_assert_eq!(
            values.len(),
            self.columns,
            "row length must match the header"
        );
        if values.len() != self.columns {
            // Checked in release too: a short row would silently corrupt the file.
            return Err(io::Error::new(
                io::ErrorKind::InvalidInput,
                format!(
                    "row has {} values, header has {} columns",
                    values.len(),
                    self.columns
                ),
            ));
        }
        self.line.clear();
        for (i, &v) in values.iter().enumerate() {
            if i > 0 {
                self.line.push(',');
            }
            push_f64(&mut self.line, v);
        }
        self.line.push('\n');
        self.file.write_all(self.line.as_bytes())?;
        self.file.flush()
    }

    /// Flushes the file and renames it to its final name.
    pub fn finish(self) -> io::Result<()> {
        self.file.finish()
    }
}

/// A CSV file read back: the header's column names and the rows of numbers.
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    /// Column names from the header line, in file order.
    pub columns: Vec<String>,
    /// One entry per data row, each with one value per column.
    pub rows: Vec<Vec<f64>>,
}

impl Table {
    /// The values of the column called `name`, top to bottom; `None` if there is no such column.
    ///
    /// A row too short for the column (only possible in a hand-built table) gives NaN.
    pub fn column(&self, name: &str) -> Option<Vec<f64>> {
        let i = self.columns.iter().position(|c| c == name)?;
        // `get`: the fields are public, so a hand-built ragged table must not panic here.
        Some(
            self.rows
                .iter()
                .map(|r| r.get(i).copied().unwrap_or(f64::NAN))
                .collect(),
        )
    }
}

/// Reads a CSV file with a header line and numeric rows, as [`TimeSeriesWriter`] writes them.
///
/// Errors name the file and line: an empty file, an empty or duplicate column name, a row
/// with the wrong number of fields, a field that is not a number, a blank line, or a last
/// line without its line end (a truncated file). Anything but a regular file (a FIFO, which
/// would block) is refused before it is opened. NaN and inf are numbers here: `plot` skips
/// such rows with a warning.
pub fn read_csv(path: &Path) -> Result<Table, OutputError> {
    let mut r = LineReader::open(path)?;
    if !r.advance()? {
        return Err(OutputError::Parse {
            path: path.to_path_buf(),
            line: 1,
            message: "empty file: expected a header line naming the columns".into(),
        });
    }
    let columns: Vec<String> = r.text().split(',').map(|c| c.trim().to_string()).collect();
    for (i, c) in columns.iter().enumerate() {
        if c.is_empty() {
            return Err(r.error(format!("header: column {} has no name", i + 1)));
        }
        if columns[..i].contains(c) {
            return Err(r.error(format!("header: column `{c}` appears twice")));
        }
    }
    let mut rows = Vec::new();
    while r.advance()? {
        let text = r.text();
        if text.trim().is_empty() {
            return Err(r.error("blank line"));
        }
        let mut row = Vec::with_capacity(columns.len());
        for (i, field) in text.split(',').enumerate() {
            let Some(name) = columns.get(i) else {
                return Err(r.error(format!(
                    "more than the {} fields of the header",
                    columns.len()
                )));
            };
            row.push(parse_f64(field, name).map_err(|m| r.error(m))?);
        }
        if row.len() != columns.len() {
            return Err(r.error(format!(
                "{} fields, the header has {}",
                row.len(),
                columns.len()
            )));
        }
        rows.push(row);
    }
    Ok(Table { columns, rows })
}

#[cfg(test)]
mod tests {
    // Rule: a CSV time history reads back bit for bit, and a broken one is refused with file:line.
    use super::*;
    use std::fs;

    fn expect_parse_error(content: &[u8], line: usize, needle: &str) {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("bad.csv");
        fs::write(&path, content).unwrap();
        match read_csv(&path) {
            Err(e @ OutputError::Parse { line: l, .. }) => {
                let msg = e.to_string();
                assert_eq!(l, line, "{msg}");
                assert!(msg.contains("bad.csv"), "{msg}");
                assert!(msg.contains(needle), "{msg}");
            }
            other => panic!("expected a parse error, got {other:?}"),
        }
    }

    #[test]
    fn round_trip_bit_for_bit() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("ice_force.csv");
        let rows = vec![
            vec![0.0, 1.0 / 3.0, -2.5e-12, 7.0e22],
            vec![1e-3, -0.0, f64::MAX, 5e-324],
            vec![2e-3, 123456.789, -1.0, 0.1 + 0.2],
        ];
        let mut w = TimeSeriesWriter::new(&path, &["time_s", "fx_N", "fy_N", "fz_N"]).unwrap();
        for row in &rows {
            w.write_row(row).unwrap();
        }
        assert!(
            !path.exists(),
            "unfinished series must not have its final name"
        );
        w.finish().unwrap();
        let t = read_csv(&path).unwrap();
        assert_eq!(t.columns, ["time_s", "fx_N", "fy_N", "fz_N"]);
        assert_eq!(t.rows.len(), rows.len());
        for (a, b) in t.rows.iter().zip(&rows) {
            let a: Vec<u64> = a.iter().map(|x| x.to_bits()).collect();
            let b: Vec<u64> = b.iter().map(|x| x.to_bits()).collect();
            assert_eq!(a, b);
        }
        assert_eq!(t.column("fy_N").unwrap()[2], -1.0);
        assert!(t.column("mz_Nm").is_none());
        let text = fs::read_to_string(&path).unwrap();
        assert!(
            text.starts_with("time_s,fx_N,fy_N,fz_N\n0,0.3333333333333333,-2.5e-12,7e22\n"),
            "{text}"
        );
    }

    #[test]
    fn identical_values_give_identical_files() {
        let dir = tempfile::tempdir().unwrap();
        let write = |name: &str| {
            let p = dir.path().join(name);
            let mut w = TimeSeriesWriter::new(&p, &["a", "b"]).unwrap();
            w.write_row(&[0.1, 2.0f64.sqrt()]).unwrap();
            w.finish().unwrap();
            fs::read(p).unwrap()
        };
        assert_eq!(write("x.csv"), write("y.csv"));
    }

    #[test]
    fn wrong_row_length_is_refused() {
        let dir = tempfile::tempdir().unwrap();
        let mut w = TimeSeriesWriter::new(&dir.path().join("a.csv"), &["a", "b"]).unwrap();
        // `debug_assert` fires in test builds; catch it so the release-mode error path is also pinned.
        let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| w.write_row(&[1.0])));
        assert!(r.map(|res| res.is_err()).unwrap_or(true));
        assert!(TimeSeriesWriter::new(&dir.path().join("b.csv"), &["a,b"]).is_err());
        assert!(TimeSeriesWriter::new(&dir.path().join("c.csv"), &[]).is_err());
    }

    #[test]
    fn header_only_is_an_empty_table() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("h.csv");
        fs::write(&path, "time_s,intact\r\n").unwrap();
        let t = read_csv(&path).unwrap();
        assert_eq!(t.columns, ["time_s", "intact"]);
        assert!(t.rows.is_empty());
    }

    #[test]
    fn rejects_broken_files() {
        expect_parse_error(b"", 1, "empty file");
        expect_parse_error(b"a,b\n1,2\n3\n", 3, "1 fields, the header has 2");
        expect_parse_error(b"a,b\n1,2,3\n", 2, "more than the 2 fields");
        expect_parse_error(b"a,b\n1,x\n", 2, "b: `x` is not a number");
        expect_parse_error(b"a,b\n1,2\n3,4", 3, "truncated");
        expect_parse_error(b"a,b\n\n1,2\n", 2, "blank line");
        expect_parse_error(b"a,,b\n", 1, "column 2 has no name");
        expect_parse_error(b"a,a\n", 1, "appears twice");
        expect_parse_error(b"a\n\xff\n", 2, "UTF-8");
    }

    #[test]
    fn missing_file_names_it() {
        let dir = tempfile::tempdir().unwrap();
        let err = read_csv(&dir.path().join("nope.csv")).unwrap_err();
        assert!(matches!(err, OutputError::Io { .. }));
        assert!(err.to_string().contains("nope.csv"));
    }
}
