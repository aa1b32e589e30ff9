//! The cache of a calibration's runs: one JSON line a run, keyed by the specimen's values,
//! the count and the seed, so an interrupted calibration resumes where it stopped.

use super::*;

/// One run's figures, as the cache keeps them.
#[derive(Clone, Copy, Debug, serde::Serialize, serde::Deserialize)]
pub(super) struct RunResult {
    pub(super) peak_mpa: f64,
    pub(super) young_modulus_gpa: Option<f64>,
    pub(super) alpha: f64,
    /// A cache written before USC targets existed has no such field.
    #[serde(default)]
    pub(super) usc_plateau_mpa: Option<f64>,
}

impl From<&Summary> for RunResult {
    fn from(s: &Summary) -> Self {
        RunResult {
            peak_mpa: s.peak_stress_mpa,
            young_modulus_gpa: s.young_modulus_gpa,
            alpha: s.alpha,
            usc_plateau_mpa: s.usc_plateau_mpa,
        }
    }
}

/// The runs made so far, by key; appended to a JSON-lines file as they complete.
pub(super) struct Cache {
    pub(super) runs: Mutex<HashMap<String, RunResult>>,
    pub(super) file: Option<PathBuf>,
    pub(super) made: Mutex<usize>,
    /// The keys read from the file (an earlier invocation's runs) not yet used by this one.
    pub(super) earlier: Mutex<std::collections::HashSet<String>>,
    /// Runs this calibration took from an earlier invocation.
    pub(super) reused: Mutex<usize>,
}

impl Cache {
    /// The cache at `path`, read; appended to only where `writes` (rank 0 of a calibration
    /// across ranks: the ranks read one file and one writes it).
    pub(super) fn open(path: Option<&Path>, writes: bool) -> Result<Cache, CalibrateError> {
        let mut runs = HashMap::new();
        if let Some(p) = path
            && let Ok(text) = std::fs::read_to_string(p)
        {
            for line in text.lines().filter(|l| !l.trim().is_empty()) {
                let (k, r): (String, RunResult) =
                    serde_json::from_str(line).map_err(|e| CalibrateError::Cache {
                        path: p.display().to_string(),
                        message: e.to_string(),
                    })?;
                runs.insert(k, r);
            }
        }
        Ok(Cache {
            earlier: Mutex::new(runs.keys().cloned().collect()),
            runs: Mutex::new(runs),
            file: path.filter(|_| writes).map(Path::to_path_buf),
            made: Mutex::new(0),
            reused: Mutex::new(0),
        })
    }

    pub(super) fn key(spec: &Specimen, spheres: Option<usize>, seed: u64) -> String {
        // The file as the run sees it: every value, no comments.
        let body = serde_json::to_string(&spec.file()).unwrap_or_default();
        format!("{:016x}|{spheres:?}|{seed}", fnv1a(body.as_bytes()))
    }

    pub(super) fn get(&self, key: &str) -> Option<RunResult> {
        let hit = self
            .runs
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .get(key)
            .copied();
        if hit.is_some()
            && self
                .earlier
                .lock()
                .unwrap_or_else(|e| e.into_inner())
                .remove(key)
        {
            *self.reused.lock().unwrap_or_else(|e| e.into_inner()) += 1;
        }
        hit
    }

    pub(super) fn put(&self, key: String, r: RunResult) -> Result<(), CalibrateError> {
        *self.made.lock().unwrap_or_else(|e| e.into_inner()) += 1;
        if let Some(p) = &self.file {
            use std::io::Write;
            let line = serde_json::to_string(&(&key, &r)).unwrap_or_default();
            let err = |e: std::io::Error| CalibrateError::Cache {
                path: p.display().to_string(),
                message: e.to_string(),
            };
            let mut f = std::fs::OpenOptions::new()
                .create(true)
                .append(true)
                .open(p)
                .map_err(err)?;
            writeln!(f, "{line}").map_err(err)?;
        }
        self.runs
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .insert(key, r);
        Ok(())
    }
}

/// 64-bit FNV-1a: a stable hash for cache keys (std's hasher is not stable across builds).
pub(super) fn fnv1a(bytes: &[u8]) -> u64 {
    use std::io::Write;
    let mut h = crate::solver::digest::Fnv1a::default();
    // Writing to the hash cannot fail.
    let _ = h.write_all(bytes);
    h.0
}
