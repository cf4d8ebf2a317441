//! Serialized FMU state: a versioned, checksummed envelope around a bincode payload.
//!
//! ```text
//! offset  size  field
//!      0     8  magic "UTMVSTAT"
//!      8     4  format version (u32, little endian)
//!     12     8  payload length n (u64, little endian)
//!     20     4  CRC-32 of the payload (u32, little endian)
//!     24     n  payload: bincode of the instance data
//! ```

use serde::{de::DeserializeOwned, Serialize};

pub const MAGIC: &[u8; 8] = b"UTMVSTAT";
pub const VERSION: u32 = 1;
const HEADER: usize = 24;

pub fn encode<T: Serialize>(value: &T) -> Result<Vec<u8>, String> {
    let payload =
        bincode::serialize(value).map_err(|e| format!("cannot serialize the state: {e}"))?;
    let mut out = Vec::with_capacity(HEADER + payload.len());
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&VERSION.to_le_bytes());
    out.extend_from_slice(&(payload.len() as u64).to_le_bytes());
    out.extend_from_slice(&crc32fast::hash(&payload).to_le_bytes());
    out.extend_from_slice(&payload);
    Ok(out)
}

pub fn decode<T: DeserializeOwned>(bytes: &[u8]) -> Result<T, String> {
    if bytes.len() < HEADER {
        return Err(format!(
            "serialized state is truncated: {} bytes, the header alone is {HEADER}",
            bytes.len()
        ));
    }
    if &bytes[0..8] != MAGIC {
        return Err("serialized state is not from this FMU (bad magic)".into());
    }
    let version = u32::from_le_bytes([bytes[8], bytes[9], bytes[10], bytes[11]]);
    if version != VERSION {
        return Err(format!(
            "serialized state has format version {version}; this FMU reads version {VERSION}"
        ));
    }
    let mut len = [0u8; 8];
    len.copy_from_slice(&bytes[12..20]);
    let len = u64::from_le_bytes(len);
    let body = &bytes[HEADER..];
    if body.len() as u64 != len {
        return Err(format!(
            "serialized state is truncated or padded: header says {len} payload bytes, {} present",
            body.len()
        ));
    }
    let crc = u32::from_le_bytes([bytes[20], bytes[21], bytes[22], bytes[23]]);
    if crc32fast::hash(body) != crc {
        return Err("serialized state is corrupt (checksum mismatch)".into());
    }
    bincode::deserialize(body).map_err(|e| format!("serialized state cannot be decoded: {e}"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_and_rejections() {
        let v = (1.5f64, f64::NAN, String::from("x"));
        let b = encode(&v).unwrap_or_else(|e| panic!("{e}"));
        let w: (f64, f64, String) = decode(&b).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(w.0, 1.5);
        assert!(w.1.is_nan());
        assert!(decode::<(f64, f64, String)>(&b[..b.len() - 1])
            .unwrap_err()
            .contains("truncated"));
        let mut bad = b.clone();
        bad[HEADER] ^= 1;
        assert!(decode::<(f64, f64, String)>(&bad)
            .unwrap_err()
            .contains("checksum"));
        let mut ver = b.clone();
        ver[8] = 9;
        assert!(decode::<(f64, f64, String)>(&ver)
            .unwrap_err()
            .contains("version"));
        assert!(
            decode::<(f64, f64, String)>(b"garbage garbage garbage garbage")
                .unwrap_err()
                .contains("magic")
        );
    }
}
