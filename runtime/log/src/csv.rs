//! `log.csv`: the header of [`crate::schema::columns`], one line per [`Row`], every cell as
//! [`Value`] prints it (round-trip exact).

use crate::schema::{columns, values, Layout, Row, Value};
use std::fmt::Write as _;
use std::io::{self, Write};

/// A CSV log on any writer.
pub struct CsvLog<W: Write> {
    out: W,
    layout: Layout,
    line: String,
    cells: Vec<Value>,
}

impl<W: Write> CsvLog<W> {
    /// Writes the header.
    pub fn new(mut out: W, layout: Layout) -> io::Result<Self> {
        let names: Vec<String> = columns(&layout).into_iter().map(|c| c.name).collect();
        writeln!(out, "{}", names.join(","))?;
        Ok(CsvLog {
            out,
            layout,
            line: String::with_capacity(8192),
            cells: Vec::with_capacity(names.len()),
        })
    }

    pub fn write(&mut self, row: &Row) -> io::Result<()> {
        values(&self.layout, row, &mut self.cells);
        self.line.clear();
        for (k, v) in self.cells.iter().enumerate() {
            if k > 0 {
                self.line.push(',');
            }
            let _ = write!(self.line, "{v}");
        }
        self.line.push('\n');
        self.out.write_all(self.line.as_bytes())
    }

    pub fn flush(&mut self) -> io::Result<()> {
        self.out.flush()
    }

    pub fn into_inner(self) -> W {
        self.out
    }
}
