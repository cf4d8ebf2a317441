//! Serialized FMU state: a versioned, checksummed envelope around a bincode payload.
//!
//! ```text
//! offset  size  field
//!      0     8  magic "FMI2XSTB"
//!      8     4  envelope format version (u32, little endian)
//!     12     4  the model's state version (u32, little endian)
//!     16    38  the GUID of the FMU that wrote it (ASCII, "{8-4-4-4-12}")
//!     54     8  payload length n (u64, little endian)
//!     62     4  CRC-32 of the payload (u32, little endian)
//!     66     n  payload: bincode of the layer's and the model's state
//! ```
//!
//! The checksum guards against corruption, not against crafted content: after
//! decoding, the layer and the model validate what the payload says.

use serde::{de::DeserializeOwned, Serialize};

/// First bytes of every blob.
pub const MAGIC: &[u8; 8] = b"FMI2XSTB";
/// Version of the envelope layout.
pub const VERSION: u32 = 1;
const GUID_LEN: usize = 38;
const HEADER: usize = 8 + 4 + 4 + GUID_LEN + 8 + 4;

/// Encode `value` for the model with `guid` and state version `state_version`.
pub fn encode<T: Serialize>(value: &T, guid: &str, state_version: u32) -> Result<Vec<u8>, String> {
    let payload =
        bincode::serialize(value).map_err(|e| format!("cannot serialize the state: {e}"))?;
    let mut g = [b' '; GUID_LEN];
    let gb = guid.as_bytes();
    g[..gb.len().min(GUID_LEN)].copy_from_slice(&gb[..gb.len().min(GUID_LEN)]);
    let mut out = Vec::with_capacity(HEADER + payload.len());
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&VERSION.to_le_bytes());
    out.extend_from_slice(&state_version.to_le_bytes());
    out.extend_from_slice(&g);
    out.extend_from_slice(&(payload.len() as u64).to_le_bytes());
    out.extend_from_slice(&crc32fast::hash(&payload).to_le_bytes());
    out.extend_from_slice(&payload);
    Ok(out)
}

fn u32_at(b: &[u8], at: usize) -> u32 {
    let mut a = [0u8; 4];
    a.copy_from_slice(&b[at..at + 4]);
    u32::from_le_bytes(a)
}

/// Decode a blob written by [`encode`] for the same GUID and state version.
pub fn decode<T: DeserializeOwned>(
    bytes: &[u8],
    guid: &str,
    state_version: u32,
) -> Result<T, String> {
    if bytes.len() >= MAGIC.len() && &bytes[0..8] != MAGIC {
        return Err("serialized state is not an FMU state of this layer (bad magic)".into());
    }
    if bytes.len() < HEADER {
        return Err(format!(
            "serialized state is truncated: {} bytes, the header alone is {HEADER}",
            bytes.len()
        ));
    }
    let version = u32_at(bytes, 8);
    if version != VERSION {
        return Err(format!(
            "serialized state has envelope version {version}; this FMU reads version {VERSION}"
        ));
    }
    let sv = u32_at(bytes, 12);
    if sv != state_version {
        return Err(format!(
            "serialized state has model state version {sv}; this FMU reads version {state_version}"
        ));
    }
    let their_guid = String::from_utf8_lossy(&bytes[16..16 + GUID_LEN]);
    if their_guid.trim_end() != guid {
        return Err(format!(
            "serialized state was written by the FMU {}, not by this one ({guid})",
            their_guid.trim_end()
        ));
    }
    let mut len = [0u8; 8];
    len.copy_from_slice(&bytes[54..62]);
    let len = u64::from_le_bytes(len);
    let body = &bytes[HEADER..];
    if body.len() as u64 != len {
        return Err(format!(
            "serialized state is truncated or padded: header says {len} payload bytes, {} present",
            body.len()
        ));
    }
    if crc32fast::hash(body) != u32_at(bytes, 62) {
        return Err("serialized state is corrupt (checksum mismatch)".into());
    }
    bincode::deserialize(body).map_err(|e| format!("serialized state cannot be decoded: {e}"))
}

#[cfg(test)]
mod tests {
    use super::*;

    const G: &str = "{00000000-0000-0000-0000-000000000000}";

    #[test]
    fn round_trip_and_rejections() {
        let v = (1.5f64, f64::NAN, String::from("x"));
        let b = encode(&v, G, 3).unwrap();
        let w: (f64, f64, String) = decode(&b, G, 3).unwrap();
        assert_eq!(w.0, 1.5);
        assert!(w.1.is_nan());
        let err = |b: &[u8], g: &str, sv: u32| decode::<(f64, f64, String)>(b, g, sv).unwrap_err();
        assert!(err(&b[..b.len() - 1], G, 3).contains("truncated"));
        let mut bad = b.clone();
        bad[HEADER] ^= 1;
        assert!(err(&bad, G, 3).contains("checksum"));
        let mut ver = b.clone();
        ver[8] = 9;
        assert!(err(&ver, G, 3).contains("envelope version"));
        assert!(err(&b, G, 4).contains("model state version"));
        assert!(err(&b, "{11111111-0000-0000-0000-000000000000}", 3).contains("written by"));
        assert!(err(
            b"garbage garbage garbage garbage garbage garbage garbage garbage garbage",
            G,
            3
        )
        .contains("magic"));
        assert!(err(b"short", G, 3).contains("truncated"));
    }
}
