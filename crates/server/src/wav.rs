//! WAV recordings, read and written in the process: the header of an upload is checked before
//! any work (format, channels, sample rate within [`MIN_RATE`]–[`MAX_RATE`], duration at most
//! [`MAX_SECONDS`]), its samples decoded to mono, resampled to the recogniser's 16 kHz by a
//! windowed-sinc filter and level-normalised, and written as a 16-bit file whose size is bounded
//! by the duration cap. No external program ever reads a client's bytes, so none can be made to
//! write an unbounded file (a header claiming 8 Hz once made sox write 70 MiB/s). The other
//! direction, [`fix_sizes`], gives a streamed WAV (espeak-ng's `--stdout` claims 2 GiB of data)
//! the RIFF and data sizes of the bytes it really has.

use thiserror::Error;

/// Lowest sample rate accepted, Hz (telephone speech).
pub const MIN_RATE: u32 = 8_000;
/// Highest sample rate accepted, Hz.
pub const MAX_RATE: u32 = 48_000;
/// Longest recording accepted, seconds (the page records at most 6 s).
pub const MAX_SECONDS: f64 = 15.0;
/// The sample rate the recogniser decodes, Hz.
pub const DECODE_RATE: u32 = 16_000;
/// Largest file [`Recording::to_decoder_wav`] writes, bytes: [`MAX_SECONDS`] of 16-bit mono at
/// [`DECODE_RATE`], with its header.
pub const MAX_DECODER_WAV: usize = 44 + (MAX_SECONDS as usize) * DECODE_RATE as usize * 2;

/// Why an upload is not a recording the server takes. A [`WavError::is_malformed`] one is not a
/// WAV file at all (400); the others are WAV files outside what is accepted (422).
#[derive(Debug, Error, PartialEq)]
pub enum WavError {
    /// The bytes do not start with a RIFF/WAVE header.
    #[error("the upload is not a WAV file: it does not start with a RIFF/WAVE header")]
    NotRiff,
    /// A chunk the file needs is missing or cut short.
    #[error("the WAV file has no complete `{chunk}` chunk")]
    Missing {
        /// `fmt ` or `data`.
        chunk: &'static str,
    },
    /// A sample format other than PCM integers or 32-bit floats.
    #[error(
        "the WAV sample format {format} is not accepted: send PCM (format 1) or 32-bit float (3)"
    )]
    Format {
        /// The format tag.
        format: u16,
    },
    /// Not 1 or 2 channels.
    #[error("the WAV file has {channels} channels: send 1 or 2")]
    Channels {
        /// What the header says.
        channels: u16,
    },
    /// Sample width other than 8, 16, 24 or 32 bits (32 for floats).
    #[error("the WAV file has {bits} bits per sample: send 8, 16, 24 or 32")]
    Bits {
        /// What the header says.
        bits: u16,
    },
    /// The sample rate is outside the accepted range.
    #[error("the WAV sample rate is {rate} Hz: send {MIN_RATE} to {MAX_RATE} Hz")]
    Rate {
        /// What the header says.
        rate: u32,
    },
    /// Longer than the cap.
    #[error("the recording lasts {seconds:.1} s: send at most {MAX_SECONDS} s")]
    TooLong {
        /// Its duration by the samples it holds.
        seconds: f64,
    },
    /// The header's block alignment does not match channels × bytes per sample.
    #[error("the WAV header's block alignment {align} does not match {channels} channels of {bits} bits")]
    Align {
        /// What the header says.
        align: u16,
        /// Its channels.
        channels: u16,
        /// Its sample width.
        bits: u16,
    },
}

impl WavError {
    /// Whether the upload is not a WAV file at all (rather than one outside the limits).
    pub fn is_malformed(&self) -> bool {
        matches!(self, WavError::NotRiff | WavError::Missing { .. })
    }
}

/// How samples are stored.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Encoding {
    /// Signed integers (unsigned for 8 bits), little-endian.
    Int,
    /// 32-bit IEEE floats.
    Float,
}

/// The header of a WAV file and where its samples are.
#[derive(Debug, Clone, PartialEq)]
pub struct Header {
    /// Samples per second.
    pub rate: u32,
    /// Channels (1 or 2).
    pub channels: u16,
    /// Bits per sample.
    pub bits: u16,
    encoding: Encoding,
    /// Where the `data` chunk's samples start.
    data_start: usize,
    /// Their bytes present in the file (a declared size past the end is cut to what is there,
    /// as streamed WAVs declare more than they hold).
    data_len: usize,
}

impl Header {
    /// Seconds of audio the file holds.
    pub fn seconds(&self) -> f64 {
        let frame = usize::from(self.channels) * usize::from(self.bits / 8);
        (self.data_len / frame) as f64 / f64::from(self.rate)
    }
}

fn u16_at(b: &[u8], k: usize) -> u16 {
    u16::from_le_bytes([b[k], b[k + 1]])
}

fn u32_at(b: &[u8], k: usize) -> u32 {
    u32::from_le_bytes([b[k], b[k + 1], b[k + 2], b[k + 3]])
}

/// The chunks of a RIFF/WAVE file: (id, start of its body, its declared size), the last one's
/// size possibly past the end.
fn chunks(b: &[u8]) -> Result<Vec<([u8; 4], usize, usize)>, WavError> {
    if b.len() < 12 || &b[..4] != b"RIFF" || &b[8..12] != b"WAVE" {
        return Err(WavError::NotRiff);
    }
    let mut out = Vec::new();
    let mut k = 12;
    while k + 8 <= b.len() {
        let id = [b[k], b[k + 1], b[k + 2], b[k + 3]];
        let size = u32_at(b, k + 4) as usize;
        out.push((id, k + 8, size));
        // Chunks are padded to an even size.
        k = k
            .saturating_add(8)
            .saturating_add(size)
            .saturating_add(size & 1);
    }
    Ok(out)
}

/// Reads and checks a WAV file's header: format, channels, width, rate and duration, before
/// anything reads its samples.
pub fn parse(b: &[u8]) -> Result<Header, WavError> {
    let chunks = chunks(b)?;
    let (_, fmt, fmt_size) = *chunks
        .iter()
        .find(|c| &c.0 == b"fmt ")
        .filter(|c| c.2 >= 16 && c.1 + 16 <= b.len())
        .ok_or(WavError::Missing { chunk: "fmt " })?;
    let mut format = u16_at(b, fmt);
    // WAVE_FORMAT_EXTENSIBLE: the real format is the first two bytes of its sub-format GUID.
    if format == 0xFFFE && fmt_size >= 40 && fmt + 26 <= b.len() {
        format = u16_at(b, fmt + 24);
    }
    let channels = u16_at(b, fmt + 2);
    let rate = u32_at(b, fmt + 4);
    let align = u16_at(b, fmt + 12);
    let bits = u16_at(b, fmt + 14);
    let encoding = match format {
        1 => Encoding::Int,
        3 => Encoding::Float,
        _ => return Err(WavError::Format { format }),
    };
    if !(1..=2).contains(&channels) {
        return Err(WavError::Channels { channels });
    }
    let bits_ok = match encoding {
        Encoding::Int => matches!(bits, 8 | 16 | 24 | 32),
        Encoding::Float => bits == 32,
    };
    if !bits_ok {
        return Err(WavError::Bits { bits });
    }
    if !(MIN_RATE..=MAX_RATE).contains(&rate) {
        return Err(WavError::Rate { rate });
    }
    if usize::from(align) != usize::from(channels) * usize::from(bits / 8) {
        return Err(WavError::Align {
            align,
            channels,
            bits,
        });
    }
    let (_, data_start, declared) = *chunks
        .iter()
        .find(|c| &c.0 == b"data")
        .filter(|c| c.1 <= b.len())
        .ok_or(WavError::Missing { chunk: "data" })?;
    let data_len = declared.min(b.len() - data_start);
    let header = Header {
        rate,
        channels,
        bits,
        encoding,
        data_start,
        data_len,
    };
    let seconds = header.seconds();
    if seconds > MAX_SECONDS {
        return Err(WavError::TooLong { seconds });
    }
    Ok(header)
}

/// A checked recording, decoded to mono samples in [−1, 1].
#[derive(Debug, Clone, PartialEq)]
pub struct Recording {
    /// Samples per second.
    pub rate: u32,
    /// The samples, channels averaged.
    pub samples: Vec<f32>,
}

impl Recording {
    /// Checks `b` ([`parse`]) and decodes its samples.
    pub fn decode(b: &[u8]) -> Result<Recording, WavError> {
        let h = parse(b)?;
        let width = usize::from(h.bits / 8);
        let frame = width * usize::from(h.channels);
        let data = &b[h.data_start..h.data_start + h.data_len];
        let sample = |s: &[u8]| -> f32 {
            match (h.encoding, width) {
                (Encoding::Float, _) => {
                    let v = f32::from_le_bytes([s[0], s[1], s[2], s[3]]);
                    if v.is_finite() {
                        v.clamp(-1.0, 1.0)
                    } else {
                        0.0
                    }
                }
                (_, 1) => (f32::from(s[0]) - 128.0) / 128.0,
                (_, 2) => f32::from(i16::from_le_bytes([s[0], s[1]])) / 32_768.0,
                (_, 3) => (i32::from_le_bytes([0, s[0], s[1], s[2]]) >> 8) as f32 / 8_388_608.0,
                _ => i32::from_le_bytes([s[0], s[1], s[2], s[3]]) as f32 / 2_147_483_648.0,
            }
        };
        let samples = data
            .chunks_exact(frame)
            .map(|f| {
                let sum: f32 = f.chunks_exact(width).map(sample).sum();
                sum / f32::from(h.channels)
            })
            .collect();
        Ok(Recording {
            rate: h.rate,
            samples,
        })
    }

    /// The recording at `rate` Hz: a windowed-sinc (Hann, 16 zero crossings a side) low-pass at
    /// the lower Nyquist frequency, evaluated at each output instant from a table of the kernel
    /// (512 steps per zero crossing, interpolated linearly): 15 s at 48 kHz take some tens of
    /// milliseconds.
    pub fn resample(&self, rate: u32) -> Recording {
        if rate == self.rate || self.samples.is_empty() {
            return Recording {
                rate,
                samples: self.samples.clone(),
            };
        }
        const HALF: f64 = 16.0;
        const STEPS: f64 = 512.0;
        let table: Vec<f64> = (0..=(HALF * STEPS) as usize + 1)
            .map(|i| {
                let x = i as f64 / STEPS;
                let sinc = if i == 0 {
                    1.0
                } else {
                    (std::f64::consts::PI * x).sin() / (std::f64::consts::PI * x)
                };
                let hann = 0.5 + 0.5 * (std::f64::consts::PI * x.min(HALF) / HALF).cos();
                sinc * hann
            })
            .collect();
        let kernel = |x: f64| {
            let p = x.abs() * STEPS;
            let i = p as usize;
            let f = p - i as f64;
            table[i] * (1.0 - f) + table[i + 1] * f
        };
        let ratio = f64::from(rate) / f64::from(self.rate);
        // Downsampling: the cut-off moves down with the output's Nyquist frequency.
        let cutoff = ratio.min(1.0);
        let reach = (HALF / cutoff).ceil() as i64;
        let n_out = (self.samples.len() as f64 * ratio).floor() as usize;
        let last = self.samples.len() as i64 - 1;
        let samples = (0..n_out)
            .map(|j| {
                let t = j as f64 / ratio;
                let centre = t.floor() as i64;
                let mut acc = 0.0;
                for k in (centre - reach + 1).max(0)..=(centre + reach).min(last) {
                    let x = (t - k as f64) * cutoff;
                    if x.abs() < HALF {
                        acc += f64::from(self.samples[k as usize]) * kernel(x);
                    }
                }
                (acc * cutoff) as f32
            })
            .collect();
        Recording { rate, samples }
    }

    /// The recording scaled so that its peak is at `db` dB of full scale (silence stays silent):
    /// microphones and browsers differ, and the decoder's grammar search is sensitive to level.
    pub fn normalise(mut self, db: f32) -> Recording {
        let peak = self.samples.iter().fold(0.0f32, |m, s| m.max(s.abs()));
        if peak > 1e-6 {
            let gain = 10f32.powf(db / 20.0) / peak;
            for s in &mut self.samples {
                *s *= gain;
            }
        }
        self
    }

    /// As a 16-bit mono WAV file.
    pub fn to_wav(&self) -> Vec<u8> {
        let data: Vec<u8> = self
            .samples
            .iter()
            .flat_map(|s| ((s.clamp(-1.0, 1.0) * 32_767.0).round() as i16).to_le_bytes())
            .collect();
        pcm16_wav(self.rate, 1, &data)
    }

    /// The 16 kHz, 16-bit mono file, peak at −3 dB, that the recogniser reads: at most
    /// [`MAX_DECODER_WAV`] bytes.
    pub fn to_decoder_wav(&self) -> Vec<u8> {
        self.resample(DECODE_RATE).normalise(-3.0).to_wav()
    }
}

/// A 16-bit PCM WAV of `data` (interleaved samples).
pub fn pcm16_wav(rate: u32, channels: u16, data: &[u8]) -> Vec<u8> {
    let mut w = Vec::with_capacity(44 + data.len());
    w.extend_from_slice(b"RIFF");
    w.extend_from_slice(&(36 + data.len() as u32).to_le_bytes());
    w.extend_from_slice(b"WAVEfmt ");
    w.extend_from_slice(&16u32.to_le_bytes());
    w.extend_from_slice(&1u16.to_le_bytes());
    w.extend_from_slice(&channels.to_le_bytes());
    w.extend_from_slice(&rate.to_le_bytes());
    w.extend_from_slice(&(rate * u32::from(channels) * 2).to_le_bytes());
    w.extend_from_slice(&(channels * 2).to_le_bytes());
    w.extend_from_slice(&16u16.to_le_bytes());
    w.extend_from_slice(b"data");
    w.extend_from_slice(&(data.len() as u32).to_le_bytes());
    w.extend_from_slice(data);
    w
}

/// Gives a WAV file the RIFF size and `data` size of the bytes it holds (a streamed WAV, as
/// espeak-ng writes to standard output, declares about 2 GiB), cutting a last partial sample
/// frame. `None` if `b` is not a RIFF/WAVE file with a `fmt ` and a `data` chunk.
pub fn fix_sizes(mut b: Vec<u8>) -> Option<Vec<u8>> {
    let chunks = chunks(&b).ok()?;
    let (_, fmt, _) = *chunks
        .iter()
        .find(|c| &c.0 == b"fmt ")
        .filter(|c| c.2 >= 16 && c.1 + 16 <= b.len())?;
    let align = usize::from(u16_at(&b, fmt + 12)).max(1);
    let (_, start, declared) = *chunks
        .iter()
        .find(|c| &c.0 == b"data")
        .filter(|c| c.1 <= b.len())?;
    let mut len = declared.min(b.len() - start);
    len -= len % align;
    b.truncate(start + len);
    let data = u32::try_from(len).ok()?;
    let riff = u32::try_from(b.len() - 8).ok()?;
    b[start - 4..start].copy_from_slice(&data.to_le_bytes());
    b[4..8].copy_from_slice(&riff.to_le_bytes());
    Some(b)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tone(rate: u32, hz: f64, seconds: f64) -> Recording {
        let n = (f64::from(rate) * seconds) as usize;
        Recording {
            rate,
            samples: (0..n)
                .map(|k| {
                    (0.5 * (2.0 * std::f64::consts::PI * hz * k as f64 / f64::from(rate)).sin())
                        as f32
                })
                .collect(),
        }
    }

    #[test]
    fn a_written_wav_reads_back() {
        let t = tone(16_000, 440.0, 0.5);
        let back = Recording::decode(&t.to_wav()).expect("reads");
        assert_eq!(back.rate, 16_000);
        assert_eq!(back.samples.len(), t.samples.len());
        let err = t
            .samples
            .iter()
            .zip(&back.samples)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0f32, f32::max);
        assert!(err < 1e-4, "{err}");
    }

    #[test]
    fn the_header_is_checked_before_the_samples() {
        let mut w = tone(16_000, 440.0, 0.1).to_wav();
        w[24..28].copy_from_slice(&8u32.to_le_bytes());
        assert_eq!(parse(&w), Err(WavError::Rate { rate: 8 }));
        assert_eq!(parse(b"RIFX0000WAVE"), Err(WavError::NotRiff));
        let long = tone(8_000, 100.0, 16.0).to_wav();
        assert!(matches!(parse(&long), Err(WavError::TooLong { .. })));
        let mut short = tone(16_000, 440.0, 0.1).to_wav();
        short.truncate(40);
        assert_eq!(parse(&short), Err(WavError::Missing { chunk: "data" }));
    }

    #[test]
    fn resampling_keeps_a_tone_and_its_length() {
        for rate in [8_000, 22_050, 44_100, 48_000] {
            let r = tone(rate, 440.0, 1.0).resample(16_000);
            assert_eq!(r.samples.len(), 16_000, "{rate}");
            // The tone keeps its amplitude away from the edges.
            let peak = r.samples[1000..15_000]
                .iter()
                .fold(0.0f32, |m, s| m.max(s.abs()));
            assert!((peak - 0.5).abs() < 0.02, "{rate}: {peak}");
            // And its frequency: zero crossings of 440 Hz over 14 000 samples.
            let crossings = r.samples[1000..15_000]
                .windows(2)
                .filter(|w| (w[0] < 0.0) != (w[1] < 0.0))
                .count();
            let hz = crossings as f64 / 2.0 / (14_000.0 / 16_000.0);
            assert!((hz - 440.0).abs() < 3.0, "{rate}: {hz}");
        }
        // Above the new Nyquist frequency: filtered out, not folded back.
        let r = tone(48_000, 12_000.0, 0.5).resample(16_000);
        let peak = r.samples[200..7800]
            .iter()
            .fold(0.0f32, |m, s| m.max(s.abs()));
        assert!(peak < 0.02, "{peak}");
    }

    #[test]
    fn a_streamed_header_gets_the_sizes_of_its_bytes() {
        let mut w = tone(22_050, 300.0, 0.2).to_wav();
        w[4..8].copy_from_slice(&0x7FFF_F024u32.to_le_bytes());
        w[40..44].copy_from_slice(&0x7FFF_F000u32.to_le_bytes());
        w.push(7); // half a sample
        let fixed = fix_sizes(w).expect("a WAV");
        assert_eq!(u32_at(&fixed, 4) as usize, fixed.len() - 8);
        assert_eq!(u32_at(&fixed, 40) as usize, fixed.len() - 44);
        assert_eq!((fixed.len() - 44) % 2, 0);
        assert_eq!(fix_sizes(b"RIFF-fake-wav".to_vec()), None);
    }
}
