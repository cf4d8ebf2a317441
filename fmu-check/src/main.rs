//! `fmu-check DIR`: check the shared libraries of an unpacked FMU (DIR/binaries/<platform>/
//! <modelIdentifier>.<so|dll|dylib>) and print a JSON report, one entry per platform folder.
//! `--expect linux64,win64,darwin64` also requires those folders. Exit status 1 on any problem.

use std::path::PathBuf;
use std::process::ExitCode;

fn main() -> ExitCode {
    let mut args = std::env::args().skip(1);
    let mut dir = None;
    let mut expect: Vec<String> = Vec::new();
    while let Some(a) = args.next() {
        match a.as_str() {
            "--expect" => {
                expect = args
                    .next()
                    .unwrap_or_default()
                    .split(',')
                    .filter(|s| !s.is_empty())
                    .map(String::from)
                    .collect()
            }
            _ if dir.is_none() => dir = Some(PathBuf::from(a)),
            _ => {
                eprintln!("usage: fmu-check DIR [--expect linux64,win64,darwin64]");
                return ExitCode::from(2);
            }
        }
    }
    let Some(dir) = dir else {
        eprintln!("usage: fmu-check DIR [--expect linux64,win64,darwin64]");
        return ExitCode::from(2);
    };
    let mut reports = Vec::new();
    let mut problems: Vec<String> = Vec::new();
    let mut folders: Vec<PathBuf> = std::fs::read_dir(dir.join("binaries"))
        .map(|rd| rd.flatten().map(|e| e.path()).collect())
        .unwrap_or_default();
    folders.sort();
    let mut seen = Vec::new();
    for folder in folders {
        let name = folder
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        let mut files: Vec<PathBuf> = std::fs::read_dir(&folder)
            .map(|rd| rd.flatten().map(|e| e.path()).collect())
            .unwrap_or_default();
        files.sort();
        for file in files {
            let lib = std::fs::read(&file)
                .map_err(|e| e.to_string())
                .and_then(|d| fmu_check::read_library(&d));
            match lib {
                Ok(lib) => {
                    let mut r = fmu_check::to_json(&name, &lib);
                    r["file"] = file.display().to_string().into();
                    for p in fmu_check::problems(&name, &lib) {
                        problems.push(format!("{}: {p}", file.display()));
                    }
                    reports.push(r);
                }
                Err(e) => problems.push(format!("{}: {e}", file.display())),
            }
        }
        seen.push(name);
    }
    for e in &expect {
        if !seen.contains(e) {
            problems.push(format!("binaries/{e} is missing"));
        }
    }
    let out = serde_json::json!({ "platforms": seen, "libraries": reports, "problems": problems });
    println!("{}", serde_json::to_string_pretty(&out).unwrap_or_default());
    if problems.is_empty() {
        ExitCode::SUCCESS
    } else {
        for p in &problems {
            eprintln!("fmu-check: {p}");
        }
        ExitCode::FAILURE
    }
}
