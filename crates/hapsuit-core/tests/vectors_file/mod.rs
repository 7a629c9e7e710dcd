//! The shared-vector files' one rule (spec/vectors/README.md): a committed file is what the core
//! generates; `HAPSUIT_REGENERATE_VECTORS=1` rewrites it first (after a deliberate change).

use serde_json::Value;

/// Rewrites `path` with `doc` when asked, then checks the committed file equals `doc`; `how`
/// says how to regenerate.
pub fn check_committed(path: &str, doc: &Value, how: &str) {
    if std::env::var_os("HAPSUIT_REGENERATE_VECTORS").is_some() {
        let tmp = format!("{path}.tmp");
        std::fs::write(&tmp, serde_json::to_string_pretty(doc).unwrap() + "\n").unwrap();
        std::fs::rename(&tmp, path).unwrap();
    }
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{path}: {e} (regenerate: {how})"));
    let committed: Value = serde_json::from_str(&text).unwrap_or_else(|e| panic!("{path}: {e}"));
    assert_eq!(&committed, doc, "{path} differs from what the core computes (regenerate: {how})");
}
