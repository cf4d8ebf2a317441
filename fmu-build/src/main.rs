//! `fmu-build`: build the release cdylib and package `target/fmu/UuvTmvSeparation.fmu`.
//!
//! ```text
//! UuvTmvSeparation.fmu
//! ├── modelDescription.xml                 (generated from the variable table)
//! ├── binaries/linux64/UuvTmvSeparation.so (cargo's libuuv_tmv.so, renamed)
//! ├── binaries/win64/UuvTmvSeparation.dll  (x86_64-pc-windows-gnu, mingw-w64)
//! ├── binaries/darwin64/UuvTmvSeparation.dylib (universal x86_64 + arm64, cargo-zigbuild)
//! ├── resources/parameters.json            (default parameters; --params to replace)
//! ├── resources/hydro.json                 (optional, --hydro: coefficient database)
//! └── documentation/index.html
//! ```

use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::Parser;
use platform::{Platform, PLATFORMS};
use uuv_tmv::fmi::model_description::{model_description, MODEL_IDENTIFIER};
use uuv_tmv::fmi::resources::{apply_database, PARAMETER_FILE};
use uuv_tmv::hydro_db::{self, HydroDatabase};
use uuv_tmv::physics::Params;
use zip::write::SimpleFileOptions;

mod platform;

#[derive(Parser, Debug)]
#[command(about = "Build and package the UuvTmvSeparation FMI 2.0 co-simulation FMU")]
struct Args {
    /// Where to write the .fmu.
    #[arg(long, default_value = "target/fmu/UuvTmvSeparation.fmu")]
    out: PathBuf,
    /// Parameter file to ship as resources/parameters.json.
    #[arg(long, default_value = "resources/parameters.json")]
    params: PathBuf,
    /// Coefficient database (from hydro-fit) to ship as resources/hydro.json; its
    /// fmu_parameters override parameters.json at instantiation.
    #[arg(long)]
    hydro: Option<PathBuf>,
    /// Also write the OSP sidecar UuvTmvSeparation_OspModelDescription.xml next to the .fmu.
    #[arg(long)]
    osp: bool,
    /// Do not run cargo; package the libraries already built.
    #[arg(long)]
    skip_cargo: bool,
    /// Platforms to build and pack (linux64, win64, darwin64; repeat or comma-separate).
    /// Default: all three; one this machine cannot build is reported and left out.
    #[arg(long = "platform", value_delimiter = ',')]
    platforms: Vec<String>,
    /// Only check that modelDescription/modelDescription.xml is current.
    #[arg(long)]
    check: bool,
    /// Rewrite modelDescription/modelDescription.xml from the variable table (commit it).
    #[arg(long)]
    update_model_description: bool,
}

fn root() -> PathBuf {
    let r = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    r.canonicalize().unwrap_or(r)
}

fn run(args: Args) -> Result<(), String> {
    let root = root();
    let xml = model_description();
    let md_path = root.join("modelDescription/modelDescription.xml");
    if args.check {
        let committed =
            fs::read_to_string(&md_path).map_err(|e| format!("{}: {e}", md_path.display()))?;
        if committed != xml {
            return Err(format!(
                "{} is stale: run `cargo run -p fmu-build`",
                md_path.display()
            ));
        }
        println!("{} is current", md_path.display());
        return Ok(());
    }
    if args.update_model_description {
        fs::write(&md_path, &xml).map_err(|e| format!("{}: {e}", md_path.display()))?;
        println!("wrote {}", md_path.display());
    }

    let platforms: Vec<Platform> = if args.platforms.is_empty() {
        PLATFORMS.to_vec()
    } else {
        args.platforms
            .iter()
            .map(|f| platform::by_folder(f).ok_or_else(|| format!("unknown platform `{f}`")))
            .collect::<Result<_, _>>()?
    };
    let request = platform::Request {
        root: root.clone(),
        target_dir: std::env::var("CARGO_TARGET_DIR")
            .map(PathBuf::from)
            .unwrap_or_else(|_| root.join("target")),
        package: "uuv-tmv".into(),
        lib_name: "uuv_tmv".into(),
        model_identifier: MODEL_IDENTIFIER.into(),
        skip_cargo: args.skip_cargo,
    };
    let mut binaries = Vec::new();
    for p in &platforms {
        match platform::build(p, &request) {
            Ok(lib) => {
                let data = fs::read(&lib).map_err(|e| format!("{}: {e}", lib.display()))?;
                binaries.push((p.fmu_path(MODEL_IDENTIFIER), data));
            }
            Err(e @ platform::BuildError::Unavailable { .. }) => eprintln!("fmu-build: {e}"),
            Err(e) => return Err(e.to_string()),
        }
    }
    if binaries.is_empty() {
        return Err("no platform could be built".into());
    }

    let params_path = if args.params.is_absolute() {
        args.params.clone()
    } else {
        root.join(&args.params)
    };
    let params_text =
        fs::read_to_string(&params_path).map_err(|e| format!("{}: {e}", params_path.display()))?;
    Params::from_json(&params_text).map_err(|e| format!("{}: {e}", params_path.display()))?;

    let mut files: Vec<(String, Vec<u8>)> = vec![
        ("modelDescription.xml".into(), xml.into_bytes()),
        (
            format!("resources/{PARAMETER_FILE}"),
            params_text.clone().into_bytes(),
        ),
        (
            "documentation/index.html".into(),
            documentation().into_bytes(),
        ),
    ];
    files.extend(binaries);
    if let Some(h) = &args.hydro {
        let text = fs::read_to_string(h).map_err(|e| format!("{}: {e}", h.display()))?;
        let db = HydroDatabase::from_json(&text).map_err(|e| format!("{}: {e}", h.display()))?;
        // Refuse a database the FMU would refuse at instantiation.
        let mut p = Params::from_json(&params_text).map_err(|e| e.to_string())?;
        apply_database(&mut p, &db).map_err(|e| format!("{}: {e}", h.display()))?;
        files.push((format!("resources/{}", hydro_db::FILE), text.into_bytes()));
    }
    let out = if args.out.is_absolute() {
        args.out.clone()
    } else {
        root.join(&args.out)
    };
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
        for (name, data) in &files {
            zip.start_file(name.as_str(), opts)
                .map_err(|e| e.to_string())?;
            zip.write_all(data).map_err(|e| e.to_string())?;
        }
        zip.finish().map_err(|e| e.to_string())?;
    }
    fs::rename(&tmp, &out).map_err(|e| e.to_string())?;
    println!("wrote {}", out.display());
    if args.osp {
        let side = out.with_file_name(format!("{MODEL_IDENTIFIER}_OspModelDescription.xml"));
        fs::write(&side, osp_sidecar()).map_err(|e| format!("{}: {e}", side.display()))?;
        println!("wrote {}", side.display());
    }
    Ok(())
}

fn documentation() -> String {
    format!(
        "<!DOCTYPE html><html><head><meta charset=\"utf-8\"><title>{MODEL_IDENTIFIER}</title></head><body>\n\
         <h1>{MODEL_IDENTIFIER}</h1>\n\
         <p>Coupled planar dynamics of a UUV ejecting a trans-medium vehicle through a launch tube \
         (Chen et al., Drones 2024, 8, 533). Phases: 0 stowed, 1 in tube (the latch releases the first time \
         <code>f_sep</code> &gt; 0), 2 separated. Frames: A inertial (y up), B UUV body, C tube.</p>\n\
         <p>Inputs: f_sep [N], M_elev [N m], T_thrust [N], current_x, current_y [m/s]. Read T_trim and \
         M_elev_trim after initialization for the stowed cruise trim.</p>\n\
         <p>Default parameters: resources/parameters.json. Source and documentation: the project's README.</p>\n\
         </body></html>\n"
    )
}

/// OSP-IS sidecar: units and variable groups for OSP masters.
fn osp_sidecar() -> String {
    let group = |name: &str, kind: &str, vars: &[&str]| {
        let mut s = format!("    <{kind} name=\"{name}\">\n");
        for v in vars {
            s.push_str(&format!("      <Variable ref=\"{v}\"/>\n"));
        }
        s.push_str(&format!("    </{kind}>\n"));
        s
    };
    let mut x = String::from(
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<OspModelDescription xmlns=\"https://open-simulation-platform.com/OspModelDescription/1.0.0\" version=\"1.0\">\n  <UnitDefinitions>\n    <Unit name=\"N\"><BaseUnit kg=\"1\" m=\"1\" s=\"-2\"/></Unit>\n    <Unit name=\"N.m\"><BaseUnit kg=\"1\" m=\"2\" s=\"-2\"/></Unit>\n    <Unit name=\"m/s\"><BaseUnit m=\"1\" s=\"-1\"/></Unit>\n  </UnitDefinitions>\n  <VariableGroups>\n",
    );
    x.push_str(&group("separation_force", "Force", &["f_sep"]));
    x.push_str(&group("thrust", "Force", &["T_thrust"]));
    x.push_str(&group("elevator_moment", "Torque", &["M_elev"]));
    x.push_str(&group(
        "current",
        "LinearVelocity",
        &["current_x", "current_y"],
    ));
    x.push_str(&group("uuv_velocity", "LinearVelocity", &["vx_u", "vy_u"]));
    x.push_str(&group("uuv_hydraulic_force", "Force", &["Fu_xB", "Fu_yB"]));
    x.push_str(&group("tmv_hydraulic_force", "Force", &["Ft_xC", "Ft_yC"]));
    x.push_str("  </VariableGroups>\n</OspModelDescription>\n");
    x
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
