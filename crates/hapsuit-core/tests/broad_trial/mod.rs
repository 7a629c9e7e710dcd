//! BROAD's trials (../shared/data/broad) for the integration tests that run real recordings.
//! Each test file uses part of it.
#![allow(dead_code)]

use std::path::{Path, PathBuf};

use nalgebra::Vector3;

pub fn broad_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/data/broad")
}

/// The trials' files, sorted by name.
pub fn broad_paths() -> Vec<PathBuf> {
    let mut paths: Vec<PathBuf> = std::fs::read_dir(broad_dir())
        .unwrap_or_else(|e| panic!("{}: BROAD's trials (../shared/data/broad): {e}", broad_dir().display()))
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "mat"))
        .collect();
    paths.sort();
    paths
}

/// One BROAD trial's (rate, gyr, acc, mag) rows: fields `imu_gyr`, `imu_acc`, `imu_mag` (N × 3),
/// `sampling_rate`, as python/hapsuit/broad.py reads them.
pub fn broad_trial(path: &Path) -> (f64, Vec<[Vector3<f64>; 3]>) {
    let file = std::fs::File::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mat = matfile::MatFile::parse(file).unwrap_or_else(|e| panic!("{}: not a MATLAB v5 file: {e:?}", path.display()));
    let field = |name: &str| -> (Vec<f64>, usize) {
        let a = mat.find_by_name(name).unwrap_or_else(|| panic!("{}: field {name} is missing", path.display()));
        let matfile::NumericData::Double { real, .. } = a.data() else { panic!("{}: field {name}: expected doubles", path.display()) };
        (real.clone(), a.size()[0])
    };
    let rate_hz = field("sampling_rate").0[0];
    let columns = ["imu_gyr", "imu_acc", "imu_mag"].map(|name| {
        let (v, n) = field(name);
        assert_eq!(v.len(), 3 * n, "{}: field {name}: expected N × 3", path.display());
        v
    });
    let n = columns[0].len() / 3;
    // Column-major (MATLAB's order): row i's axis k is at k·n + i.
    let rows = (0..n).map(|i| columns.each_ref().map(|c| Vector3::new(c[i], c[n + i], c[2 * n + i]))).collect();
    (rate_hz, rows)
}
