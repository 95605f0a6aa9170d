//! Little-endian byte format for a network's parameters and its Adam state.
//!
//! Layout (all integers and floats little-endian):
//!
//! | bytes | field |
//! |---|---|
//! | 8 | magic `b"SRDQNNET"` |
//! | 4 | format version `u32` = 1 |
//! | 8 | architecture fingerprint `u64` ([`QNetwork::fingerprint`]) |
//! | 8 | parameter count `n` (`u64`) |
//! | 1 | 1 if Adam state follows the parameters, else 0 |
//! | 4·n | parameters `f32` |
//! | if Adam: 8 + 4·8 + 8·n | step `u64`, lr, β₁, β₂, ε (`f64`), `exp_avg` and `exp_avg_sq` (`f32`) |
//! | 8 | FNV-1a 64 checksum of all preceding bytes |
//!
//! Decoding checks every length, the magic, version, fingerprint and checksum, and changes
//! nothing unless the whole input is valid.

use crate::optim::{Adam, AdamConfig};
use crate::{NnError, QNetwork};

const MAGIC: &[u8; 8] = b"SRDQNNET";
const VERSION: u32 = 1;

/// FNV-1a, 64 bit.
pub(crate) struct Fnv(u64);

impl Fnv {
    pub(crate) fn new() -> Self {
        Fnv(0xcbf2_9ce4_8422_2325)
    }
    pub(crate) fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 ^= b as u64;
            self.0 = self.0.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
    pub(crate) fn finish(&self) -> u64 {
        self.0
    }
}

/// Encodes the parameters of `net` and, if given, the state of its optimizer.
pub fn encode(net: &QNetwork, adam: Option<&Adam>) -> Vec<u8> {
    let n = net.num_params();
    let mut out = Vec::with_capacity(8 + 4 + 8 + 8 + 1 + 12 * n + 48 + 8);
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&VERSION.to_le_bytes());
    out.extend_from_slice(&net.fingerprint().to_le_bytes());
    out.extend_from_slice(&(n as u64).to_le_bytes());
    out.push(adam.is_some() as u8);
    for p in net.params() {
        out.extend_from_slice(&p.to_le_bytes());
    }
    if let Some(a) = adam {
        out.extend_from_slice(&a.step.to_le_bytes());
        for x in [a.config.lr, a.config.beta1, a.config.beta2, a.config.eps] {
            out.extend_from_slice(&x.to_le_bytes());
        }
        for x in a.m.iter().chain(&a.v) {
            out.extend_from_slice(&x.to_le_bytes());
        }
    }
    let mut h = Fnv::new();
    h.write(&out);
    out.extend_from_slice(&h.finish().to_le_bytes());
    out
}

struct Reader<'a> {
    bytes: &'a [u8],
    pos: usize,
}

impl<'a> Reader<'a> {
    fn take(&mut self, n: usize, what: &str) -> Result<&'a [u8], NnError> {
        if self.bytes.len() - self.pos < n {
            return Err(err(
                self.pos,
                format!(
                    "truncated: {what} needs {n} bytes, {} left",
                    self.bytes.len() - self.pos
                ),
            ));
        }
        let s = &self.bytes[self.pos..self.pos + n];
        self.pos += n;
        Ok(s)
    }
    fn u64(&mut self, what: &str) -> Result<u64, NnError> {
        Ok(u64::from_le_bytes(self.take(8, what)?.try_into().unwrap()))
    }
    fn f64(&mut self, what: &str) -> Result<f64, NnError> {
        Ok(f64::from_le_bytes(self.take(8, what)?.try_into().unwrap()))
    }
    fn f32s(&mut self, n: usize, what: &str, out: &mut Vec<f32>) -> Result<(), NnError> {
        let bytes = self.take(4 * n, what)?;
        out.clear();
        out.extend(
            bytes
                .chunks_exact(4)
                .map(|c| f32::from_le_bytes(c.try_into().unwrap())),
        );
        Ok(())
    }
}

fn err(offset: usize, reason: String) -> NnError {
    NnError::Decode { offset, reason }
}

/// What a byte string holds, decoded but not yet applied.
struct Decoded {
    params: Vec<f32>,
    adam: Option<Adam>,
}

fn decode_all(bytes: &[u8], net: &QNetwork) -> Result<Decoded, NnError> {
    if bytes.len() < 8 + 8 {
        return Err(err(0, format!("truncated: only {} bytes", bytes.len())));
    }
    let (body, sum) = bytes.split_at(bytes.len() - 8);
    let mut r = Reader {
        bytes: body,
        pos: 0,
    };
    if r.take(8, "magic")? != MAGIC {
        return Err(err(0, "bad magic (not an srdqn-nn state)".into()));
    }
    let version = u32::from_le_bytes(r.take(4, "version")?.try_into().unwrap());
    if version != VERSION {
        return Err(err(
            8,
            format!("unsupported version {version} (expected {VERSION})"),
        ));
    }
    let mut h = Fnv::new();
    h.write(body);
    let want = u64::from_le_bytes(sum.try_into().unwrap());
    if h.finish() != want {
        return Err(err(
            body.len(),
            "checksum mismatch (corrupted bytes)".into(),
        ));
    }
    let fp = r.u64("fingerprint")?;
    if fp != net.fingerprint() {
        return Err(err(
            12,
            "architecture fingerprint differs from the network's".into(),
        ));
    }
    let n = r.u64("parameter count")?;
    if n != net.num_params() as u64 {
        return Err(err(
            20,
            format!("{n} parameters, the network has {}", net.num_params()),
        ));
    }
    let n = n as usize;
    let flag_pos = r.pos;
    let has_adam = match r.take(1, "adam flag")?[0] {
        0 => false,
        1 => true,
        f => return Err(err(flag_pos, format!("adam flag must be 0 or 1, got {f}"))),
    };
    let mut params = Vec::new();
    r.f32s(n, "parameters", &mut params)?;
    let adam = if has_adam {
        let step = r.u64("adam step")?;
        let config = AdamConfig {
            lr: r.f64("adam lr")?,
            beta1: r.f64("adam beta1")?,
            beta2: r.f64("adam beta2")?,
            eps: r.f64("adam eps")?,
        };
        let mut a = Adam::new(0, config);
        a.step = step;
        r.f32s(n, "adam exp_avg", &mut a.m)?;
        r.f32s(n, "adam exp_avg_sq", &mut a.v)?;
        Some(a)
    } else {
        None
    };
    if r.pos != body.len() {
        return Err(err(r.pos, format!("{} trailing bytes", body.len() - r.pos)));
    }
    Ok(Decoded { params, adam })
}

/// Decodes `bytes` (from [`encode`]) into `net` and, when the bytes hold Adam state, into
/// `adam` (which must then be given). On any error nothing is changed.
pub fn decode_into(
    bytes: &[u8],
    net: &mut QNetwork,
    adam: Option<&mut Adam>,
) -> Result<(), NnError> {
    let d = decode_all(bytes, net)?;
    match (d.adam, adam) {
        (Some(src), Some(dst)) => *dst = src,
        (Some(_), None) => {
            return Err(err(
                28,
                "bytes hold Adam state but no optimizer was given".into(),
            ));
        }
        (None, Some(_)) => {
            return Err(err(
                28,
                "an optimizer was given but the bytes hold no Adam state".into(),
            ));
        }
        (None, None) => {}
    }
    net.params_mut().copy_from_slice(&d.params);
    Ok(())
}
