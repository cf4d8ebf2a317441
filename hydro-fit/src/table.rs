//! Reading the input tables: CSV with a header row, numeric cells, SI units unless the
//! column name says `_deg`. Every error names the file, line and column.

use std::path::Path;

use thiserror::Error;

/// Why an input table was refused. Every variant names the file; those about one cell or
/// record also name its line in the file (1-based, the header being line 1).
#[derive(Debug, Clone, PartialEq, Error)]
pub enum TableError {
    /// The file cannot be read, or its header row cannot be parsed.
    #[error("{file}: {msg}")]
    File {
        /// The file, as named in messages.
        file: String,
        /// The underlying I/O or CSV error.
        msg: String,
    },
    /// A required column is absent from the header row.
    #[error("{file}: missing column `{column}` (header has: {header})")]
    MissingColumn {
        /// The file, as named in messages.
        file: String,
        /// The column looked for, e.g. `Z_N`.
        column: String,
        /// The header row as read, its names joined by commas.
        header: String,
    },
    /// A cell of a kept column does not parse as a number.
    #[error("{file}:{line}: column `{column}`: `{cell}` is not a number")]
    NotNumeric {
        /// The file, as named in messages.
        file: String,
        /// Line of the record in the file (1-based).
        line: u64,
        /// The column of the cell.
        column: String,
        /// The cell's text, trimmed.
        cell: String,
    },
    /// A cell parses as a number but is NaN or ±∞.
    #[error("{file}:{line}: column `{column}`: {value} is not a finite number")]
    NotFinite {
        /// The file, as named in messages.
        file: String,
        /// Line of the record in the file (1-based).
        line: u64,
        /// The column of the cell.
        column: String,
        /// The value parsed (NaN, inf or -inf).
        value: f64,
    },
    /// A record cannot be read as CSV (for instance, a wrong number of fields).
    #[error("{file}:{line}: {msg}")]
    Row {
        /// The file, as named in messages.
        file: String,
        /// Line of the record in the file (1-based; 0 when the reader cannot tell).
        line: u64,
        /// The CSV reader's message.
        msg: String,
    },
    /// Fewer data rows than a fit of p unknowns needs (p + 1, so that at least one
    /// degree of freedom is left for the residual variance).
    #[error("{file}: {n} data rows, but the fit has {unknowns} unknowns: need at least {need}")]
    TooFewRows {
        /// The file, as named in messages.
        file: String,
        /// Data rows in the table.
        n: usize,
        /// Unknowns p of the fit (coefficients of the regression).
        unknowns: usize,
        /// Rows needed, p + 1.
        need: usize,
    },
}

/// Named numeric columns read from one CSV file.
#[derive(Debug, Clone)]
pub struct Table {
    /// The file, as named in messages (the path as displayed, or the name given to
    /// [`Table::parse`]).
    pub file: String,
    /// The kept columns as (name, one value per data row): the required ones in the order
    /// asked, then the optional ones present. Values are as written in the file: SI, or
    /// degrees for a column whose name ends in `_deg`.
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

    /// Parse the CSV `text` of `file` (the name used in messages): a header row, then one
    /// data row per record; cells are trimmed and lines beginning with `#` are comments.
    /// Keeps the `required` columns (a missing one is an error) and those of `optional`
    /// present; every kept cell must be a finite number.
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

    /// The values of column `name`, one per data row, or `None` if the table did not keep it.
    pub fn col(&self, name: &str) -> Option<&[f64]> {
        self.columns
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, v)| v.as_slice())
    }

    /// Number of data rows n.
    pub fn len(&self) -> usize {
        self.lines.len()
    }

    /// Whether the table has no data rows.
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
