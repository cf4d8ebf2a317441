//! `fmu-build`: build and pack every FMU crate of the workspace.
//!
//! An FMU crate is a workspace package with a `[package.metadata.fmu]` table:
//!
//! ```toml
//! [package.metadata.fmu]
//! model-identifier = "UuvTmvSeparation"
//! resources = ["../../resources/parameters.json"]   # optional, copied to resources/
//! osp-description = "X_OspModelDescription.xml"     # optional, with --osp
//! ```
//!
//! For each one it builds the release cdylib, asks the binary itself for its
//! `modelDescription.xml` (so description and GUID always match the binary) and for
//! the resource files it generates from its declarations (e.g. its default parameters),
//! checks or updates the committed copies (`modelDescription/<model-identifier>.xml`,
//! and the `resources` entry of the same file name), replaces resources the user names
//! with `--resource NAME=FILE`, asks the binary whether it would instantiate from the
//! resources so assembled (a bad file is refused here, not by the master), and writes
//! `target/fmu/<model-identifier>.fmu`, and the FMI 3.0 archive of the same binaries,
//! `target/fmu/fmi3/<model-identifier>.fmu` (`fmi3.rs`). It knows no model: everything model-specific
//! comes from the crate's metadata and its binary.
//!
//! ```text
//! X.fmu
//! ├── modelDescription.xml
//! ├── binaries/linux64/X.so          (host build)
//! ├── binaries/win64/X.dll           (x86_64-pc-windows-gnu, mingw-w64)
//! ├── binaries/darwin64/X.dylib      (universal x86_64 + arm64, cargo-zigbuild)
//! ├── resources/…
//! └── documentation/index.html
//! ```
//!
//! A platform this machine cannot build (a missing target or tool) is reported and
//! left out; the others are still packed (`docs/platforms.md`).

use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode};

use clap::Parser;
use platform::{Platform, LINUX64, PLATFORMS};
use zip::write::SimpleFileOptions;

mod fmi3;
mod platform;

#[derive(Parser, Debug)]
#[command(about = "Build and pack the FMI 2.0 and FMI 3.0 co-simulation FMUs of the workspace")]
struct Args {
    /// Only these FMUs (model identifier or package name); default: all.
    #[arg(long = "fmu")]
    fmus: Vec<String>,
    /// Directory for the .fmu files.
    #[arg(long, default_value = "target/fmu")]
    out_dir: PathBuf,
    /// The .fmu file to write (with exactly one --fmu).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Ship FILE as resources/NAME, replacing the crate's own file of that name or
    /// adding one (with exactly one --fmu; repeatable), e.g.
    /// `--resource hydro.json=fit/hydro.json` for the plant's coefficient database. The
    /// FMU's binary checks the resources before they are packed.
    #[arg(long = "resource", value_name = "NAME=FILE")]
    resources: Vec<String>,
    /// Also write each FMU's OSP sidecar (<id>_OspModelDescription.xml) next to it.
    #[arg(long)]
    osp: bool,
    /// Do not run cargo; pack the libraries already built.
    #[arg(long)]
    skip_cargo: bool,
    /// Platforms to build and pack (linux64, win64, darwin64; repeat or comma-separate).
    /// Default: all three; one this machine cannot build is reported and left out.
    /// linux64, the host, is always built: the model description is read from it.
    #[arg(long = "platform", value_delimiter = ',')]
    platforms: Vec<String>,
    /// Only check that the committed model descriptions and generated resources are
    /// current.
    #[arg(long)]
    check: bool,
    /// Rewrite the committed model descriptions and generated resources from the code
    /// (commit them).
    #[arg(long)]
    update: bool,
    /// Show cargo's build output (by default it is shown only when a build fails).
    #[arg(long, short)]
    verbose: bool,
    /// List the FMU crates and exit.
    #[arg(long)]
    list: bool,
}

/// One FMU crate of the workspace.
#[derive(Debug, Clone)]
struct FmuCrate {
    package: String,
    lib_name: String,
    identifier: String,
    dir: PathBuf,
    resources: Vec<PathBuf>,
    osp: Option<PathBuf>,
}

fn root() -> PathBuf {
    let r = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    r.canonicalize().unwrap_or(r)
}

fn cargo() -> String {
    std::env::var("CARGO").unwrap_or_else(|_| "cargo".into())
}

fn target_dir(root: &Path) -> PathBuf {
    std::env::var("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|_| root.join("target"))
}

/// The FMU crates, from `cargo metadata`.
fn discover(root: &Path) -> Result<Vec<FmuCrate>, String> {
    let out = Command::new(cargo())
        .current_dir(root)
        .args(["metadata", "--no-deps", "--format-version", "1"])
        .output()
        .map_err(|e| format!("cannot run cargo metadata: {e}"))?;
    if !out.status.success() {
        return Err(format!(
            "cargo metadata failed: {}",
            String::from_utf8_lossy(&out.stderr)
        ));
    }
    let meta: serde_json::Value =
        serde_json::from_slice(&out.stdout).map_err(|e| format!("cargo metadata: {e}"))?;
    let mut fmus = Vec::new();
    for pkg in meta["packages"].as_array().into_iter().flatten() {
        let Some(fmu) = pkg["metadata"].get("fmu") else {
            continue;
        };
        let package = pkg["name"].as_str().unwrap_or_default().to_string();
        let manifest = PathBuf::from(pkg["manifest_path"].as_str().unwrap_or_default());
        let dir = manifest.parent().map(Path::to_path_buf).unwrap_or_default();
        let identifier = fmu["model-identifier"]
            .as_str()
            .ok_or_else(|| format!("{package}: [package.metadata.fmu] needs model-identifier"))?
            .to_string();
        let lib_name = pkg["targets"]
            .as_array()
            .into_iter()
            .flatten()
            .find(|t| {
                t["crate_types"]
                    .as_array()
                    .is_some_and(|k| k.iter().any(|k| k == "cdylib"))
            })
            .and_then(|t| t["name"].as_str())
            .ok_or_else(|| format!("{package}: an FMU crate needs a cdylib library target"))?
            .replace('-', "_");
        let resources = fmu["resources"]
            .as_array()
            .into_iter()
            .flatten()
            .filter_map(|r| r.as_str())
            .map(|r| {
                let p = dir.join(r);
                p.canonicalize().unwrap_or(p)
            })
            .collect();
        let osp = fmu["osp-description"].as_str().map(|o| dir.join(o));
        fmus.push(FmuCrate {
            package,
            lib_name,
            identifier,
            dir,
            resources,
            osp,
        });
    }
    fmus.sort_by(|a, b| a.identifier.cmp(&b.identifier));
    Ok(fmus)
}

/// A text a built FMU library reports of itself through one of the layer's packaging
/// symbols (`fmuexport_model_description`, `fmuexport_generated_resources`), which copy
/// into a buffer and return the full length.
fn text_of(lib: &Path, symbol: &str) -> Result<String, String> {
    // SAFETY: the library is one of this workspace's FMU crates, built just now; its
    // initialisers are Rust's and the symbol has this signature (export_fmu!).
    unsafe {
        let l = libloading::Library::new(lib).map_err(|e| format!("{}: {e}", lib.display()))?;
        let f: libloading::Symbol<unsafe extern "C" fn(*mut std::ffi::c_char, usize) -> usize> =
            l.get(symbol.as_bytes()).map_err(|e| {
                format!(
                    "{}: {e} (not built with fmi_export::export_fmu!?)",
                    lib.display()
                )
            })?;
        let n = f(std::ptr::null_mut(), 0);
        let mut buf = vec![0u8; n + 1];
        f(buf.as_mut_ptr() as *mut std::ffi::c_char, buf.len());
        buf.truncate(n);
        String::from_utf8(buf).map_err(|e| format!("{}: {symbol} is not UTF-8: {e}", lib.display()))
    }
}

/// The resource files a built FMU library generates from its declarations: (name, text).
fn generated_resources(lib: &Path) -> Result<Vec<(String, String)>, String> {
    let json = text_of(lib, "fmuexport_generated_resources")?;
    let list: Vec<serde_json::Value> = serde_json::from_str(&json)
        .map_err(|e| format!("{}: generated resources: {e}", lib.display()))?;
    Ok(list
        .iter()
        .map(|r| {
            (
                r["name"].as_str().unwrap_or_default().to_string(),
                r["text"].as_str().unwrap_or_default().to_string(),
            )
        })
        .collect())
}

/// Ask a built FMU library whether it would instantiate from the resource directory
/// `dir`; the error is the model's reason.
fn check_resources(lib: &Path, dir: &Path) -> Result<(), String> {
    let c_dir = std::ffi::CString::new(dir.to_string_lossy().into_owned())
        .map_err(|e| format!("{}: {e}", dir.display()))?;
    // SAFETY: as in `text_of`; `fmuexport_check_resources` takes a NUL-terminated path.
    let verdict = unsafe {
        let l = libloading::Library::new(lib).map_err(|e| format!("{}: {e}", lib.display()))?;
        let f: libloading::Symbol<
            unsafe extern "C" fn(*const std::ffi::c_char, *mut std::ffi::c_char, usize) -> usize,
        > = l
            .get(b"fmuexport_check_resources")
            .map_err(|e| format!("{}: {e}", lib.display()))?;
        let n = f(c_dir.as_ptr(), std::ptr::null_mut(), 0);
        let mut buf = vec![0u8; n + 1];
        f(
            c_dir.as_ptr(),
            buf.as_mut_ptr() as *mut std::ffi::c_char,
            buf.len(),
        );
        buf.truncate(n);
        String::from_utf8_lossy(&buf).into_owned()
    };
    if verdict.is_empty() {
        Ok(())
    } else {
        Err(verdict)
    }
}

/// The `--resource NAME=FILE` overrides: (name, file).
fn resource_overrides(args: &Args, root: &Path) -> Result<Vec<(String, PathBuf)>, String> {
    args.resources
        .iter()
        .map(|r| {
            let (name, file) = r
                .split_once('=')
                .filter(|(n, f)| !n.is_empty() && !f.is_empty() && !n.contains(['/', '\\']))
                .ok_or_else(|| format!("--resource `{r}`: expected NAME=FILE (a file name in resources/, then a path)"))?;
            let file = PathBuf::from(file);
            let file = if file.is_absolute() { file } else { root.join(file) };
            Ok((name.to_string(), file))
        })
        .collect()
}

/// Compare or rewrite a committed, generated file.
fn committed(path: &Path, generated: &str, args: &Args, how: &str) -> Result<(), String> {
    if args.update {
        if let Some(dir) = path.parent() {
            fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
        }
        fs::write(path, generated).map_err(|e| format!("{}: {e}", path.display()))?;
        println!("wrote {}", path.display());
        return Ok(());
    }
    let text = fs::read_to_string(path).unwrap_or_default();
    if text != generated {
        return Err(format!(
            "{} is stale ({how}): run `cargo run -p fmu-build -- --update` and commit it",
            path.display()
        ));
    }
    Ok(())
}

fn pack(out: &Path, files: &[(String, Vec<u8>)]) -> Result<(), String> {
    if let Some(dir) = out.parent() {
        fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    }
    // Write to a temporary file and rename, so a failed build never leaves half an FMU.
    let tmp = out.with_extension("fmu.part");
    {
        let f = fs::File::create(&tmp).map_err(|e| format!("{}: {e}", tmp.display()))?;
        let mut zip = zip::ZipWriter::new(f);
        let opts =
            SimpleFileOptions::default().compression_method(zip::CompressionMethod::Deflated);
        for (name, data) in files {
            zip.start_file(name.as_str(), opts)
                .map_err(|e| e.to_string())?;
            zip.write_all(data).map_err(|e| e.to_string())?;
        }
        zip.finish().map_err(|e| e.to_string())?;
    }
    fs::rename(&tmp, out).map_err(|e| e.to_string())
}

fn documentation(fmu: &FmuCrate, xml: &str) -> String {
    let attr = |name: &str| {
        xml.split(&format!(" {name}=\""))
            .nth(1)
            .and_then(|s| s.split('"').next())
            .unwrap_or_default()
            .to_string()
    };
    format!(
        "<!DOCTYPE html><html><head><meta charset=\"utf-8\"><title>{id}</title></head><body>\n\
         <h1>{id}</h1>\n<p>{desc}</p>\n\
         <p>Variables, units and start values: modelDescription.xml. Built by fmu-build from the \
         crate <code>{pkg}</code>; source and documentation: the project's README.</p>\n\
         </body></html>\n",
        id = fmu.identifier,
        desc = attr("description"),
        pkg = fmu.package
    )
}

fn run(args: Args) -> Result<(), String> {
    let root = root();
    let all = discover(&root)?;
    if args.list {
        for f in &all {
            println!("{:<22} {} ({})", f.identifier, f.package, f.dir.display());
        }
        return Ok(());
    }
    let selected: Vec<FmuCrate> = if args.fmus.is_empty() {
        all.clone()
    } else {
        let mut s = Vec::new();
        for want in &args.fmus {
            match all
                .iter()
                .find(|f| &f.identifier == want || &f.package == want)
            {
                Some(f) => s.push(f.clone()),
                None => {
                    return Err(format!(
                        "no FMU `{want}` in the workspace (have: {})",
                        all.iter()
                            .map(|f| f.identifier.as_str())
                            .collect::<Vec<_>>()
                            .join(", ")
                    ))
                }
            }
        }
        s
    };
    if args.out.is_some() && selected.len() != 1 {
        return Err("--out names one file: choose one FMU with --fmu".into());
    }
    let overrides = resource_overrides(&args, &root)?;
    if !overrides.is_empty() && selected.len() != 1 {
        return Err("--resource applies to one FMU: choose it with --fmu".into());
    }
    if std::env::consts::OS != "linux" || std::env::consts::ARCH != "x86_64" {
        return Err("fmu-build runs on x86_64 Linux (it cross-builds win64 and darwin64)".into());
    }
    // linux64, the host, always comes first: the model description is read from it.
    let mut platforms: Vec<Platform> = vec![LINUX64];
    let wanted: Vec<Platform> = if args.platforms.is_empty() {
        PLATFORMS.to_vec()
    } else {
        args.platforms
            .iter()
            .map(|f| {
                platform::by_folder(f)
                    .ok_or_else(|| format!("unknown platform `{f}` (linux64, win64, darwin64)"))
            })
            .collect::<Result<_, _>>()?
    };
    for p in wanted {
        if !platforms.iter().any(|q| q.folder == p.folder) {
            platforms.push(p);
        }
    }
    if args.check || args.update {
        platforms.truncate(1);
    }
    for f in &selected {
        let request = platform::Request {
            root: root.clone(),
            target_dir: target_dir(&root),
            package: f.package.clone(),
            lib_name: f.lib_name.clone(),
            model_identifier: f.identifier.clone(),
            skip_cargo: args.skip_cargo,
            verbose: args.verbose,
        };
        let mut binaries = Vec::new();
        for p in &platforms {
            match platform::build(p, &request) {
                Ok(lib) => binaries.push((*p, lib)),
                Err(e @ platform::BuildError::Unavailable { .. }) if p.folder != LINUX64.folder => {
                    eprintln!("fmu-build: {}: {e}", f.identifier)
                }
                Err(e) => return Err(format!("{}: {e}", f.identifier)),
            }
        }
        let host_lib = &binaries[0].1;
        let xml = text_of(host_lib, "fmuexport_model_description")?;
        let md = root
            .join("modelDescription")
            .join(format!("{}.xml", f.identifier));
        committed(&md, &xml, &args, "generated from the variable table")?;
        let xml3 = text_of(host_lib, "fmuexport_model_description3")?;
        let md3 = fmi3::committed_path(&root, &f.identifier);
        committed(&md3, &xml3, &args, "generated from the variable table")?;
        for (name, text) in generated_resources(host_lib)? {
            let copy = f
                .resources
                .iter()
                .find(|r| r.file_name().is_some_and(|n| n.to_string_lossy() == name))
                .ok_or_else(|| {
                    format!(
                        "{}: the model generates resources/{name}, but [package.metadata.fmu] resources lists no committed copy of it",
                        f.identifier
                    )
                })?;
            committed(
                copy,
                &text,
                &args,
                "generated from the model's declarations",
            )?;
            if args.check {
                println!("{} is current", copy.display());
            }
        }
        if args.check || args.update {
            if !args.update {
                println!("{} is current", md.display());
                println!("{} is current", md3.display());
            }
            continue;
        }
        let mut files: Vec<(String, Vec<u8>)> = vec![
            ("modelDescription.xml".into(), xml.clone().into_bytes()),
            (
                "documentation/index.html".into(),
                documentation(f, &xml).into_bytes(),
            ),
        ];
        for (p, lib) in &binaries {
            let data = fs::read(lib).map_err(|e| format!("{}: {e}", lib.display()))?;
            files.push((p.fmu_path(&f.identifier), data));
        }
        let mut resources: Vec<(String, Vec<u8>)> = Vec::new();
        for r in &f.resources {
            let name = r
                .file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default();
            let data = fs::read(r).map_err(|e| format!("{}: {e}", r.display()))?;
            resources.push((name, data));
        }
        for (name, file) in &overrides {
            let data = fs::read(file).map_err(|e| format!("{}: {e}", file.display()))?;
            resources.retain(|(n, _)| n != name);
            resources.push((name.clone(), data));
        }
        if !overrides.is_empty() {
            // The binary checks what the master would get, from a staging copy.
            let stage = target_dir(&root)
                .join("fmu-build")
                .join(&f.identifier)
                .join("resources");
            let _ = fs::remove_dir_all(&stage);
            fs::create_dir_all(&stage).map_err(|e| format!("{}: {e}", stage.display()))?;
            for (name, data) in &resources {
                fs::write(stage.join(name), data)
                    .map_err(|e| format!("{}: {e}", stage.display()))?;
            }
            check_resources(host_lib, &stage).map_err(|e| {
                format!(
                    "{}: the FMU would not instantiate from these resources: {e}",
                    f.identifier
                )
            })?;
        }
        files.extend(
            resources
                .into_iter()
                .map(|(name, data)| (format!("resources/{name}"), data)),
        );
        let out_dir = if args.out_dir.is_absolute() {
            args.out_dir.clone()
        } else {
            root.join(&args.out_dir)
        };
        let out = match &args.out {
            Some(o) if o.is_absolute() => o.clone(),
            Some(o) => root.join(o),
            None => out_dir.join(format!("{}.fmu", f.identifier)),
        };
        pack(&out, &files)?;
        println!("wrote {}", out.display());
        let out3 = fmi3::archive_of(&out);
        pack(
            &out3,
            &fmi3::files(&files, &xml3, &fmi3::binaries(&binaries, &request)?)?,
        )?;
        println!("wrote {}", out3.display());
        if args.osp {
            if let Some(osp) = &f.osp {
                let side = out.with_file_name(format!("{}_OspModelDescription.xml", f.identifier));
                fs::copy(osp, &side).map_err(|e| format!("{}: {e}", osp.display()))?;
                println!("wrote {}", side.display());
            }
        }
    }
    Ok(())
}

fn main() -> ExitCode {
    match run(Args::parse()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("fmu-build: {e}");
            ExitCode::FAILURE
        }
    }
}
