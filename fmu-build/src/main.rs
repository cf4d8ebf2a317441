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
//! `modelDescription.xml` (so description and GUID always match the binary), checks
//! or updates the committed copy in `modelDescription/<model-identifier>.xml`, and
//! writes `target/fmu/<model-identifier>.fmu`:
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
use uuv_tmv::hydro_db::{self, HydroDatabase};
use uuv_tmv::physics::Params;
use zip::write::SimpleFileOptions;

mod platform;

#[derive(Parser, Debug)]
#[command(about = "Build and pack the FMI 2.0 co-simulation FMUs of the workspace")]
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
    /// UuvTmvSeparation: parameter file to ship as resources/parameters.json.
    #[arg(long)]
    params: Option<PathBuf>,
    /// UuvTmvSeparation: coefficient database (from hydro-fit) to ship as
    /// resources/hydro.json; its fmu_parameters override parameters.json at
    /// instantiation.
    #[arg(long)]
    hydro: Option<PathBuf>,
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
    /// Only check that the committed modelDescription/*.xml and
    /// resources/parameters.json are current.
    #[arg(long)]
    check: bool,
    /// Rewrite the committed modelDescription/*.xml and resources/parameters.json
    /// from the code (commit them).
    #[arg(long)]
    update: bool,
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
            .map(|r| dir.join(r))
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

/// The modelDescription.xml a built FMU library reports of itself.
fn description_of(lib: &Path) -> Result<String, String> {
    // SAFETY: the library is one of this workspace's FMU crates, built just now; its
    // initialisers are Rust's and `fmuexport_model_description` has this signature.
    unsafe {
        let l = libloading::Library::new(lib).map_err(|e| format!("{}: {e}", lib.display()))?;
        let f: libloading::Symbol<unsafe extern "C" fn(*mut std::ffi::c_char, usize) -> usize> =
            l.get(b"fmuexport_model_description").map_err(|e| {
                format!(
                    "{}: {e} (not built with fmi2_export::export_fmu!?)",
                    lib.display()
                )
            })?;
        let n = f(std::ptr::null_mut(), 0);
        let mut buf = vec![0u8; n + 1];
        f(buf.as_mut_ptr() as *mut std::ffi::c_char, buf.len());
        buf.truncate(n);
        String::from_utf8(buf)
            .map_err(|e| format!("{}: description is not UTF-8: {e}", lib.display()))
    }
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

/// The plant's parameter file (and hydro database) as shipped.
fn plant_resources(
    args: &Args,
    root: &Path,
    files: &mut Vec<(String, Vec<u8>)>,
) -> Result<(), String> {
    let path = match &args.params {
        Some(p) if p.is_absolute() => p.clone(),
        Some(p) => root.join(p),
        None => root.join("resources/parameters.json"),
    };
    let text = fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut p = Params::from_json(&text).map_err(|e| format!("{}: {e}", path.display()))?;
    files.retain(|(n, _)| n != "resources/parameters.json");
    files.push(("resources/parameters.json".into(), text.into_bytes()));
    if let Some(h) = &args.hydro {
        let text = fs::read_to_string(h).map_err(|e| format!("{}: {e}", h.display()))?;
        let db = HydroDatabase::from_json(&text).map_err(|e| format!("{}: {e}", h.display()))?;
        // Refuse a database the FMU would refuse at instantiation.
        db.apply_to(&mut p)
            .map_err(|e| format!("{}: {e}", h.display()))?;
        files.push((format!("resources/{}", hydro_db::FILE), text.into_bytes()));
    }
    Ok(())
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
    let params_json = root.join("resources/parameters.json");
    committed(
        &params_json,
        &Params::default().to_json(),
        &args,
        "the plant's default parameters",
    )?;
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
        let xml = description_of(&binaries[0].1)?;
        let md = root
            .join("modelDescription")
            .join(format!("{}.xml", f.identifier));
        committed(&md, &xml, &args, "generated from the variable table")?;
        if args.check || args.update {
            if !args.update {
                println!("{} is current", md.display());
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
        for r in &f.resources {
            let name = r
                .file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default();
            let data = fs::read(r).map_err(|e| format!("{}: {e}", r.display()))?;
            files.push((format!("resources/{name}"), data));
        }
        if f.identifier == "UuvTmvSeparation" {
            plant_resources(&args, &root, &mut files)?;
        } else if (args.params.is_some() || args.hydro.is_some())
            && args
                .fmus
                .iter()
                .any(|w| w == &f.identifier || w == &f.package)
        {
            return Err(format!(
                "--params and --hydro apply to UuvTmvSeparation, not {}",
                f.identifier
            ));
        }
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
