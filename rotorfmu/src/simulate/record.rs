//! The CSV of `rotorfmu simulate`, formatted and written on a thread of its own: the stepping
//! loop only copies each row's numbers into a block (no formatting, no allocation once the
//! blocks exist) and hands full blocks over. Formatting 17 numbers as shortest round-trip text
//! cost about as much as the rig's four `fmi2DoStep` together; on a machine with a free core
//! it now runs beside the stepping.

use std::fmt::Write as _;
use std::io::Write as _;
use std::path::Path;
use std::sync::mpsc::{sync_channel, Receiver, SyncSender};
use std::thread::JoinHandle;

/// How a recorded number is printed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ColumnKind {
    /// Shortest text that reads back as the same double (zmij, as serde_json).
    Real,
    /// An Integer or Boolean (as 0 / 1), carried exactly as a double.
    Integer,
}

/// Rows per block handed to the writer thread.
const ROWS_PER_BLOCK: usize = 1024;
/// Blocks in flight: the stepping waits for the writer when all are full (bounded memory).
const BLOCKS: usize = 4;

pub struct Recorder {
    width: usize,
    block: Vec<f64>,
    full: Option<SyncSender<Vec<f64>>>,
    empty: Receiver<Vec<f64>>,
    writer: Option<JoinHandle<Result<(), String>>>,
}

impl Recorder {
    /// Creates `path` with the header `time,<names>` and starts the writer thread.
    pub fn create(path: &Path, names: &[String], kinds: Vec<ColumnKind>) -> Result<Recorder, String> {
        assert_eq!(names.len(), kinds.len());
        let at = path.display().to_string();
        let file = std::fs::File::create(path).map_err(|e| format!("{at}: {e}"))?;
        let mut csv = std::io::BufWriter::with_capacity(1 << 20, file);
        let mut header = String::from("time");
        for n in names {
            header.push(',');
            header.push_str(n);
        }
        header.push('\n');
        csv.write_all(header.as_bytes()).map_err(|e| format!("{at}: {e}"))?;
        let width = names.len() + 1;
        let (full_tx, full_rx) = sync_channel::<Vec<f64>>(BLOCKS);
        let (empty_tx, empty_rx) = sync_channel::<Vec<f64>>(BLOCKS);
        for _ in 0..BLOCKS - 1 {
            empty_tx.send(Vec::with_capacity(ROWS_PER_BLOCK * width)).expect("the receiver is here");
        }
        let writer = std::thread::Builder::new()
            .name("csv writer".into())
            .spawn(move || -> Result<(), String> {
                let mut row = String::with_capacity(32 * width);
                let mut floats = zmij::Buffer::new();
                for mut block in full_rx {
                    for values in block.chunks_exact(width) {
                        row.clear();
                        row.push_str(floats.format(values[0]));
                        for (&x, kind) in values[1..].iter().zip(&kinds) {
                            row.push(',');
                            match kind {
                                ColumnKind::Real => row.push_str(floats.format(x)),
                                ColumnKind::Integer => {
                                    let _ = write!(row, "{}", x as i64);
                                }
                            }
                        }
                        row.push('\n');
                        csv.write_all(row.as_bytes()).map_err(|e| format!("{at}: {e}"))?;
                    }
                    block.clear();
                    // The stepping may have finished and gone: then nobody needs the block.
                    let _ = empty_tx.send(block);
                }
                csv.flush().map_err(|e| format!("{at}: {e}"))
            })
            .map_err(|e| format!("cannot start the CSV writer thread: {e}"))?;
        Ok(Recorder { width, block: Vec::with_capacity(ROWS_PER_BLOCK * width), full: Some(full_tx), empty: empty_rx, writer: Some(writer) })
    }

    /// Appends one row: the time, then `values` (as many as there are columns).
    pub fn push(&mut self, time: f64, values: impl IntoIterator<Item = f64>) -> Result<(), String> {
        self.block.push(time);
        self.block.extend(values);
        debug_assert_eq!(self.block.len() % self.width, 0);
        if self.block.len() >= ROWS_PER_BLOCK * self.width {
            self.hand_over()?;
        }
        Ok(())
    }

    fn hand_over(&mut self) -> Result<(), String> {
        // A failed writer dropped its channels: its error comes from `finish`.
        let next = match self.empty.recv() {
            Ok(b) => b,
            Err(_) => return self.finish(),
        };
        let block = std::mem::replace(&mut self.block, next);
        match self.full.as_ref().expect("not finished").send(block) {
            Ok(()) => Ok(()),
            Err(_) => self.finish(),
        }
    }

    /// Writes what is left, waits for the writer and reports its error, if any.
    pub fn finish(&mut self) -> Result<(), String> {
        if let Some(full) = self.full.take() {
            if !self.block.is_empty() {
                let _ = full.send(std::mem::take(&mut self.block));
            }
        }
        match self.writer.take() {
            Some(w) => w.join().map_err(|_| "the CSV writer thread panicked".to_string())?,
            None => Ok(()),
        }
    }
}

impl Drop for Recorder {
    fn drop(&mut self) {
        let _ = self.finish();
    }
}
