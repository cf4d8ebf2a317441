"""The portable FMU: linux64, win64 and darwin64 binaries, each checked.

* every binary's own symbol table exports the 34 fmi2 functions, and it needs system
  libraries only (target/release/fmu-check reads ELF, PE and both Mach-O slices);
* the win64 DLL runs the reference separation under Wine, loaded by a C host compiled with
  mingw-w64 as a Windows master would load it (LoadLibrary, GetProcAddress, a Windows path
  and a file:///Z:/ resource URI), and agrees with the linux64 .so run by the same C host
  compiled natively (dlopen) to 1e-9;
* fmpy validate is clean and lists the three platforms.

The darwin64 slices cannot run here: they are checked statically only (docs/platforms.md).
"""

import json
import os
import shutil
import subprocess
import sys
import urllib.parse
import xml.etree.ElementTree as ET

import pytest
from conftest import ROOT

HERE = os.path.join(ROOT, "tests", "platforms")
CHECK = os.path.join(ROOT, "target", "release", "fmu-check")
PLATFORMS = ["darwin64", "linux64", "win64"]
MINGW = "x86_64-w64-mingw32-gcc"
# Order of the host's value-reference arguments (see tests/platforms/fmu_host.c).
HOST_VARS = ["T_trim", "M_elev_trim", "T_thrust", "M_elev", "f_sep", "phase", "d_eta", "v_s", "t_L"]


def run(cmd, **kw):
    return subprocess.run(cmd, capture_output=True, text=True, timeout=600, **kw)


def check(cmd, **kw):
    r = run(cmd, **kw)
    assert r.returncode == 0, f"{cmd[0]} failed ({r.returncode}):\n{r.stdout}\n{r.stderr}"
    return r


@pytest.fixture(scope="session")
def fmu_dir(unzipdir, tmp_path_factory):
    """The unpacked FMU under a directory whose name needs percent-encoding."""
    d = tmp_path_factory.mktemp("platforms") / "fmu dir #1"
    shutil.copytree(unzipdir, d)
    return str(d)


@pytest.fixture(scope="session")
def model(fmu_dir):
    """GUID, model identifier and the host's value references from modelDescription.xml."""
    committed = os.path.join(ROOT, "modelDescription", "UuvTmvSeparation.xml")
    with open(committed, "rb") as a, open(os.path.join(fmu_dir, "modelDescription.xml"), "rb") as b:
        assert a.read() == b.read(), "the FMU's modelDescription.xml is not the committed one"
    root = ET.parse(committed).getroot()
    vr = {v.get("name"): v.get("valueReference") for v in root.iter("ScalarVariable")}
    return dict(
        guid=root.get("guid"),
        model_identifier=root.find("CoSimulation").get("modelIdentifier"),
        vrs=[vr[n] for n in HOST_VARS],
    )


@pytest.fixture(scope="session")
def hosts(tmp_path_factory):
    """The C host, native and for Windows, with the bcryptprimitives stand-in next to the exe."""
    d = tmp_path_factory.mktemp("hosts")
    src = os.path.join(HERE, "fmu_host.c")
    native, exe = str(d / "fmu_host"), str(d / "fmu_host.exe")
    check(["cc", "-O2", "-Wall", "-Wextra", "-Werror", "-o", native, src, "-ldl"])
    assert shutil.which(MINGW), f"{MINGW} is missing: scripts/setup.sh installs gcc-mingw-w64-x86-64"
    check([MINGW, "-O2", "-Wall", "-Wextra", "-Werror", "-static", "-o", exe, src])
    check(
        [
            MINGW,
            "-O2",
            "-Wall",
            "-Werror",
            "-shared",
            "-o",
            str(d / "bcryptprimitives.dll"),
            os.path.join(HERE, "bcryptprimitives.c"),
            "-ladvapi32",
        ]
    )
    return dict(native=native, exe=exe, dir=str(d))


def parse_host(out):
    vals = dict(line.split() for line in out.strip().splitlines())
    return {k: float(v) for k, v in vals.items()}


def windows_path(posix):
    """The path as a Windows program under Wine sees it (drive Z: is /)."""
    return "Z:" + posix.replace("/", "\\")


def wine_env():
    env = dict(
        os.environ,
        WINEPREFIX=os.path.join(ROOT, "target", "wine"),
        WINEDEBUG="-all",
        WINEDLLOVERRIDES="mscoree,mshtml=",
    )
    env.pop("DISPLAY", None)
    return env


def fmu_check(d, *extra):
    assert os.path.exists(CHECK), f"{CHECK} is missing: cargo build --release --workspace"
    r = run([CHECK, d, *extra])
    return r.returncode, json.loads(r.stdout), r.stderr


def test_each_binary_exports_fmi2_and_needs_system_libraries_only(fmu_dir, model):
    rc, rep, err = fmu_check(fmu_dir, "--expect", ",".join(PLATFORMS))
    assert rc == 0 and rep["problems"] == [], err
    assert rep["platforms"] == PLATFORMS
    libs = {lib["folder"]: lib for lib in rep["libraries"]}
    assert sorted(libs) == PLATFORMS
    for folder, suffix in [("linux64", ".so"), ("win64", ".dll"), ("darwin64", ".dylib")]:
        assert os.path.basename(libs[folder]["file"]) == model["model_identifier"] + suffix
    assert libs["linux64"]["format"] == "ELF"
    assert libs["win64"]["format"] == "PE32+"
    assert libs["darwin64"]["format"] == "universal Mach-O"
    assert [s["arch"] for s in libs["darwin64"]["slices"]] == ["x86_64", "arm64"]
    for lib in libs.values():
        for s in lib["slices"]:
            assert len(s["fmi_exports"]) == 34, (lib["folder"], s["arch"], s["fmi_exports"])
    win = {n.lower() for n in libs["win64"]["slices"][0]["libraries"]}
    assert not {"libgcc_s_seh-1.dll", "libwinpthread-1.dll", "libstdc++-6.dll"} & win, win
    for s in libs["darwin64"]["slices"]:
        assert s["libraries"] == ["/usr/lib/libSystem.B.dylib"], s
        assert s["undefined"] > 0 and s["undefined_outside_libsystem"] == 0, s
    assert libs["darwin64"]["slices"][1]["signed"], "the arm64 slice has no code signature"


def test_the_checker_fails_on_bad_binaries(tmp_path, hosts, fmu_dir):
    """fmu-check itself must be able to fail: missing exports, a foreign DLL, a thin dylib."""
    b = tmp_path / "binaries"
    for f in PLATFORMS:
        (b / f).mkdir(parents=True)
    src = tmp_path / "one.c"
    src.write_text(
        'const char *fmi2GetVersion(void) { return "2.0"; }\n'
        "extern const char *foo(void);\n"
        "const char *fmi2GetTypesPlatform(void) { return foo(); }\n"
    )
    (tmp_path / "foo.c").write_text('const char *foo(void) { return "default"; }\n')
    check([MINGW, "-shared", "-o", str(tmp_path / "foo.dll"), str(tmp_path / "foo.c")])
    check([MINGW, "-shared", "-o", str(b / "win64" / "M.dll"), str(src), str(tmp_path / "foo.dll")])
    check(
        [
            "cc",
            "-shared",
            "-fPIC",
            "-o",
            str(b / "linux64" / "M.so"),
            str(src),
            "-L",
            str(tmp_path),
            "-Wl,--unresolved-symbols=ignore-all",
        ]
    )
    # One slice of the universal library, written out alone.
    fat = open(os.path.join(fmu_dir, "binaries", "darwin64", "UuvTmvSeparation.dylib"), "rb").read()
    off, size = (int.from_bytes(fat[16 + 4 * i : 20 + 4 * i], "big") for i in range(2))
    (b / "darwin64" / "M.dylib").write_bytes(fat[off : off + size])
    rc, rep, _ = fmu_check(str(tmp_path), "--expect", "linux64,win64,darwin64,win32")
    assert rc == 1
    text = "\n".join(rep["problems"])
    assert "win64 x86_64: 32 of the 34 fmi2 functions not exported" in text, text
    assert "needs the non-system library foo.dll" in text, text
    assert "linux64 x86_64: 32 of the 34 fmi2 functions not exported" in text, text
    assert "darwin64: Mach-O where universal Mach-O is required" in text, text
    assert 'architectures ["x86_64"], want ["x86_64", "arm64"]' in text, text
    assert "binaries/win32 is missing" in text, text


def test_the_checker_wants_a_signed_arm64_slice(tmp_path, fmu_dir):
    """The FMU's universal library with the arm64 slice's LC_CODE_SIGNATURE command renamed."""
    fat = bytearray(open(os.path.join(fmu_dir, "binaries", "darwin64", "UuvTmvSeparation.dylib"), "rb").read())
    u32 = lambda b, at, order: int.from_bytes(b[at : at + 4], order)  # noqa: E731
    arm = next(
        u32(fat, 16 + 20 * i, "big") for i in range(u32(fat, 4, "big")) if u32(fat, 8 + 20 * i, "big") == 0x0100000C
    )
    assert u32(fat, arm, "little") == 0xFEEDFACF and u32(fat, arm + 4, "little") == 0x0100000C
    at, renamed = arm + 32, 0
    for _ in range(u32(fat, arm + 16, "little")):
        if u32(fat, at, "little") == 0x1D:  # LC_CODE_SIGNATURE
            fat[at : at + 4] = (0x7F00).to_bytes(4, "little")
            renamed += 1
        at += u32(fat, at + 4, "little")
    assert renamed == 1
    d = tmp_path / "binaries" / "darwin64"
    d.mkdir(parents=True)
    (d / "M.dylib").write_bytes(bytes(fat))
    rc, rep, _ = fmu_check(str(tmp_path))
    assert rc == 1
    assert rep["problems"] and all("arm64: no code signature" in p for p in rep["problems"]), rep["problems"]


def test_win64_under_wine_matches_linux64(fmu_dir, model, hosts):
    mi = model["model_identifier"]
    so = os.path.join(fmu_dir, "binaries", "linux64", mi + ".so")
    res = os.path.join(fmu_dir, "resources")
    native = parse_host(
        check([hosts["native"], so, "file://" + urllib.parse.quote(res), model["guid"], *model["vrs"]]).stdout
    )
    wine = shutil.which("wine") or shutil.which("wine64")
    assert wine, "wine is missing: scripts/setup.sh installs wine64"
    dll = windows_path(os.path.join(fmu_dir, "binaries", "win64", mi + ".dll"))
    uri = "file:///" + urllib.parse.quote(windows_path(res).replace("\\", "/"), safe="/:")
    assert uri.startswith("file:///Z:/") and "%20" in uri and "%23" in uri
    r = check([wine, hosts["exe"], dll, uri, model["guid"], *model["vrs"]], env=wine_env(), cwd=hosts["dir"])
    win = parse_host(r.stdout)
    print("linux64", native, "\nwin64  ", win, file=sys.stderr)
    assert set(win) == set(native) == {"T_trim", "M_elev_trim", "d_eta", "v_s", "t_L", "steps"}
    # The scenario is the paper's reference separation (README: -0.2593 deg, 6.0242 m/s, 0.2320 s).
    assert abs(native["d_eta"] * 180 / 3.141592653589793 - -0.2593) < 1e-4
    assert abs(native["v_s"] - 6.0242) < 1e-4 and abs(native["t_L"] - 0.2320) < 1e-4
    for k in native:
        assert abs(win[k] - native[k]) <= 1e-9, (k, win[k], native[k])


def test_fmpy_validate_is_clean_and_lists_three_platforms(fmu_path):
    from fmpy import supported_platforms
    from fmpy.validation import validate_fmu

    assert validate_fmu(fmu_path) == []
    assert sorted(p for p in supported_platforms(fmu_path) if p != "c-code") == PLATFORMS
    fmpy = os.path.join(os.path.dirname(sys.executable), "fmpy")
    r = check([fmpy, "validate", fmu_path])
    assert r.stdout.strip() == "No problems found.", r.stdout
    info = check([fmpy, "info", fmu_path]).stdout
    line = next(li for li in info.splitlines() if li.strip().startswith("Platforms"))
    assert all(p in line for p in PLATFORMS), line


def test_every_fmu_of_the_workspace_carries_the_three_platforms(profile, tmp_path):
    """Not only the plant: every FMU crate (the export layer's lag too) is packed for
    linux64, win64 and darwin64, each binary with the 34 fmi2 exports."""
    from fmpy import extract

    d = extract(profile["path"], unzipdir=str(tmp_path / "fmu"))
    rc, rep, err = fmu_check(d, "--expect", ",".join(PLATFORMS))
    assert rc == 0 and rep["problems"] == [], err
    for lib in rep["libraries"]:
        for s in lib["slices"]:
            assert len(s["fmi_exports"]) == 34, (profile["name"], lib["folder"], s["arch"])
