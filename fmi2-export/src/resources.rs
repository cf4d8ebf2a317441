//! The resource location handed to fmi2Instantiate (FMI 2.0 §2.1.6): a URI of the
//! unpacked FMU's `resources` directory, turned into a path the model can open.

use std::path::PathBuf;

use percent_encoding::percent_decode_str;

/// Turn a `file:` URI into a path. Accepts `file:///p`, `file://localhost/p`,
/// `file:/p` and percent-encoding; rejects other schemes and remote hosts.
pub fn uri_to_path(uri: &str) -> Result<PathBuf, String> {
    let rest = uri
        .strip_prefix("file:")
        .ok_or_else(|| format!("resource location `{uri}` is not a file: URI"))?;
    let path = if let Some(after) = rest.strip_prefix("//") {
        // Authority present: empty or localhost.
        let (host, path) = match after.find('/') {
            Some(i) => (&after[..i], &after[i..]),
            None => (after, "/"),
        };
        if !(host.is_empty() || host.eq_ignore_ascii_case("localhost")) {
            return Err(format!(
                "resource location `{uri}` names a remote host `{host}`"
            ));
        }
        path
    } else {
        rest
    };
    if !path.starts_with('/') {
        return Err(format!("resource location `{uri}` is not an absolute path"));
    }
    let decoded = percent_decode_str(path).decode_utf8().map_err(|_| {
        format!("resource location `{uri}` is not valid UTF-8 after percent-decoding")
    })?;
    Ok(PathBuf::from(decoded.as_ref()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uri_forms() {
        for uri in [
            "file:///tmp/a%20b/res",
            "file://localhost/tmp/a%20b/res",
            "file:/tmp/a%20b/res",
        ] {
            assert_eq!(
                uri_to_path(uri).unwrap_or_else(|e| panic!("{e}")),
                PathBuf::from("/tmp/a b/res"),
                "{uri}"
            );
        }
        assert!(uri_to_path("http://x/y").is_err());
        assert!(uri_to_path("file://server/share").is_err());
        assert!(uri_to_path("file:relative").is_err());
    }
}
