//! The platforms an FMU carries and how to cross-build a cdylib for each on a Debian host.
//!
//! * [`PLATFORMS`]: FMI 2.0 folder (`binaries/<folder>/`), Rust target triple(s), the
//!   library file names cargo writes and the FMU's name for them;
//! * [`build`]: `cargo build -p NAME --lib --release` for a platform with the right
//!   environment, returning the produced library, or [`BuildError::Unavailable`] saying
//!   why this machine cannot build it;
//! * [`merge_universal`]: thin Mach-O slices into one universal (fat) library, since FMI
//!   2.0 has a single `darwin64` folder for x86_64 and arm64.
//!
//! Recipes (`docs/platforms.md` has the details):
//!
//! | folder | target(s) | tool | environment set here |
//! |---|---|---|---|
//! | linux64 | x86_64-unknown-linux-gnu (host) | cargo | none |
//! | win64 | x86_64-pc-windows-gnu | cargo, Debian's mingw-w64 | `CARGO_TARGET_X86_64_PC_WINDOWS_GNU_LINKER=x86_64-w64-mingw32-gcc`, rustflags `-C target-feature=+crt-static` (static libgcc/pthread: system DLLs only), `BINDGEN_EXTRA_CLANG_ARGS_x86_64_pc_windows_gnu=-I<clang resource dir>/include` |
//! | darwin64 | x86_64-apple-darwin + aarch64-apple-darwin | cargo-zigbuild (zig from PyPI) | rustflags `-C link-arg=-Wl,-install_name,@rpath/<id>.dylib`, `MACOSX_DEPLOYMENT_TARGET` 10.12 / 11.0, the same bindgen include, and cargo-zigbuild run from the target directory (see [`build`]) |
//!
//! Rust flags are passed as `CARGO_ENCODED_RUSTFLAGS` (any `RUSTFLAGS` of the caller
//! first), which with `--target` reaches the target's crates only, not build scripts.

use std::ffi::OsString;
use std::fmt;
use std::path::{Path, PathBuf};
use std::process::Command;

/// How a platform's library is built.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Toolchain {
    /// Plain cargo for the host (no `--target`: the library lands in `target/release`).
    Host,
    /// Cargo with `--target` and Debian's mingw-w64 gcc as the linker.
    Mingw,
    /// `cargo zigbuild` (zig as the cross linker and C compiler) per target, then
    /// [`merge_universal`].
    Zig,
}

/// One FMI 2.0 platform.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Platform {
    /// The folder under `binaries/`: `linux64`, `win64`, `darwin64`.
    pub folder: &'static str,
    /// Rust target triples; more than one: slices of one universal library.
    pub targets: &'static [&'static str],
    /// Prefix and suffix of the library cargo writes (`lib` + name + `.so`).
    pub cargo_prefix: &'static str,
    pub suffix: &'static str,
    pub toolchain: Toolchain,
}

impl Platform {
    /// The file name the FMU carries: `<modelIdentifier><suffix>` (FMI 2.0 §2.3).
    pub fn fmu_file_name(&self, model_identifier: &str) -> String {
        format!("{model_identifier}{}", self.suffix)
    }

    /// The path inside the .fmu: `binaries/<folder>/<modelIdentifier><suffix>`.
    pub fn fmu_path(&self, model_identifier: &str) -> String {
        format!(
            "binaries/{}/{}",
            self.folder,
            self.fmu_file_name(model_identifier)
        )
    }

    fn cargo_file_name(&self, lib_name: &str) -> String {
        format!("{}{lib_name}{}", self.cargo_prefix, self.suffix)
    }
}

pub const LINUX64: Platform = Platform {
    folder: "linux64",
    targets: &["x86_64-unknown-linux-gnu"],
    cargo_prefix: "lib",
    suffix: ".so",
    toolchain: Toolchain::Host,
};
pub const WIN64: Platform = Platform {
    folder: "win64",
    targets: &["x86_64-pc-windows-gnu"],
    cargo_prefix: "",
    suffix: ".dll",
    toolchain: Toolchain::Mingw,
};
pub const DARWIN64: Platform = Platform {
    folder: "darwin64",
    targets: &["x86_64-apple-darwin", "aarch64-apple-darwin"],
    cargo_prefix: "lib",
    suffix: ".dylib",
    toolchain: Toolchain::Zig,
};

/// Every platform this builder knows, in packing order.
pub const PLATFORMS: [Platform; 3] = [LINUX64, WIN64, DARWIN64];

/// The platform for an FMI folder name (`linux64`, `win64`, `darwin64`).
pub fn by_folder(folder: &str) -> Option<Platform> {
    PLATFORMS.iter().copied().find(|p| p.folder == folder)
}

/// What to build.
#[derive(Debug, Clone)]
pub struct Request {
    /// The workspace root (where `Cargo.toml` is).
    pub root: PathBuf,
    /// Cargo's target directory (`CARGO_TARGET_DIR` or `<root>/target`).
    pub target_dir: PathBuf,
    /// The cargo package (`-p`).
    pub package: String,
    /// Show cargo's output as it builds (else it is shown only when the build fails).
    pub verbose: bool,
    /// The package's library name (`[lib] name`, e.g. `uuv_tmv`).
    pub lib_name: String,
    /// The FMU's model identifier (the Mach-O install name `@rpath/<id>.dylib`).
    pub model_identifier: String,
    /// Do not run cargo: take the libraries already built (and merge the slices).
    pub skip_cargo: bool,
}

#[derive(Debug, Clone, PartialEq, Eq)]
pub enum BuildError {
    /// This machine lacks something the platform needs; the others can still be built.
    Unavailable { folder: &'static str, why: String },
    /// The build ran and failed.
    Failed { folder: &'static str, why: String },
}

impl fmt::Display for BuildError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            BuildError::Unavailable { folder, why } => {
                write!(f, "platform unavailable: {folder}: {why}")
            }
            BuildError::Failed { folder, why } => write!(f, "{folder}: {why}"),
        }
    }
}

impl std::error::Error for BuildError {}

/// Build the request's package for `platform` and return the library to pack (for
/// darwin64 the merged universal library, written under `<target>/fmu-build/darwin64/`).
pub fn build(platform: &Platform, req: &Request) -> Result<PathBuf, BuildError> {
    let unavailable = |why: String| BuildError::Unavailable {
        folder: platform.folder,
        why,
    };
    let failed = |why: String| BuildError::Failed {
        folder: platform.folder,
        why,
    };
    let mut slices = Vec::new();
    for &target in platform.targets {
        let env = if req.skip_cargo {
            None
        } else {
            Some(environment(platform, target, req).map_err(unavailable)?)
        };
        let lib = library_path(platform, target, req);
        if let Some(env) = env {
            let mut cmd = env.command(req);
            if req.verbose {
                let status = cmd.status().map_err(|e| {
                    unavailable(format!("cannot run {}: {e}", env.program.display()))
                })?;
                if !status.success() {
                    return Err(failed(format!(
                        "cargo build for {target} failed ({status})"
                    )));
                }
            } else {
                // Quiet unless it fails: the build's progress and warnings are kept and
                // shown with the failure only.
                let out = cmd.output().map_err(|e| {
                    unavailable(format!("cannot run {}: {e}", env.program.display()))
                })?;
                if !out.status.success() {
                    return Err(failed(format!(
                        "cargo build for {target} failed ({}):\n{}",
                        out.status,
                        String::from_utf8_lossy(&out.stderr).trim_end()
                    )));
                }
            }
        }
        if !lib.is_file() {
            return Err(failed(format!(
                "{} is missing{}",
                lib.display(),
                if req.skip_cargo {
                    " (--skip-cargo: build it first)"
                } else {
                    ""
                }
            )));
        }
        slices.push(lib);
    }
    if slices.len() == 1 {
        return Ok(slices.remove(0));
    }
    let data = slices
        .iter()
        .map(|p| std::fs::read(p).map_err(|e| failed(format!("{}: {e}", p.display()))))
        .collect::<Result<Vec<_>, _>>()?;
    let fat = merge_universal(&data.iter().map(Vec::as_slice).collect::<Vec<_>>())
        .map_err(|e| failed(format!("universal merge: {e}")))?;
    let out = req
        .target_dir
        .join("fmu-build")
        .join(platform.folder)
        .join(platform.cargo_file_name(&req.lib_name));
    if let Some(dir) = out.parent() {
        std::fs::create_dir_all(dir).map_err(|e| failed(format!("{}: {e}", dir.display())))?;
    }
    std::fs::write(&out, fat).map_err(|e| failed(format!("{}: {e}", out.display())))?;
    Ok(out)
}

/// Where cargo writes the library for one target.
pub fn library_path(platform: &Platform, target: &str, req: &Request) -> PathBuf {
    let dir = match platform.toolchain {
        Toolchain::Host => req.target_dir.join("release"),
        Toolchain::Mingw | Toolchain::Zig => req.target_dir.join(target).join("release"),
    };
    dir.join(platform.cargo_file_name(&req.lib_name))
}

/// A cargo invocation: program, leading arguments, working directory, environment.
struct Invocation {
    program: PathBuf,
    args: Vec<String>,
    cwd: PathBuf,
    env: Vec<(String, OsString)>,
}

impl Invocation {
    fn command(&self, req: &Request) -> Command {
        let mut c = Command::new(&self.program);
        c.current_dir(&self.cwd).args(&self.args);
        c.arg("--manifest-path")
            .arg(req.root.join("Cargo.toml"))
            .args(["-p", &req.package, "--lib", "--release"]);
        for (k, v) in &self.env {
            c.env(k, v);
        }
        c
    }
}

fn cargo() -> PathBuf {
    std::env::var_os("CARGO")
        .map(PathBuf::from)
        .unwrap_or_else(|| "cargo".into())
}

/// Check what the platform needs and put its cargo invocation together.
fn environment(platform: &Platform, target: &str, req: &Request) -> Result<Invocation, String> {
    let host = host_triple()?;
    let mut inv = Invocation {
        program: cargo(),
        args: vec!["build".into()],
        cwd: req.root.clone(),
        env: Vec::new(),
    };
    if platform.toolchain == Toolchain::Host {
        if host != target {
            return Err(format!(
                "{target} is built natively, and this host is {host} (build it on an x86_64 Linux machine)"
            ));
        }
        return Ok(inv);
    }
    target_installed(target)?;
    inv.args.extend(["--target".into(), target.into()]);
    let include = clang_include_dir();
    let mut rustflags: Vec<String> = Vec::new();
    match platform.toolchain {
        Toolchain::Host => unreachable!(),
        Toolchain::Mingw => {
            let linker = "x86_64-w64-mingw32-gcc";
            run_ok(Command::new(linker).arg("--version")).map_err(|e| {
                format!("the linker {linker} does not run ({e}): apt-get install gcc-mingw-w64-x86-64 (scripts/setup.sh)")
            })?;
            let include = include.ok_or_else(|| {
                "no clang resource include directory for bindgen (fmi-sys): apt-get install libclang-common-14-dev (scripts/setup.sh)".to_string()
            })?;
            inv.env.push((
                format!("CARGO_TARGET_{}_LINKER", env_key(target)),
                linker.into(),
            ));
            // Static libgcc_eh and winpthread: the DLL then imports system DLLs only.
            rustflags.extend(["-C".into(), "target-feature=+crt-static".into()]);
            inv.env.push(bindgen_include(target, &include));
        }
        Toolchain::Zig => {
            let venv_bin = req.root.join(".venv-cross").join("bin");
            let path = prepend_path(&venv_bin);
            let zigbuild = find_in(&path, "cargo-zigbuild").ok_or_else(|| {
                "cargo-zigbuild not found on PATH or in .venv-cross/bin: pip install cargo-zigbuild ziglang (scripts/setup.sh)".to_string()
            })?;
            // cargo-zigbuild finds zig as `zig` or `python3 -m ziglang` on this PATH.
            let zig_ok = find_in(&path, "zig").is_some()
                || run_ok(
                    Command::new(find_in(&path, "python3").unwrap_or_else(|| "python3".into()))
                        .args(["-m", "ziglang", "version"]),
                )
                .is_ok();
            if !zig_ok {
                return Err(
                    "zig not found (neither `zig` nor `python3 -m ziglang`): pip install ziglang (scripts/setup.sh)"
                        .into(),
                );
            }
            inv.program = zigbuild;
            inv.args = vec!["zigbuild".into(), "--target".into(), target.into()];
            inv.env.push(("PATH".into(), path));
            // zig ≥ 0.15 prints its lib_dir relative to the working directory when it lies
            // below it (the venv in the repository), and cargo-zigbuild hands that relative
            // path to bindgen, which runs in the fmi-sys crate's directory: stddef.h is then
            // not found. From the target directory zig's paths are absolute.
            std::fs::create_dir_all(&req.target_dir)
                .map_err(|e| format!("{}: {e}", req.target_dir.display()))?;
            inv.cwd = req.target_dir.clone();
            if let Some(include) = include {
                inv.env.push(bindgen_include(target, &include));
            }
            // Rust's own minimum macOS for the target (zig would otherwise stamp 13.0).
            let min = if target.starts_with("aarch64") {
                "11.0"
            } else {
                "10.12"
            };
            inv.env
                .push(("MACOSX_DEPLOYMENT_TARGET".into(), min.into()));
            // No build-machine path as the install name.
            rustflags.extend([
                "-C".into(),
                format!(
                    "link-arg=-Wl,-install_name,@rpath/{}",
                    platform.fmu_file_name(&req.model_identifier)
                ),
            ]);
        }
    }
    inv.env.push((
        "CARGO_ENCODED_RUSTFLAGS".into(),
        encoded_rustflags(&rustflags),
    ));
    Ok(inv)
}

/// `x86_64-pc-windows-gnu` → `X86_64_PC_WINDOWS_GNU` (cargo's `CARGO_TARGET_<T>_*` keys).
fn env_key(target: &str) -> String {
    target.to_ascii_uppercase().replace(['-', '.'], "_")
}

/// `BINDGEN_EXTRA_CLANG_ARGS_<target>` with clang's own builtin headers first: without
/// them bindgen (fmi-sys) finds mingw's `malloc.h` but not `mm_malloc.h`. A value the
/// caller set (either spelling bindgen reads) is kept after ours.
fn bindgen_include(target: &str, include: &Path) -> (String, OsString) {
    let hyphen = format!("BINDGEN_EXTRA_CLANG_ARGS_{target}");
    let underscore = format!("BINDGEN_EXTRA_CLANG_ARGS_{}", target.replace('-', "_"));
    let ours = format!("-I{}", include.display());
    for key in [hyphen, underscore.clone()] {
        if let Ok(v) = std::env::var(&key) {
            return (key, format!("{ours} {v}").into());
        }
    }
    (underscore, ours.into())
}

/// The caller's rust flags (`CARGO_ENCODED_RUSTFLAGS` or `RUSTFLAGS`), then ours.
fn encoded_rustflags(ours: &[String]) -> OsString {
    let mut flags: Vec<String> = match std::env::var("CARGO_ENCODED_RUSTFLAGS") {
        Ok(v) if !v.is_empty() => v.split('\x1f').map(String::from).collect(),
        _ => std::env::var("RUSTFLAGS")
            .map(|v| v.split_whitespace().map(String::from).collect())
            .unwrap_or_default(),
    };
    flags.extend(ours.iter().cloned());
    flags.join("\x1f").into()
}

/// Clang's builtin include directory (`stddef.h`, `mm_malloc.h`, …) for bindgen:
/// `$FMU_BUILD_CLANG_INCLUDE`, else `clang -print-resource-dir`, else the newest
/// `/usr/lib/llvm-*/lib/clang/*/include` (Debian's libclang-common-*-dev).
pub fn clang_include_dir() -> Option<PathBuf> {
    if let Some(d) = std::env::var_os("FMU_BUILD_CLANG_INCLUDE") {
        return Some(PathBuf::from(d));
    }
    if let Ok(out) = Command::new("clang").arg("-print-resource-dir").output() {
        let dir = PathBuf::from(String::from_utf8_lossy(&out.stdout).trim()).join("include");
        if out.status.success() && dir.join("stddef.h").is_file() {
            return Some(dir);
        }
    }
    let mut found: Vec<(Vec<u64>, PathBuf)> = Vec::new();
    for llvm in std::fs::read_dir("/usr/lib").ok()?.flatten() {
        let name = llvm.file_name().to_string_lossy().into_owned();
        let Some(major) = name.strip_prefix("llvm-") else {
            continue;
        };
        let Ok(versions) = std::fs::read_dir(llvm.path().join("lib/clang")) else {
            continue;
        };
        for v in versions.flatten() {
            let inc = v.path().join("include");
            if inc.join("stddef.h").is_file() {
                let key = std::iter::once(major)
                    .chain(v.file_name().to_string_lossy().split('.'))
                    .map(|n| n.parse().unwrap_or(0))
                    .collect::<Vec<u64>>();
                found.push((key, inc));
            }
        }
    }
    found.sort();
    found.pop().map(|(_, p)| p)
}

fn host_triple() -> Result<String, String> {
    let rustc = std::env::var_os("RUSTC").unwrap_or_else(|| "rustc".into());
    let out = Command::new(rustc)
        .arg("-vV")
        .output()
        .map_err(|e| format!("cannot run rustc: {e}"))?;
    String::from_utf8_lossy(&out.stdout)
        .lines()
        .find_map(|l| l.strip_prefix("host: ").map(str::to_owned))
        .ok_or_else(|| "rustc -vV names no host".into())
}

/// The standard library for `target` is installed (`rustup target add`).
fn target_installed(target: &str) -> Result<(), String> {
    let rustc = std::env::var_os("RUSTC").unwrap_or_else(|| "rustc".into());
    let out = Command::new(rustc)
        .args(["--print", "target-libdir", "--target", target])
        .output()
        .map_err(|e| format!("cannot run rustc: {e}"))?;
    let dir = PathBuf::from(String::from_utf8_lossy(&out.stdout).trim());
    let has_std = std::fs::read_dir(&dir)
        .map(|rd| {
            rd.flatten().any(|e| {
                let n = e.file_name().to_string_lossy().into_owned();
                n.starts_with("libstd-") && n.ends_with(".rlib")
            })
        })
        .unwrap_or(false);
    if out.status.success() && has_std {
        Ok(())
    } else {
        Err(format!(
            "Rust's standard library for {target} is not installed: rustup target add {target} (scripts/setup.sh)"
        ))
    }
}

fn run_ok(cmd: &mut Command) -> Result<(), String> {
    match cmd.output() {
        Ok(o) if o.status.success() => Ok(()),
        Ok(o) => Err(format!("exit {}", o.status)),
        Err(e) => Err(e.to_string()),
    }
}

fn prepend_path(dir: &Path) -> OsString {
    let mut dirs = vec![dir.to_path_buf()];
    if let Some(p) = std::env::var_os("PATH") {
        dirs.extend(std::env::split_paths(&p));
    }
    std::env::join_paths(dirs).unwrap_or_default()
}

fn find_in(path: &OsString, exe: &str) -> Option<PathBuf> {
    std::env::split_paths(path)
        .map(|d| d.join(exe))
        .find(|p| p.is_file())
}

const MH_MAGIC_64: u32 = 0xfeed_facf;
const FAT_MAGIC: u32 = 0xcafe_babe;
const CPU_TYPE_X86_64: u32 = 0x0100_0007;
const CPU_TYPE_ARM64: u32 = 0x0100_000c;

/// Merge thin 64-bit little-endian Mach-O images (one per CPU type) into a universal
/// binary: a big-endian `fat_header`, one `fat_arch` per slice, each slice at an offset
/// aligned as lipo aligns it (2^14 for arm64, 2^12 for x86_64).
pub fn merge_universal(slices: &[&[u8]]) -> Result<Vec<u8>, String> {
    if slices.len() < 2 {
        return Err("a universal binary needs at least two slices".into());
    }
    let mut archs = Vec::new();
    for (i, s) in slices.iter().enumerate() {
        let word = |at: usize| {
            s.get(at..at + 4)
                .map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
                .ok_or_else(|| format!("slice {i} is too short for a Mach-O header"))
        };
        if word(0)? != MH_MAGIC_64 {
            return Err(format!(
                "slice {i} is not a thin 64-bit little-endian Mach-O image"
            ));
        }
        let (cputype, cpusubtype) = (word(4)?, word(8)?);
        let align = match cputype {
            CPU_TYPE_ARM64 => 14,
            CPU_TYPE_X86_64 => 12,
            other => return Err(format!("slice {i} has an unsupported CPU type {other:#x}")),
        };
        if archs.iter().any(|&(c, _, _)| c == cputype) {
            return Err(format!("slice {i} repeats CPU type {cputype:#x}"));
        }
        archs.push((cputype, cpusubtype, align));
    }
    let mut out = Vec::new();
    out.extend(FAT_MAGIC.to_be_bytes());
    out.extend((slices.len() as u32).to_be_bytes());
    let mut offset = 8 + 20 * slices.len();
    let mut placed = Vec::new();
    for (s, &(cputype, cpusubtype, align)) in slices.iter().zip(&archs) {
        let a = 1usize << align;
        offset = offset.div_ceil(a) * a;
        let fields = [cputype, cpusubtype, offset as u32, s.len() as u32, align];
        if u32::try_from(offset + s.len()).is_err() {
            return Err("slices too large for a 32-bit fat header".into());
        }
        for f in fields {
            out.extend(f.to_be_bytes());
        }
        placed.push(offset);
        offset += s.len();
    }
    for (s, at) in slices.iter().zip(placed) {
        out.resize(at, 0);
        out.extend_from_slice(s);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn thin(cputype: u32, sub: u32, len: usize) -> Vec<u8> {
        let mut v = Vec::new();
        v.extend(MH_MAGIC_64.to_le_bytes());
        v.extend(cputype.to_le_bytes());
        v.extend(sub.to_le_bytes());
        v.resize(len, 0xab);
        v
    }

    fn be(b: &[u8], at: usize) -> u32 {
        u32::from_be_bytes([b[at], b[at + 1], b[at + 2], b[at + 3]])
    }

    #[test]
    fn fat_layout() {
        let x = thin(CPU_TYPE_X86_64, 3, 5000);
        let a = thin(CPU_TYPE_ARM64, 0, 70000);
        let fat = merge_universal(&[&x, &a]).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(be(&fat, 0), FAT_MAGIC);
        assert_eq!(be(&fat, 4), 2);
        // x86_64 at 4096 (2^12), arm64 at the next 16384 multiple after 4096 + 5000.
        assert_eq!(
            [
                be(&fat, 8),
                be(&fat, 12),
                be(&fat, 16),
                be(&fat, 20),
                be(&fat, 24)
            ],
            [CPU_TYPE_X86_64, 3, 4096, 5000, 12]
        );
        assert_eq!(
            [
                be(&fat, 28),
                be(&fat, 32),
                be(&fat, 36),
                be(&fat, 40),
                be(&fat, 44)
            ],
            [CPU_TYPE_ARM64, 0, 16384, 70000, 14]
        );
        assert_eq!(&fat[4096..9096], &x[..]);
        assert_eq!(&fat[16384..], &a[..]);
        assert!(fat[48..4096].iter().all(|&b| b == 0));
    }

    #[test]
    fn merge_refuses() {
        let x = thin(CPU_TYPE_X86_64, 3, 64);
        let a = thin(CPU_TYPE_ARM64, 0, 64);
        assert!(merge_universal(&[&x]).is_err());
        assert!(merge_universal(&[&x, &x]).is_err());
        assert!(merge_universal(&[&x, &a[..8]]).is_err());
        assert!(merge_universal(&[&x, b"\x7fELF\x02\x01\x01\0\0\0\0\0"]).is_err());
        assert!(merge_universal(&[&x, &thin(0x0000_0007, 3, 64)]).is_err());
        let fat = merge_universal(&[&x, &a]).unwrap_or_else(|e| panic!("{e}"));
        assert!(merge_universal(&[&fat, &a]).is_err());
    }

    #[test]
    fn names_and_lookup() {
        assert_eq!(WIN64.fmu_path("M"), "binaries/win64/M.dll");
        assert_eq!(DARWIN64.fmu_path("M"), "binaries/darwin64/M.dylib");
        assert_eq!(LINUX64.fmu_path("M"), "binaries/linux64/M.so");
        assert_eq!(WIN64.cargo_file_name("uuv_tmv"), "uuv_tmv.dll");
        assert_eq!(DARWIN64.cargo_file_name("uuv_tmv"), "libuuv_tmv.dylib");
        assert_eq!(by_folder("win64"), Some(WIN64));
        assert_eq!(by_folder("win32"), None);
        assert_eq!(env_key("x86_64-pc-windows-gnu"), "X86_64_PC_WINDOWS_GNU");
    }
}
