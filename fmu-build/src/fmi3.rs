//! The FMI 3.0 archive of an FMU crate: the same compiled libraries as the FMI 2.0
//! archive, which export the `fmi3*` functions beside the `fmi2*` ones, repacked under
//! FMI 3.0's platform tuples with the FMI 3.0 `modelDescription.xml` the binary reports
//! of itself (`fmuexport_model_description3`, read by `main.rs` beside the FMI 2.0 one):
//!
//! ```text
//! target/fmu/fmi3/X.fmu
//! ├── modelDescription.xml                 (fmiVersion="3.0")
//! ├── binaries/x86_64-linux/X.so           (the linux64 library)
//! ├── binaries/x86_64-windows/X.dll        (the win64 library)
//! ├── binaries/x86_64-darwin/X.dylib       (the x86_64 slice of darwin64, before the merge)
//! ├── binaries/aarch64-darwin/X.dylib      (the arm64 slice)
//! ├── resources/…
//! └── documentation/index.html
//! ```
//!
//! FMI 3.0 has no universal folder, so the two darwin slices are kept apart. Nothing
//! is compiled a second time.

use std::path::{Path, PathBuf};

use crate::platform::{self, Platform, Request};

/// Directory of the committed FMI 3.0 descriptions, under `modelDescription/`.
pub const DESCRIPTION_DIR: &str = "fmi3";

/// Directory of the FMI 3.0 archives, beside the FMI 2.0 ones.
pub const OUT_DIR: &str = "fmi3";

/// The FMI 3.0 platform tuple of an FMI 2.0 folder's library (or of one darwin slice).
fn tuple_of(folder: &str, target: &str) -> Option<&'static str> {
    match (folder, target) {
        ("linux64", _) => Some("x86_64-linux"),
        ("win64", _) => Some("x86_64-windows"),
        ("darwin64", "x86_64-apple-darwin") => Some("x86_64-darwin"),
        ("darwin64", "aarch64-apple-darwin") => Some("aarch64-darwin"),
        _ => None,
    }
}

/// The FMI 3.0 archive beside the FMI 2.0 archive `fmi2`: `<dir>/fmi3/<file name>`.
pub fn archive_of(fmi2: &Path) -> PathBuf {
    let dir = fmi2.parent().unwrap_or(Path::new("."));
    dir.join(OUT_DIR).join(fmi2.file_name().unwrap_or_default())
}

/// Where the committed FMI 3.0 description of `identifier` lives.
pub fn committed_path(root: &Path, identifier: &str) -> PathBuf {
    root.join("modelDescription")
        .join(DESCRIPTION_DIR)
        .join(format!("{identifier}.xml"))
}

/// The binaries of the FMI 3.0 archive: (path inside the archive, library file), from
/// the FMI 2.0 platforms built (`binaries`); a darwin64 build contributes its two
/// thin slices.
pub fn binaries(
    built: &[(Platform, PathBuf)],
    req: &Request,
) -> Result<Vec<(String, PathBuf)>, String> {
    let mut out = Vec::new();
    for (p, lib) in built {
        if p.targets.len() == 1 {
            let tuple = tuple_of(p.folder, p.targets[0])
                .ok_or_else(|| format!("no FMI 3.0 platform tuple for {}", p.folder))?;
            out.push((archive_path(tuple, p, &req.model_identifier), lib.clone()));
        } else {
            for &target in p.targets {
                let tuple = tuple_of(p.folder, target).ok_or_else(|| {
                    format!("no FMI 3.0 platform tuple for {} {target}", p.folder)
                })?;
                let slice = platform::library_path(p, target, req);
                if !slice.is_file() {
                    return Err(format!("{} is missing", slice.display()));
                }
                out.push((archive_path(tuple, p, &req.model_identifier), slice));
            }
        }
    }
    Ok(out)
}

fn archive_path(tuple: &str, p: &Platform, identifier: &str) -> String {
    format!("binaries/{tuple}/{}", p.fmu_file_name(identifier))
}

/// The FMI 3.0 archive's files: those of the FMI 2.0 archive (`fmi2_files`, whose
/// `modelDescription.xml` and `binaries/` are replaced) with `xml` and `binaries`.
pub fn files(
    fmi2_files: &[(String, Vec<u8>)],
    xml: &str,
    binaries: &[(String, PathBuf)],
) -> Result<Vec<(String, Vec<u8>)>, String> {
    let mut files: Vec<(String, Vec<u8>)> =
        vec![("modelDescription.xml".into(), xml.as_bytes().to_vec())];
    for (name, data) in fmi2_files {
        if name != "modelDescription.xml" && !name.starts_with("binaries/") {
            files.push((name.clone(), data.clone()));
        }
    }
    for (name, lib) in binaries {
        let data = std::fs::read(lib).map_err(|e| format!("{}: {e}", lib.display()))?;
        files.push((name.clone(), data));
    }
    Ok(files)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tuples() {
        assert_eq!(tuple_of("linux64", "x"), Some("x86_64-linux"));
        assert_eq!(tuple_of("win64", "x"), Some("x86_64-windows"));
        assert_eq!(
            tuple_of("darwin64", "aarch64-apple-darwin"),
            Some("aarch64-darwin")
        );
        assert_eq!(
            tuple_of("darwin64", "x86_64-apple-darwin"),
            Some("x86_64-darwin")
        );
        assert_eq!(tuple_of("darwin64", "universal"), None);
        let fmi2 = vec![
            ("modelDescription.xml".to_string(), b"2.0".to_vec()),
            ("binaries/linux64/X.so".to_string(), b"elf".to_vec()),
            ("resources/p.json".to_string(), b"{}".to_vec()),
        ];
        let f = files(&fmi2, "3.0", &[]).unwrap();
        assert_eq!(f[0], ("modelDescription.xml".into(), b"3.0".to_vec()));
        assert_eq!(f.len(), 2);
        assert_eq!(f[1].0, "resources/p.json");
    }
}
