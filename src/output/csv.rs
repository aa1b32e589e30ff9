//! The time series as CSV: one row per sample, written as the run goes, so an interrupted or
//! unstable run keeps every row up to its end.

use crate::lab::Sample;
use std::io::Write;
use std::path::{Path, PathBuf};

/// The CSV header, in the order of [`sample_row`].
pub const SAMPLE_CSV_HEADER: &str = "step,time_s,axial_strain,radial_strain,volumetric_strain,\
axial_stress_mpa,deviatoric_stress_mpa,confinement_mpa,lateral_stress_mpa,bts_load_n,\
bts_stress_mpa,broken_tension,broken_shear,contacts";

/// One CSV row of a sample.
pub fn sample_row(s: &Sample) -> String {
    format!(
        "{},{:.6e},{:.6e},{:.6e},{:.6e},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{},{},{}",
        s.step,
        s.time_s,
        s.axial_strain,
        s.radial_strain,
        s.volumetric_strain,
        s.axial_stress_mpa,
        s.deviatoric_stress_mpa,
        s.confinement_mpa,
        s.lateral_stress_mpa,
        s.bts_load_n,
        s.bts_stress_mpa,
        s.broken_tension,
        s.broken_shear,
        s.contacts
    )
}

/// A CSV file of samples being written.
pub struct CsvWriter {
    file: std::io::BufWriter<std::fs::File>,
    path: PathBuf,
    written: usize,
}

impl CsvWriter {
    /// Create `path` (its folder must exist) and write the header.
    pub fn create(path: &Path) -> std::io::Result<CsvWriter> {
        let mut file = std::io::BufWriter::new(std::fs::File::create(path)?);
        writeln!(file, "{SAMPLE_CSV_HEADER}")?;
        Ok(CsvWriter {
            file,
            path: path.to_path_buf(),
            written: 0,
        })
    }

    /// Append the samples not written yet (`samples` is the whole series so far).
    pub fn append(&mut self, samples: &[Sample]) -> std::io::Result<()> {
        for s in &samples[self.written.min(samples.len())..] {
            writeln!(self.file, "{}", sample_row(s))?;
        }
        self.written = samples.len();
        Ok(())
    }

    pub fn flush(&mut self) -> std::io::Result<()> {
        self.file.flush()
    }

    pub fn path(&self) -> &Path {
        &self.path
    }
}
