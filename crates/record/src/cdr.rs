//! The one CDR encoder of coplan: every DDS carrier and every recording turns a message into
//! bytes here, so what is recorded is what is sent.
//!
//! A serialized sample is the 4-byte encapsulation header (`CDR_LE`: `00 01`, then two option
//! bytes), the message in little-endian plain CDR, then zero bytes up to a multiple of 4. RTPS
//! (9.4.2.11) requires the serialized data of a DATA submessage to fill whole 4-byte words, and
//! DDS-XTypes 1.3 (7.6.3.1.2) says how many padding bytes there are in the two low bits of the
//! options. Cyclone DDS copies a sample into its datagram as it is: an unpadded one misaligns the
//! submessage behind it, and a Cyclone receiver then drops the whole datagram as malformed.
//! RustDDS pads the submessage itself, so its writers take the unpadded [`body`].

use serde::de::DeserializeOwned;

use crate::msg::RosType;
use crate::RecordError;

/// Largest serialized sample [`decode`] reads, bytes: the server's largest scene (4 MiB, the
/// largest message a coplan node subscribes to is a scene in a `std_msgs/String`) with room for
/// the header and the string's length. Nothing is allocated for a longer one; below it, every
/// allocation is bounded by the bytes that arrived, never by a length field (a string's capacity
/// is capped at 64 KiB until its bytes are there; a sequence grows as its elements arrive, the
/// CDR library giving serde no size hint), so a length of 2³² fails at the end of the buffer
/// instead of allocating 4 GiB.
pub const MAX_SAMPLE: usize = 4 * 1024 * 1024 + 64;

/// The encapsulation header of little-endian plain CDR, with no padding.
pub const HEADER_LE: [u8; 4] = [0, 1, 0, 0];

/// The message alone in little-endian plain CDR (no header, no padding).
pub fn body<M: RosType>(m: &M) -> Result<Vec<u8>, RecordError> {
    cdr_encoding::to_vec::<_, byteorder::LittleEndian>(m).map_err(|e| RecordError::Cdr {
        ros_type: M::ros2_name().to_string(),
        message: e.to_string(),
    })
}

/// The serialized sample: header, body, and zeros to a multiple of 4 counted in the options.
pub fn encode<M: RosType>(m: &M) -> Result<Vec<u8>, RecordError> {
    let b = body(m)?;
    let pad = (4 - b.len() % 4) % 4;
    let mut out = Vec::with_capacity(4 + b.len() + pad);
    out.extend_from_slice(&HEADER_LE);
    // XTypes: the options are big-endian; their two low bits count the padding bytes.
    out[3] = pad as u8;
    out.extend_from_slice(&b);
    out.resize(out.len() + pad, 0);
    Ok(out)
}

/// Decodes a serialized sample (either byte order; padding after the message is ignored) of at
/// most [`MAX_SAMPLE`] bytes.
pub fn decode<M: DeserializeOwned>(b: &[u8]) -> Result<M, RecordError> {
    let fail = |message: String| RecordError::Cdr {
        ros_type: "sample".to_string(),
        message,
    };
    if b.len() < 4 {
        return Err(fail(format!("{} bytes: no encapsulation header", b.len())));
    }
    if b.len() > MAX_SAMPLE {
        return Err(fail(format!(
            "{} bytes: more than the {MAX_SAMPLE} a sample may have",
            b.len()
        )));
    }
    let body = &b[4..];
    let r = match (b[0], b[1]) {
        (0, 1) => cdr_encoding::from_bytes::<M, byteorder::LittleEndian>(body),
        (0, 0) => cdr_encoding::from_bytes::<M, byteorder::BigEndian>(body),
        (h, k) => {
            return Err(fail(format!(
                "encapsulation {h:#04x} {k:#04x} is not plain CDR"
            )))
        }
    };
    r.map(|(m, _)| m).map_err(|e| fail(e.to_string()))
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use crate::msg::{PoseStamped, StringMsg, Time};

    #[test]
    fn samples_are_padded_to_four_bytes_and_the_options_count_the_padding() {
        // std_msgs/String of n characters: 4 (length) + n + 1 (NUL) body bytes.
        for n in 0..8usize {
            let m = StringMsg {
                data: "x".repeat(n),
            };
            let b = encode(&m).unwrap();
            let body_len = 4 + n + 1;
            let pad = (4 - body_len % 4) % 4;
            assert_eq!(b.len(), 4 + body_len + pad, "n = {n}");
            assert_eq!(b.len() % 4, 0);
            assert_eq!(&b[..3], &[0, 1, 0]);
            assert_eq!(
                usize::from(b[3]),
                pad,
                "n = {n}: the options count the padding"
            );
            assert!(b[4 + body_len..].iter().all(|&z| z == 0));
            assert_eq!(decode::<StringMsg>(&b).unwrap(), m);
        }
        let p = PoseStamped::at([1.0, 2.0], 1.0, 0.0, "map", Time { sec: 1, nanosec: 2 });
        assert_eq!(decode::<PoseStamped>(&encode(&p).unwrap()).unwrap(), p);
    }

    #[test]
    fn big_endian_samples_decode_and_other_encapsulations_are_refused() {
        let m = StringMsg { data: "hi".into() };
        let mut be = vec![0, 0, 0, 0];
        be.extend(cdr_encoding::to_vec::<_, byteorder::BigEndian>(&m).unwrap());
        assert_eq!(decode::<StringMsg>(&be).unwrap(), m);
        let e = decode::<StringMsg>(&[0, 3, 0, 0, 1, 0, 0, 0, 0]).unwrap_err();
        assert!(e.to_string().contains("not plain CDR"), "{e}");
        assert!(decode::<StringMsg>(&[0, 1]).is_err());
    }
}
