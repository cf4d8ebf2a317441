//! Reading the input tables: CSV with a header row, numeric cells, SI units unless the
//! column name says `_deg`. Every error names the file, line and column.

use std::path::Path;

use thiserror::Error;

#[derive(Debug, Clone, PartialEq, Error)]
pub enum TableError {
    #[error("{file}: {msg}")]
    File { file: String, msg: String },
    #[error("{file}: missing column `{column}` (header has: {header})")]
    MissingColumn {
        file: String,
        column: String,
        header: String,
    },
    #[error("{file}:{line}: column `{column}`: `{cell}` is not a number")]
    NotNumeric {
        file: String,
        line: u64,
        column: String,
        cell: String,
    },
    #[error("{file}:{line}: column `{column}`: {value} is not a finite number")]
    NotFinite {
        file: String,
        line: u64,
        column: String,
        value: f64,
    },
    #[error("{file}:{line}: {msg}")]
    Row {
        file: String,
        line: u64,
        msg: String,
    },
    #[error("{file}: {n} data rows, but the fit has {unknowns} unknowns: need at least {need}")]
    TooFewRows {
        file: String,
        n: usize,
        unknowns: usize,
        need: usize,
    },
}

/// Named numeric columns read from one CSV file.
#[derive(Debug, Clone)]
pub struct Table {
    pub file: String,
    pub columns: Vec<(String, Vec<f64>)>,
    /// Line number (1-based) of every data row, for messages.
    pub lines: Vec<u64>,
}

impl Table {
    /// Read `path`, keeping the `required` columns and those of `optional` present.
    pub fn read(path: &Path, required: &[&str], optional: &[&str]) -> Result<Self, TableError> {
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| TableError::File {
            file: file.clone(),
            msg: e.to_string(),
        })?;
        Self::parse(&file, &text, required, optional)
    }

    pub fn parse(
        file: &str,
        text: &str,
        required: &[&str],
        optional: &[&str],
    ) -> Result<Self, TableError> {
        let mut rdr = csv::ReaderBuilder::new()
            .trim(csv::Trim::All)
            .comment(Some(b'#'))
            .from_reader(text.as_bytes());
        let header = rdr
            .headers()
            .map_err(|e| TableError::File {
                file: file.into(),
                msg: format!("cannot read the header: {e}"),
            })?
            .clone();
        let find = |name: &str| header.iter().position(|h| h == name);
        let mut wanted: Vec<(String, usize)> = Vec::new();
        for &c in required {
            match find(c) {
                Some(i) => wanted.push((c.into(), i)),
                None => {
                    return Err(TableError::MissingColumn {
                        file: file.into(),
                        column: c.into(),
                        header: header.iter().collect::<Vec<_>>().join(","),
                    })
                }
            }
        }
        for &c in optional {
            if let Some(i) = find(c) {
                wanted.push((c.into(), i));
            }
        }
        let mut columns: Vec<(String, Vec<f64>)> = wanted
            .iter()
            .map(|(n, _)| (n.clone(), Vec::new()))
            .collect();
        let mut lines = Vec::new();
        for rec in rdr.records() {
            let rec = rec.map_err(|e| {
                let line = e.position().map(|p| p.line()).unwrap_or(0);
                TableError::Row {
                    file: file.into(),
                    line,
                    msg: e.to_string(),
                }
            })?;
            let line = rec.position().map(|p| p.line()).unwrap_or(0);
            for (k, (name, i)) in wanted.iter().enumerate() {
                let cell = rec.get(*i).unwrap_or("");
                let v: f64 = cell.parse().map_err(|_| TableError::NotNumeric {
                    file: file.into(),
                    line,
                    column: name.clone(),
                    cell: cell.into(),
                })?;
                if !v.is_finite() {
                    return Err(TableError::NotFinite {
                        file: file.into(),
                        line,
                        column: name.clone(),
                        value: v,
                    });
                }
                columns[k].1.push(v);
            }
            lines.push(line);
        }
        Ok(Self {
            file: file.into(),
            columns,
            lines,
        })
    }

    pub fn col(&self, name: &str) -> Option<&[f64]> {
        self.columns
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, v)| v.as_slice())
    }

    pub fn len(&self) -> usize {
        self.lines.len()
    }

    pub fn is_empty(&self) -> bool {
        self.lines.is_empty()
    }

    /// Fail unless there are more rows than `unknowns` (one spare for a residual).
    pub fn require_rows(&self, unknowns: usize) -> Result<(), TableError> {
        let need = unknowns + 1;
        if self.len() < need {
            return Err(TableError::TooFewRows {
                file: self.file.clone(),
                n: self.len(),
                unknowns,
                need,
            });
        }
        Ok(())
    }
}
