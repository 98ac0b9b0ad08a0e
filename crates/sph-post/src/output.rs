//! Files users open: VTU particle files for ParaView and CSV tables, each written atomically
//! (to a temporary file in the same folder, then renamed), so that an interrupted write never
//! leaves a half-written file in place of a previous one.

use std::fs::{self, File};
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use vtkio::model::{
    Attribute, Attributes, ByteOrder, CellType, Cells, DataSet, IOBuffer, UnstructuredGridPiece, Version,
    VertexNumbers, Vtk,
};

/// Why a file could not be written.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum OutputError {
    /// The file system refused (path named).
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// A field value is NaN or infinite: nothing is written rather than a file with a silent NaN.
    #[error("field {field}: value of particle {index} is not finite ({value})")]
    NotFinite {
        /// Field name.
        field: String,
        /// Particle (row) index.
        index: usize,
        /// The value.
        value: f64,
    },
    /// A field has a different number of entries than there are points (rows).
    #[error("field {field}: {got} entries for {expected} points")]
    LengthMismatch {
        /// Field name.
        field: String,
        /// Its length.
        got: usize,
        /// The point count.
        expected: usize,
    },
    /// The VTK encoder failed.
    #[error("{path}: VTK encoding: {message}")]
    Vtk {
        /// The file.
        path: PathBuf,
        /// The encoder's message.
        message: String,
    },
    /// A chart could not be drawn (no data, a non-positive value on a log axis, a bad size,
    /// a rendering or PNG-encoding failure).
    #[error("{path}: plot: {message}")]
    Plot {
        /// The file.
        path: PathBuf,
        /// What went wrong.
        message: String,
    },
    /// The CSV encoder failed.
    #[error("{path}: CSV encoding: {message}")]
    Csv {
        /// The file.
        path: PathBuf,
        /// The encoder's message.
        message: String,
    },
}

/// Writes a file atomically: `write` fills a temporary file next to `path`, which is flushed,
/// synced and renamed over `path`. On any error the temporary file is removed and `path` is
/// left as it was.
///
/// Errors: [`OutputError::Io`], or what `write` returns.
pub fn write_atomically(
    path: &Path,
    write: impl FnOnce(&mut BufWriter<File>) -> Result<(), OutputError>,
) -> Result<(), OutputError> {
    let io = |source| OutputError::Io { path: path.to_path_buf(), source };
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let tmp = path.with_file_name(format!(".{name}.tmp-{}", std::process::id()));
    let result = (|| {
        let file = File::create(&tmp).map_err(io)?;
        let mut w = BufWriter::new(file);
        write(&mut w)?;
        let file = w.into_inner().map_err(|e| io(e.into_error()))?;
        file.sync_all().map_err(io)?;
        fs::rename(&tmp, path).map_err(io)
    })();
    if result.is_err() {
        let _ = fs::remove_file(&tmp);
    }
    result
}

/// One per-point field of a VTU file.
#[derive(Clone, Copy, Debug)]
pub enum Field<'a> {
    /// A scalar per point, with its name (units in the name, e.g. `"pressure_Pa"`).
    Scalar(&'a str, &'a [f64]),
    /// A 3-vector per point (2D data padded with 0).
    Vector(&'a str, &'a [[f64; 3]]),
    /// An integer label per point (e.g. droplet id).
    Label(&'a str, &'a [u32]),
}

impl Field<'_> {
    fn name(&self) -> &str {
        match self {
            Field::Scalar(n, _) | Field::Vector(n, _) | Field::Label(n, _) => n,
        }
    }
    fn len(&self) -> usize {
        match self {
            Field::Scalar(_, v) => v.len(),
            Field::Vector(_, v) => v.len(),
            Field::Label(_, v) => v.len(),
        }
    }
}

/// Writes points (m) with per-point fields as a VTK XML unstructured grid of vertex cells
/// (`.vtu`, ASCII, opens in ParaView), atomically.
///
/// Errors: [`OutputError::LengthMismatch`], [`OutputError::NotFinite`] (a position or field
/// value: nothing is written), [`OutputError::Vtk`], [`OutputError::Io`].
pub fn write_vtu(path: &Path, points: &[[f64; 3]], fields: &[Field<'_>]) -> Result<(), OutputError> {
    let n = points.len();
    for (index, p) in points.iter().enumerate() {
        if let Some(&value) = p.iter().find(|v| !v.is_finite()) {
            return Err(OutputError::NotFinite { field: "position".into(), index, value });
        }
    }
    let mut attributes = Vec::with_capacity(fields.len());
    for f in fields {
        if f.len() != n {
            return Err(OutputError::LengthMismatch { field: f.name().into(), got: f.len(), expected: n });
        }
        // `comps` values per point.
        let finite =
            |field: &str, comps: usize, values: &mut dyn Iterator<Item = f64>| -> Result<(), OutputError> {
                for (k, value) in values.enumerate() {
                    if !value.is_finite() {
                        return Err(OutputError::NotFinite { field: field.into(), index: k / comps, value });
                    }
                }
                Ok(())
            };
        attributes.push(match f {
            Field::Scalar(name, v) => {
                finite(name, 1, &mut v.iter().copied())?;
                Attribute::scalars(*name, 1).with_data(v.to_vec())
            }
            Field::Vector(name, v) => {
                finite(name, 3, &mut v.iter().flatten().copied())?;
                Attribute::vectors(*name).with_data(v.iter().flatten().copied().collect::<Vec<f64>>())
            }
            Field::Label(name, v) => Attribute::scalars(*name, 1).with_data(v.to_vec()),
        });
    }
    let piece = UnstructuredGridPiece {
        points: IOBuffer::new(points.iter().flatten().copied().collect::<Vec<f64>>()),
        cells: Cells {
            cell_verts: VertexNumbers::XML {
                connectivity: (0..n as u64).collect(),
                offsets: (1..=n as u64).collect(),
            },
            types: vec![CellType::Vertex; n],
        },
        data: Attributes { point: attributes, cell: Vec::new() },
    };
    let vtk = Vtk {
        version: Version::new((1, 0)),
        title: String::new(),
        byte_order: ByteOrder::LittleEndian,
        data: DataSet::inline(piece),
        file_path: None,
    };
    write_atomically(path, |w| {
        vtk.write_xml(w).map_err(|e| OutputError::Vtk { path: path.to_path_buf(), message: e.to_string() })
    })
}

/// Writes a CSV table (a header row, then one row per entry of `rows`), atomically. Values
/// are written with Rust's shortest round-trip formatting.
///
/// Errors: [`OutputError::LengthMismatch`] (a row of a different width than the header),
/// [`OutputError::NotFinite`] (nothing is written), [`OutputError::Csv`], [`OutputError::Io`].
pub fn write_csv(path: &Path, header: &[&str], rows: &[Vec<f64>]) -> Result<(), OutputError> {
    for (index, row) in rows.iter().enumerate() {
        if row.len() != header.len() {
            return Err(OutputError::LengthMismatch {
                field: format!("row {index}"),
                got: row.len(),
                expected: header.len(),
            });
        }
        if let Some((k, &value)) = row.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(OutputError::NotFinite { field: header[k].into(), index, value });
        }
    }
    let csv_err = |e: csv::Error| OutputError::Csv { path: path.to_path_buf(), message: e.to_string() };
    write_atomically(path, |w| {
        let mut out = csv::Writer::from_writer(w);
        out.write_record(header).map_err(csv_err)?;
        for row in rows {
            out.write_record(row.iter().map(f64::to_string)).map_err(csv_err)?;
        }
        out.flush().map_err(|source| OutputError::Io { path: path.to_path_buf(), source })
    })
}

/// Writes a text file (e.g. a JSON summary), atomically.
///
/// Errors: [`OutputError::Io`].
pub fn write_text(path: &Path, text: &str) -> Result<(), OutputError> {
    write_atomically(path, |w| {
        w.write_all(text.as_bytes()).map_err(|source| OutputError::Io { path: path.to_path_buf(), source })
    })
}
