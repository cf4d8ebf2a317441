//! The resource location handed to fmi2Instantiate (FMI 2.0 §2.1.6): `file:` URIs as FMI 2.0 masters pass them (`fmuResourceLocation`),
//! parsed without looking at the platform we run on.
//!
//! [`parse_file_uri`] is a pure function: it turns the URI into a [`LocalPath`], a root
//! (POSIX `/`, a Windows drive, or a UNC `\\server\share`) and decoded segments. Only the
//! last step, [`LocalPath::to_native`], depends on the platform; [`LocalPath::to_windows`]
//! and [`LocalPath::to_posix`] are pure too, so every Windows form is unit-tested on every
//! platform. Std only, plus the `percent-encoding` crate.
//!
//! Forms accepted (RFC 8089 and its appendix E, the WHATWG URL rules for `file:`, and what
//! Windows masters are seen to pass):
//!
//! | URI | path |
//! |---|---|
//! | `file:///tmp/a%20b`, `file:/tmp/a%20b`, `file://localhost/tmp/a%20b` | `/tmp/a b` |
//! | `file:///C:/x`, `file:/C:/x`, `file://localhost/C:/x`, `file:C:/x`, `file://C:/x` | `C:\x` |
//! | `file:///C|/x` (legacy), `file:///C%3A/x` (colon encoded) | `C:\x` |
//! | `file:///C:\x\y`, `file:///C:/x\y` (backslashes, unencoded as some masters send) | `C:\x\y` |
//! | `file://server/share/x`, `file:////server/share/x`, `file://///server/share/x` | `\\server\share\x` |
//!
//! Percent-escapes are decoded per segment, after splitting, so `%2F` never becomes a
//! separator (it is refused, as is `%00`); the decoded bytes must be UTF-8. A raw `\` is a
//! separator (WHATWG). `.` and `..` segments are resolved (never above the root). `?` and
//! `#` are taken literally: a directory's URI has no query or fragment, and masters that
//! do not escape them then still work. The drive letter is upper-cased.
//!
//! **The caller must hand the result of [`LocalPath::to_native`] to `std::fs`** (or
//! `Path::join` and then `std::fs`): on Windows, std turns a long path (≥ 260 UTF-16
//! units) into its `\\?\` verbatim form and converts to UTF-16 itself; a C API such as
//! `fopen` given the same string would not.

use std::path::PathBuf;

use percent_encoding::percent_decode_str;

/// Where a [`LocalPath`] starts.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Root {
    /// `/`: the file system root on POSIX; on Windows, the root of the current drive.
    Posix,
    /// A drive, `C:` (the letter upper-cased).
    Drive(char),
    /// A network share, `\\server\share`.
    Unc {
        /// The host.
        server: String,
        /// The share on it.
        share: String,
    },
}

/// An absolute local path from a `file:` URI, independent of the platform.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct LocalPath {
    /// Where the path starts.
    pub root: Root,
    /// Decoded path segments below the root: never empty, `.` or `..`, never containing `/`.
    pub segments: Vec<String>,
}

impl LocalPath {
    /// The path as Windows spells it: `C:\a\b`, `\\server\share\a`, `\a` (POSIX root).
    pub fn to_windows(&self) -> String {
        let mut s = match &self.root {
            Root::Posix => String::new(),
            Root::Drive(d) => format!("{d}:"),
            Root::Unc { server, share } => format!(r"\\{server}\{share}"),
        };
        for seg in &self.segments {
            s.push('\\');
            s.push_str(seg);
        }
        if self.segments.is_empty() {
            s.push('\\');
        }
        s
    }

    /// The path as POSIX spells it: `/a/b`. Drives and network shares have no POSIX form.
    pub fn to_posix(&self) -> Result<String, String> {
        match &self.root {
            Root::Posix => {}
            Root::Drive(d) => {
                return Err(format!(
                    "the path is on drive {d}:, which exists only on Windows"
                ))
            }
            Root::Unc { server, share } => {
                return Err(format!(
                    r"the path is on the network share \\{server}\{share}, reachable only on Windows"
                ))
            }
        }
        if self.segments.is_empty() {
            return Ok("/".into());
        }
        Ok(self.segments.iter().map(|s| format!("/{s}")).collect())
    }

    /// The path for this platform's `std::fs` (Windows form on Windows, POSIX elsewhere).
    pub fn to_native(&self) -> Result<PathBuf, String> {
        if cfg!(windows) {
            Ok(PathBuf::from(self.to_windows()))
        } else {
            self.to_posix().map(PathBuf::from)
        }
    }
}

/// `X:` or `X|` (legacy) with an ASCII letter: a drive.
fn drive_letter(seg: &str) -> Option<char> {
    let b = seg.as_bytes();
    (b.len() == 2 && b[0].is_ascii_alphabetic() && (b[1] == b':' || b[1] == b'|'))
        .then(|| (b[0] as char).to_ascii_uppercase())
}

fn decode(uri: &str, raw: &str) -> Result<String, String> {
    let s = percent_decode_str(raw).decode_utf8().map_err(|_| {
        format!("resource location `{uri}` is not valid UTF-8 after percent-decoding")
    })?;
    if s.contains('/') {
        return Err(format!(
            "resource location `{uri}` encodes a path separator (%2F) inside a segment"
        ));
    }
    if s.contains('\0') {
        return Err(format!("resource location `{uri}` encodes a NUL byte"));
    }
    Ok(s.into_owned())
}

/// Parse a `file:` URI (see the module documentation for the forms) into a [`LocalPath`].
pub fn parse_file_uri(uri: &str) -> Result<LocalPath, String> {
    let trimmed = uri.trim();
    let rest = match trimmed.get(..5) {
        Some(scheme) if scheme.eq_ignore_ascii_case("file:") => &trimmed[5..],
        _ => return Err(format!("resource location `{uri}` is not a file: URI")),
    };
    let rest = rest.replace('\\', "/");

    // The path after the authority, and the UNC server if the authority names one.
    let (server, path): (Option<String>, &str) = if let Some(after) = rest.strip_prefix("//") {
        let (host, path) = match after.find('/') {
            Some(i) => (&after[..i], &after[i..]),
            None => (after, ""),
        };
        let host = decode(uri, host)?;
        if host.is_empty() || host.eq_ignore_ascii_case("localhost") {
            if let Some(unc) = path.strip_prefix("//") {
                // file:////server/share (and file://///server/share): a UNC path as the path.
                let unc = unc.trim_start_matches('/');
                let (srv, p) = match unc.find('/') {
                    Some(i) => (&unc[..i], &unc[i..]),
                    None => (unc, ""),
                };
                (Some(decode(uri, srv)?), p)
            } else {
                (None, path)
            }
        } else if drive_letter(&host).is_some() {
            // file://C:/x: a drive where the host would be (seen from Windows masters).
            (None, after)
        } else {
            (Some(host), path)
        }
    } else {
        (None, rest.as_str())
    };

    let mut raw = path.split('/').filter(|s| !s.is_empty()).peekable();
    let root = match server {
        Some(server) => {
            if server.is_empty() {
                return Err(format!(
                    "resource location `{uri}` has an empty server name"
                ));
            }
            let share = match raw.next() {
                Some(s) => decode(uri, s)?,
                None => {
                    return Err(format!(
                        "resource location `{uri}` names the server `{server}` but no share"
                    ))
                }
            };
            Root::Unc { server, share }
        }
        None => {
            let first = match raw.peek() {
                Some(s) => Some(decode(uri, s)?),
                None => None,
            };
            match first.as_deref().and_then(drive_letter) {
                Some(d) => {
                    raw.next();
                    Root::Drive(d)
                }
                None if path.starts_with('/') => Root::Posix,
                None => return Err(format!("resource location `{uri}` is not an absolute path")),
            }
        }
    };

    let mut segments: Vec<String> = Vec::new();
    for s in raw {
        match decode(uri, s)?.as_str() {
            "." => {}
            ".." => {
                segments.pop();
            }
            seg => segments.push(seg.to_owned()),
        }
    }
    Ok(LocalPath { root, segments })
}

/// [`parse_file_uri`] and then [`LocalPath::to_native`], with the URI in the error.
/// Hand the result to `std::fs`.
pub fn file_uri_to_path(uri: &str) -> Result<PathBuf, String> {
    parse_file_uri(uri)?
        .to_native()
        .map_err(|why| format!("resource location `{uri}`: {why}"))
}

/// The resource location handed to fmi2Instantiate as a path for `std::fs`: drive
/// letters, UNC hosts, backslashes and percent-encoding as [`parse_file_uri`] reads
/// them; other schemes are refused.
pub fn uri_to_path(uri: &str) -> Result<PathBuf, String> {
    file_uri_to_path(uri)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn win(uri: &str) -> String {
        parse_file_uri(uri)
            .unwrap_or_else(|e| panic!("{uri}: {e}"))
            .to_windows()
    }

    fn posix(uri: &str) -> Result<String, String> {
        parse_file_uri(uri)?.to_posix()
    }

    #[test]
    fn posix_forms() {
        for uri in [
            "file:///tmp/a%20b/res",
            "file://localhost/tmp/a%20b/res",
            "file://LOCALHOST/tmp/a%20b/res/",
            "file:/tmp/a%20b/res",
            "FILE:///tmp/a b/res",
            "file:///tmp//a%20b/./x/../res",
        ] {
            assert_eq!(posix(uri).as_deref(), Ok("/tmp/a b/res"), "{uri}");
        }
        assert_eq!(posix("file:///").as_deref(), Ok("/"));
        assert_eq!(posix("file:///..").as_deref(), Ok("/"));
        assert_eq!(win("file:///tmp/x"), r"\tmp\x");
    }

    #[test]
    fn drive_letters() {
        let want = r"C:\Users\me\My FMUs\x\resources";
        for uri in [
            "file:///C:/Users/me/My%20FMUs/x/resources",
            "file:/C:/Users/me/My%20FMUs/x/resources",
            "file://localhost/C:/Users/me/My%20FMUs/x/resources",
            "file:C:/Users/me/My%20FMUs/x/resources",
            "file://C:/Users/me/My%20FMUs/x/resources",
            "file:///c:/Users/me/My%20FMUs/x/resources/",
            "file:///C|/Users/me/My%20FMUs/x/resources",
            "file:///C%3A/Users/me/My%20FMUs/x/resources",
            "file:///C%3a/Users/me/My FMUs/x/resources",
        ] {
            assert_eq!(win(uri), want, "{uri}");
            let p = parse_file_uri(uri).unwrap_or_else(|e| panic!("{e}"));
            assert_eq!(p.root, Root::Drive('C'), "{uri}");
            assert!(p.to_posix().is_err(), "{uri}");
        }
        assert_eq!(win("file:///Z:/tmp/fmu/resources"), r"Z:\tmp\fmu\resources");
        assert_eq!(win("file:///D:"), r"D:\");
        assert_eq!(win("file:///D:/"), r"D:\");
        assert_eq!(win("file:///C:/a/./b/../c"), r"C:\a\c");
        assert_eq!(win("file:///C:/../x"), r"C:\x");
        assert_eq!(win("file:///C:/%2e%2E/x"), r"C:\x");
    }

    #[test]
    fn backslashes() {
        let want = r"C:\Program Files\Sim\res";
        for uri in [
            r"file:///C:\Program Files\Sim\res",
            r"file:///C:/Program Files\Sim/res",
            r"file:/C:\Program%20Files\Sim\res",
            r"file:C:\Program Files\Sim\res\",
        ] {
            assert_eq!(win(uri), want, "{uri}");
        }
        assert_eq!(win(r"file:\\server\share\dir"), r"\\server\share\dir");
    }

    #[test]
    fn unc_hosts() {
        let want = r"\\server\share\models\fmu\resources";
        for uri in [
            "file://server/share/models/fmu/resources",
            "file:////server/share/models/fmu/resources",
            "file://///server/share/models/fmu/resources",
            "file://localhost//server/share/models/fmu/resources",
            "file://server/share/models/fmu/resources/",
            "file://server/share/models/./x/../fmu/resources",
        ] {
            assert_eq!(win(uri), want, "{uri}");
            let p = parse_file_uri(uri).unwrap_or_else(|e| panic!("{e}"));
            assert_eq!(
                p.root,
                Root::Unc {
                    server: "server".into(),
                    share: "share".into()
                },
                "{uri}"
            );
            let e = p.to_posix().unwrap_err();
            assert!(e.contains(r"\\server\share"), "{e}");
        }
        assert_eq!(win("file://server/share"), r"\\server\share\");
        assert_eq!(win("file://fs01/My%20Share/a%20b"), r"\\fs01\My Share\a b");
        // `..` stays inside the share.
        assert_eq!(win("file://server/share/../../x"), r"\\server\share\x");
        for uri in ["file://server", "file://server/", "file:////", "file://///"] {
            assert!(parse_file_uri(uri).is_err(), "{uri}");
        }
    }

    #[test]
    fn percent_encoding() {
        assert_eq!(win("file:///C:/%E2%82%AC/%C3%A9t%C3%A9"), r"C:\€\été");
        assert_eq!(posix("file:///tmp/%E2%82%AC").as_deref(), Ok("/tmp/€"));
        assert_eq!(win("file:///C:/a%23b/c%3Fd"), r"C:\a#b\c?d");
        // Unescaped `#`, `?`, spaces are taken literally.
        assert_eq!(win("file:///C:/My Dir#1/r?x"), r"C:\My Dir#1\r?x");
        for uri in [
            "file:///tmp/a%2Fb",
            "file:///tmp/a%2fb",
            "file:///tmp/a%00b",
            "file:///tmp/%FF",
            "file:///C:/%C3",
        ] {
            assert!(parse_file_uri(uri).is_err(), "{uri}");
        }
    }

    #[test]
    fn not_file_uris() {
        for uri in [
            "http://x/y",
            r"C:\Users\x",
            "/tmp/x",
            "file:relative",
            "file:C:x",
            "file:",
            "fil",
            "",
        ] {
            assert!(parse_file_uri(uri).is_err(), "{uri:?}");
        }
    }

    #[test]
    fn native() {
        let p = file_uri_to_path("file:///tmp/a%20b");
        let d = file_uri_to_path("file:///C:/a%20b");
        if cfg!(windows) {
            assert_eq!(p, Ok(PathBuf::from(r"\tmp\a b")));
            assert_eq!(d, Ok(PathBuf::from(r"C:\a b")));
        } else {
            assert_eq!(p, Ok(PathBuf::from("/tmp/a b")));
            let e = d.unwrap_err();
            assert!(
                e.contains("file:///C:/a%20b") && e.contains("drive C:"),
                "{e}"
            );
        }
    }
}
