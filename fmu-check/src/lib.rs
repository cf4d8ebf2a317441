//! Read an FMU's shared libraries from their own headers and symbol tables (ELF dynamic
//! symbols, the PE export table, each slice of a universal Mach-O) and check them
//! against FMI 2.0 or FMI 3.0 co-simulation and the platform's rules:
//!
//! * all 34 `fmi2*` functions of the standard's `fmi2Functions.h` are exported (FMI 2.0
//!   folders), or all 64 common and co-simulation `fmi3*` functions of `fmi3Functions.h`
//!   (FMI 3.0 platform tuples);
//! * the CPU and format fit the FMI folder (`linux64`: ELF x86_64; `win64`: PE32+
//!   x86_64; `darwin64`: a universal Mach-O with exactly an x86_64 and an arm64 slice;
//!   FMI 3.0's `x86_64-linux`, `x86_64-windows`: as linux64 and win64; `x86_64-darwin`,
//!   `aarch64-darwin`: a thin Mach-O of that CPU, as FMI 3.0 has no universal folder);
//! * the library needs only what every such system has: glibc's libraries on Linux,
//!   Windows system DLLs (no `libgcc_s_seh-1.dll`, `libwinpthread-1.dll`, …), and on
//!   macOS `/usr/lib/libSystem.B.dylib` alone, every undefined symbol bound to it;
//! * the arm64 slice carries a code signature (an ad-hoc one will do; macOS on arm64
//!   loads no unsigned code).

use std::collections::BTreeSet;

use object::read::elf::{Dyn as _, SectionHeader as _};
use object::read::macho::{FatArch as _, MachHeader, MachOFile};
use object::{elf, macho, Architecture, Object, ObjectSymbol};

/// The 34 functions an FMI 2.0 co-simulation FMU exports (fmi2Functions.h: the common
/// functions and those for co-simulation).
pub const FMI2_CS_FUNCTIONS: [&str; 34] = [
    "fmi2GetTypesPlatform",
    "fmi2GetVersion",
    "fmi2SetDebugLogging",
    "fmi2Instantiate",
    "fmi2FreeInstance",
    "fmi2SetupExperiment",
    "fmi2EnterInitializationMode",
    "fmi2ExitInitializationMode",
    "fmi2Terminate",
    "fmi2Reset",
    "fmi2GetReal",
    "fmi2GetInteger",
    "fmi2GetBoolean",
    "fmi2GetString",
    "fmi2SetReal",
    "fmi2SetInteger",
    "fmi2SetBoolean",
    "fmi2SetString",
    "fmi2GetFMUstate",
    "fmi2SetFMUstate",
    "fmi2FreeFMUstate",
    "fmi2SerializedFMUstateSize",
    "fmi2SerializeFMUstate",
    "fmi2DeSerializeFMUstate",
    "fmi2GetDirectionalDerivative",
    "fmi2SetRealInputDerivatives",
    "fmi2GetRealOutputDerivatives",
    "fmi2DoStep",
    "fmi2CancelStep",
    "fmi2GetStatus",
    "fmi2GetRealStatus",
    "fmi2GetIntegerStatus",
    "fmi2GetBooleanStatus",
    "fmi2GetStringStatus",
];

/// The 64 functions an FMI 3.0 co-simulation FMU exports (fmi3Functions.h: the common
/// functions and those for co-simulation; not those of Model Exchange or Scheduled
/// Execution).
pub const FMI3_CS_FUNCTIONS: [&str; 64] = [
    "fmi3GetVersion",
    "fmi3SetDebugLogging",
    "fmi3InstantiateModelExchange",
    "fmi3InstantiateCoSimulation",
    "fmi3InstantiateScheduledExecution",
    "fmi3FreeInstance",
    "fmi3EnterInitializationMode",
    "fmi3ExitInitializationMode",
    "fmi3EnterEventMode",
    "fmi3Terminate",
    "fmi3Reset",
    "fmi3GetFloat32",
    "fmi3GetFloat64",
    "fmi3GetInt8",
    "fmi3GetUInt8",
    "fmi3GetInt16",
    "fmi3GetUInt16",
    "fmi3GetInt32",
    "fmi3GetUInt32",
    "fmi3GetInt64",
    "fmi3GetUInt64",
    "fmi3GetBoolean",
    "fmi3GetString",
    "fmi3GetBinary",
    "fmi3GetClock",
    "fmi3SetFloat32",
    "fmi3SetFloat64",
    "fmi3SetInt8",
    "fmi3SetUInt8",
    "fmi3SetInt16",
    "fmi3SetUInt16",
    "fmi3SetInt32",
    "fmi3SetUInt32",
    "fmi3SetInt64",
    "fmi3SetUInt64",
    "fmi3SetBoolean",
    "fmi3SetString",
    "fmi3SetBinary",
    "fmi3SetClock",
    "fmi3GetNumberOfVariableDependencies",
    "fmi3GetVariableDependencies",
    "fmi3GetFMUState",
    "fmi3SetFMUState",
    "fmi3FreeFMUState",
    "fmi3SerializedFMUStateSize",
    "fmi3SerializeFMUState",
    "fmi3DeserializeFMUState",
    "fmi3GetDirectionalDerivative",
    "fmi3GetAdjointDerivative",
    "fmi3EnterConfigurationMode",
    "fmi3ExitConfigurationMode",
    "fmi3GetIntervalDecimal",
    "fmi3GetIntervalFraction",
    "fmi3GetShiftDecimal",
    "fmi3GetShiftFraction",
    "fmi3SetIntervalDecimal",
    "fmi3SetIntervalFraction",
    "fmi3SetShiftDecimal",
    "fmi3SetShiftFraction",
    "fmi3EvaluateDiscreteStates",
    "fmi3UpdateDiscreteStates",
    "fmi3EnterStepMode",
    "fmi3GetOutputDerivatives",
    "fmi3DoStep",
];

/// What one (slice of a) library declares.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Slice {
    /// `x86_64`, `arm64`, …
    pub arch: String,
    /// Exported function names (Mach-O's leading `_` removed).
    pub exports: BTreeSet<String>,
    /// Libraries it loads: ELF `DT_NEEDED`, PE import DLLs, Mach-O `LC_LOAD_DYLIB` & co.
    pub libraries: BTreeSet<String>,
    /// Undefined symbols and the library each is bound to (Mach-O two-level namespace;
    /// empty for ELF and PE, whose imports are listed per library).
    pub undefined: Vec<(String, String)>,
    /// Mach-O: carries a code signature (`LC_CODE_SIGNATURE`); false for ELF and PE.
    pub signed: bool,
}

/// A library file: its format and its slices (one, except for universal Mach-O).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Library {
    /// `ELF`, `PE32+`, `Mach-O` or `universal Mach-O`.
    pub format: &'static str,
    /// The architectures it holds (one, except for universal Mach-O).
    pub slices: Vec<Slice>,
}

fn arch_name(a: Architecture) -> String {
    match a {
        Architecture::X86_64 => "x86_64".into(),
        Architecture::Aarch64 => "arm64".into(),
        Architecture::I386 => "i386".into(),
        other => format!("{other:?}"),
    }
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

/// Parse a library: ELF, PE, thin or universal Mach-O.
pub fn read_library(data: &[u8]) -> Result<Library, String> {
    let kind = object::FileKind::parse(data).map_err(|e| e.to_string())?;
    match kind {
        object::FileKind::MachOFat32 => {
            let fat =
                object::read::macho::MachOFatFile32::parse(data).map_err(|e| e.to_string())?;
            let mut slices = Vec::new();
            for arch in fat.arches() {
                let bytes = arch.data(data).map_err(|e| e.to_string())?;
                let mut lib = read_library(bytes)?;
                if lib.format != "Mach-O" {
                    return Err(format!("a fat slice is {}, not thin Mach-O", lib.format));
                }
                if arch_name(arch.architecture()) != lib.slices[0].arch {
                    return Err("a fat header's CPU type disagrees with its slice".into());
                }
                slices.append(&mut lib.slices);
            }
            Ok(Library {
                format: "universal Mach-O",
                slices,
            })
        }
        object::FileKind::MachO64 => {
            let file = MachOFile::<macho::MachHeader64<object::Endianness>>::parse(data)
                .map_err(|e| e.to_string())?;
            Ok(Library {
                format: "Mach-O",
                slices: vec![macho_slice(&file)?],
            })
        }
        object::FileKind::Elf64 => {
            let file = object::read::elf::ElfFile64::<object::Endianness>::parse(data)
                .map_err(|e| e.to_string())?;
            Ok(Library {
                format: "ELF",
                slices: vec![elf_slice(&file)?],
            })
        }
        object::FileKind::Pe64 => {
            let file = object::read::pe::PeFile64::parse(data).map_err(|e| e.to_string())?;
            let exports = file
                .exports()
                .map_err(|e| e.to_string())?
                .iter()
                .map(|e| text(e.name()))
                .collect();
            let libraries = file
                .imports()
                .map_err(|e| e.to_string())?
                .iter()
                .map(|i| text(i.library()))
                .collect();
            Ok(Library {
                format: "PE32+",
                slices: vec![Slice {
                    arch: arch_name(file.architecture()),
                    exports,
                    libraries,
                    undefined: Vec::new(),
                    signed: false,
                }],
            })
        }
        other => Err(format!("not a 64-bit shared library ({other:?})")),
    }
}

fn macho_slice<Mach: MachHeader<Endian = object::Endianness>>(
    file: &MachOFile<'_, Mach>,
) -> Result<Slice, String> {
    let endian = file.endian();
    let mut libraries = BTreeSet::new();
    let mut signed = false;
    let mut commands = file.macho_load_commands().map_err(|e| e.to_string())?;
    while let Some(cmd) = commands.next().map_err(|e| e.to_string())? {
        signed |= cmd.cmd() == macho::LC_CODE_SIGNATURE;
        if let Some(d) = cmd.dylib().map_err(|e| e.to_string())? {
            libraries.insert(text(
                cmd.string(endian, d.dylib.name)
                    .map_err(|e| e.to_string())?,
            ));
        }
    }
    let strip = |n: &[u8]| text(n.strip_prefix(b"_").unwrap_or(n));
    let exports = file
        .exports()
        .map_err(|e| e.to_string())?
        .iter()
        .map(|e| strip(e.name()))
        .collect();
    // imports(): the undefined symbols with the library their two-level ordinal names
    // (an error for flat-namespace / dynamic-lookup ordinals).
    let undefined = file
        .imports()
        .map_err(|e| format!("undefined symbols: {e}"))?
        .iter()
        .map(|i| (strip(i.name()), text(i.library())))
        .collect();
    Ok(Slice {
        arch: arch_name(file.architecture()),
        exports,
        libraries,
        undefined,
        signed,
    })
}

fn elf_slice(file: &object::read::elf::ElfFile64<'_, object::Endianness>) -> Result<Slice, String> {
    let endian = file.endian();
    let data = file.data();
    let sections = file.elf_section_table();
    let mut libraries = BTreeSet::new();
    if let Some((dynamic, link)) = sections.dynamic(endian, data).map_err(|e| e.to_string())? {
        let strings = sections
            .section(link)
            .and_then(|s| s.strings(endian, data))
            .map_err(|e| e.to_string())?
            .ok_or("the dynamic section has no string table")?;
        for d in dynamic {
            if d.tag32(endian) == Some(elf::DT_NEEDED) {
                let name = d.string(endian, strings).map_err(|e| e.to_string())?;
                libraries.insert(text(name));
            }
        }
    }
    let exports = file
        .dynamic_symbols()
        .filter(|s| s.is_definition() && s.is_global())
        .filter_map(|s| s.name().ok().map(str::to_owned))
        .collect();
    Ok(Slice {
        arch: arch_name(file.architecture()),
        exports,
        libraries,
        undefined: Vec::new(),
        signed: false,
    })
}

/// Libraries a Linux FMU may need: glibc's own.
const LINUX_LIBS: [&str; 7] = [
    "libc.so.6",
    "libm.so.6",
    "libdl.so.2",
    "libpthread.so.0",
    "librt.so.1",
    "libgcc_s.so.1",
    "ld-linux-x86-64.so.2",
];

/// DLLs every 64-bit Windows (8.1 and later) has in System32. `api-ms-win-*` API sets
/// are allowed too.
const WINDOWS_DLLS: [&str; 12] = [
    "kernel32.dll",
    "ntdll.dll",
    "msvcrt.dll",
    "advapi32.dll",
    "bcrypt.dll",
    "bcryptprimitives.dll",
    "userenv.dll",
    "ws2_32.dll",
    "user32.dll",
    "shell32.dll",
    "ole32.dll",
    "secur32.dll",
];

const LIBSYSTEM: &str = "/usr/lib/libSystem.B.dylib";

/// Problems of `lib` as the library of FMI folder `folder`; empty when it is fine.
pub fn problems(folder: &str, lib: &Library) -> Vec<String> {
    let mut p = Vec::new();
    let (format, archs): (&str, &[&str]) = match folder {
        "linux64" => ("ELF", &["x86_64"]),
        "win64" => ("PE32+", &["x86_64"]),
        "darwin64" => ("universal Mach-O", &["x86_64", "arm64"]),
        "x86_64-linux" => ("ELF", &["x86_64"]),
        "x86_64-windows" => ("PE32+", &["x86_64"]),
        "x86_64-darwin" => ("Mach-O", &["x86_64"]),
        "aarch64-darwin" => ("Mach-O", &["arm64"]),
        other => return vec![format!("unknown FMI platform folder `{other}`")],
    };
    let fmi3 = folder.contains('-');
    let (functions, abi): (&[&str], &str) = if fmi3 {
        (&FMI3_CS_FUNCTIONS, "fmi3")
    } else {
        (&FMI2_CS_FUNCTIONS, "fmi2")
    };
    // The platform's rules, by system.
    let system = match folder {
        "linux64" | "x86_64-linux" => "linux",
        "win64" | "x86_64-windows" => "windows",
        _ => "darwin",
    };
    if lib.format != format {
        p.push(format!(
            "{folder}: {} where {format} is required",
            lib.format
        ));
    }
    let have: Vec<&str> = lib.slices.iter().map(|s| s.arch.as_str()).collect();
    let mut have_sorted = have.clone();
    have_sorted.sort_unstable();
    let mut want_sorted = archs.to_vec();
    want_sorted.sort_unstable();
    if have_sorted != want_sorted {
        p.push(format!("{folder}: architectures {have:?}, want {archs:?}"));
    }
    for s in &lib.slices {
        let missing: Vec<&str> = functions
            .iter()
            .copied()
            .filter(|f| !s.exports.contains(*f))
            .collect();
        if !missing.is_empty() {
            p.push(format!(
                "{folder} {}: {} of the {} {abi} functions not exported: {}",
                s.arch,
                missing.len(),
                functions.len(),
                missing.join(", ")
            ));
        }
        for l in &s.libraries {
            let ok = match system {
                "linux" => LINUX_LIBS.contains(&l.as_str()),
                "windows" => {
                    let l = l.to_ascii_lowercase();
                    WINDOWS_DLLS.contains(&l.as_str()) || l.starts_with("api-ms-win-")
                }
                _ => l == LIBSYSTEM,
            };
            if !ok {
                p.push(format!(
                    "{folder} {}: needs the non-system library {l}",
                    s.arch
                ));
            }
        }
        if system == "darwin" {
            if s.arch == "arm64" && !s.signed {
                p.push(format!(
                    "{folder} arm64: no code signature (LC_CODE_SIGNATURE): macOS on arm64 refuses unsigned code"
                ));
            }
            if !s.libraries.contains(LIBSYSTEM) {
                p.push(format!("{folder} {}: does not load {LIBSYSTEM}", s.arch));
            }
            let outside: Vec<String> = s
                .undefined
                .iter()
                .filter(|(_, l)| l != LIBSYSTEM)
                .map(|(n, l)| format!("{n} ({})", if l.is_empty() { "self" } else { l }))
                .collect();
            if !outside.is_empty() {
                p.push(format!(
                    "{folder} {}: {} undefined symbols outside libSystem: {}",
                    s.arch,
                    outside.len(),
                    outside.join(", ")
                ));
            }
        }
    }
    p
}

/// A JSON report of a library (for the tests).
pub fn to_json(folder: &str, lib: &Library) -> serde_json::Value {
    serde_json::json!({
        "folder": folder,
        "format": lib.format,
        "slices": lib.slices.iter().map(|s| serde_json::json!({
            "arch": s.arch,
            "fmi_exports": s.exports.iter().filter(|e| e.starts_with("fmi2")).collect::<Vec<_>>(),
            "fmi3_exports": s.exports.iter().filter(|e| e.starts_with("fmi3")).collect::<Vec<_>>(),
            "libraries": s.libraries,
            "undefined": s.undefined.len(),
            "signed": s.signed,
            "undefined_outside_libsystem": s.undefined.iter().filter(|(_, l)| l != LIBSYSTEM).count(),
        })).collect::<Vec<_>>(),
        "problems": problems(folder, lib),
    })
}
