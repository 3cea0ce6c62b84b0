//! A line-by-line text reader that knows its file and line number, for located errors.

use std::fs::File;
use std::io::{BufRead, BufReader, ErrorKind};
use std::path::{Path, PathBuf};

use super::OutputError;

/// Streams the lines of a text file, tracking the 1-based line number.
///
/// Our writers end every line with `\n`, so a last line without one means the file was cut
/// off mid-write; it is reported as an error rather than read as data.
pub(crate) struct LineReader {
    inner: BufReader<File>,
    path: PathBuf,
    line: usize,
    buf: String,
}

impl LineReader {
    /// Opens `path` for reading; anything but a regular file (a FIFO, which would block, a
    /// device, a folder) is refused before it is opened ([`crate::files`]).
    pub(crate) fn open(path: &Path) -> Result<Self, OutputError> {
        let file = crate::files::open_regular(path).map_err(|e| OutputError::io(path, e))?;
        Ok(Self {
            inner: BufReader::new(file),
            path: path.to_path_buf(),
            line: 0,
            buf: String::new(),
        })
    }

    /// Advances to the next line; `Ok(false)` at the end of the file.
    pub(crate) fn advance(&mut self) -> Result<bool, OutputError> {
        self.buf.clear();
        let n = match self.inner.read_line(&mut self.buf) {
            Ok(n) => n,
            Err(e) if e.kind() == ErrorKind::InvalidData => {
                return Err(self.error_at(self.line + 1, "not UTF-8 text"));
            }
            Err(e) => return Err(OutputError::io(&self.path, e)),
        };
        if n == 0 {
            return Ok(false);
        }
        self.line += 1;
        if !self.buf.ends_with('\n') {
            return Err(self.error("last line has no line end: the file is truncated"));
        }
        self.buf.pop();
        if self.buf.ends_with('\r') {
            self.buf.pop();
        }
        Ok(true)
    }

    /// The current line, without its line end.
    pub(crate) fn text(&self) -> &str {
        &self.buf
    }

    /// The current 1-based line number (0 before the first line).
    pub(crate) fn line(&self) -> usize {
        self.line
    }

    /// A parse error at the current line.
    pub(crate) fn error(&self, message: impl Into<String>) -> OutputError {
        self.error_at(self.line, message)
    }

    /// A parse error at the line after the last one read: for files that end too early.
    pub(crate) fn error_at_end(&self, message: impl Into<String>) -> OutputError {
        self.error_at(self.line + 1, message)
    }

    fn error_at(&self, line: usize, message: impl Into<String>) -> OutputError {
        OutputError::Parse {
            path: self.path.clone(),
            line,
            message: message.into(),
        }
    }
}

/// Parses one whitespace- or comma-separated field as `f64`, naming it in the error.
pub(crate) fn parse_f64(field: &str, what: &str) -> Result<f64, String> {
    field
        .trim()
        .parse::<f64>()
        .map_err(|_| format!("{what}: `{field}` is not a number"))
}

/// Parses a field as a finite `f64` in `unit` (`"[m]"`): `nan`, `inf` and numbers past the
/// range of `f64` (`1e309`) are refused, naming the field.
pub(crate) fn parse_finite(field: &str, what: &str, unit: &str) -> Result<f64, String> {
    let v = parse_f64(field, what)?;
    if v.is_finite() {
        Ok(v)
    } else {
        Err(format!("{what}: `{field}` {unit} is not a finite number"))
    }
}
