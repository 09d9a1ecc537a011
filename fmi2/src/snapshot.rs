//! FMU states (`fmi2GetFMUstate` …) and their serialized form.
//!
//! A snapshot holds the whole instance: state-machine state, time, every variable value and the
//! model's complete internal state. The serialized form is
//!
//! ```text
//! "QFMUSTAT"  8 bytes   magic
//! version     u32       FORMAT_VERSION
//! model       u64       FNV-1a hash of the FMU's GUID (another model's or interface's state is refused)
//! length      u64       length of the payload
//! payload     …         the snapshot (see `write_payload`)
//! checksum    u64       FNV-1a over everything before it
//! ```
//!
//! FNV-1a maps every single-byte change of its input to a different hash (each step is a
//! bijection of the running state), so any one corrupted byte is detected for certain, and
//! random multi-byte damage with probability 1 − 2⁻⁶⁴.

use crate::model::Model;
use crate::persist::{StateReader, StateWriter};
use crate::states::State;
use crate::variables::Values;

pub const MAGIC: &[u8; 8] = b"QFMUSTAT";
pub const FORMAT_VERSION: u32 = 1;
/// Bytes before the payload: magic, version, model tag, payload length.
pub const HEADER_LEN: usize = 8 + 4 + 8 + 8;
/// Bytes after the payload: the checksum.
pub const TRAILER_LEN: usize = 8;

/// A complete copy of an instance's state.
#[derive(Debug, Clone)]
pub struct Snapshot<M: Model> {
    pub state: State,
    pub time: f64,
    pub start_time: f64,
    pub stop_time: Option<f64>,
    pub last_successful_time: f64,
    pub outputs_stale: bool,
    pub values: Values,
    pub model: M,
}

/// 64-bit FNV-1a.
pub fn fnv1a(data: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in data {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

fn model_tag<M: Model>() -> u64 {
    fnv1a(crate::model::guid_of(M::info()).as_str().as_bytes())
}

pub fn serialize<M: Model>(s: &Snapshot<M>) -> Vec<u8> {
    let mut p = StateWriter::new();
    p.u32(s.state as u32);
    p.f64(s.time);
    p.f64(s.start_time);
    p.bool(s.stop_time.is_some());
    p.f64(s.stop_time.unwrap_or(0.0));
    p.f64(s.last_successful_time);
    p.bool(s.outputs_stale);
    p.u64(s.values.real.len() as u64);
    for v in &s.values.real {
        p.f64(*v);
    }
    p.u64(s.values.integer.len() as u64);
    for v in &s.values.integer {
        p.i32(*v);
    }
    p.u64(s.values.boolean.len() as u64);
    for v in &s.values.boolean {
        p.bool(*v);
    }
    p.put(&s.model);
    seal::<M>(&p.into_bytes())
}

/// Wraps a payload in the envelope of model `M` (magic, version, model tag, length, checksum),
/// as [`serialize`] does. Public for the fuzz targets, which feed arbitrary payloads through
/// a valid envelope so that the payload parser, not only the checksum check, is exercised.
pub fn seal<M: Model>(payload: &[u8]) -> Vec<u8> {
    let mut out = Vec::with_capacity(HEADER_LEN + payload.len() + TRAILER_LEN);
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
    out.extend_from_slice(&model_tag::<M>().to_le_bytes());
    out.extend_from_slice(&(payload.len() as u64).to_le_bytes());
    out.extend_from_slice(payload);
    let sum = fnv1a(&out);
    out.extend_from_slice(&sum.to_le_bytes());
    out
}

fn u64_at(b: &[u8], at: usize) -> u64 {
    u64::from_le_bytes(b[at..at + 8].try_into().expect("8 bytes"))
}

/// Checks the envelope and parses the snapshot; the caller's instance is not touched.
pub fn deserialize<M: Model>(b: &[u8]) -> Result<Snapshot<M>, String> {
    let info = M::info();
    if b.len() < HEADER_LEN + TRAILER_LEN {
        return Err(format!(
            "the serialized state has {} bytes, fewer than the {} of an empty envelope.",
            b.len(),
            HEADER_LEN + TRAILER_LEN
        ));
    }
    if &b[..8] != MAGIC {
        return Err("the data does not start with the FMU-state marker QFMUSTAT; it is not a state serialized by this FMU.".into());
    }
    let version = u32::from_le_bytes(b[8..12].try_into().expect("4 bytes"));
    if version != FORMAT_VERSION {
        return Err(format!(
            "the serialized state has format version {version}, but this FMU reads version {FORMAT_VERSION}."
        ));
    }
    let len = u64_at(b, 20);
    let expected = (b.len() - HEADER_LEN - TRAILER_LEN) as u64;
    if len != expected {
        return Err(format!(
            "the serialized state declares a payload of {len} bytes but carries {expected} (truncated or padded)."
        ));
    }
    let stored = u64_at(b, b.len() - TRAILER_LEN);
    let computed = fnv1a(&b[..b.len() - TRAILER_LEN]);
    if stored != computed {
        return Err(format!(
            "the checksum of the serialized state is {stored:#018x} but its contents hash to {computed:#018x}: the data is corrupted."
        ));
    }
    let tag = u64_at(b, 12);
    if tag != model_tag::<M>() {
        return Err(format!(
            "the serialized state belongs to another model or interface version (tag {tag:#018x}), not to {} with GUID {}.",
            info.model_identifier,
            crate::model::guid_of(info)
        ));
    }
    let payload = &b[HEADER_LEN..b.len() - TRAILER_LEN];
    let mut r = StateReader::new(payload);
    let e = |err: crate::persist::StateError| err.0;
    let state_bits = r.u32().map_err(e)?;
    let state = State::from_bits(state_bits)
        .filter(|s| !matches!(s, State::Fatal | State::StepInProgress))
        .ok_or_else(|| format!("the serialized state-machine state {state_bits} is not valid."))?;
    let time = r.f64().map_err(e)?;
    let start_time = r.f64().map_err(e)?;
    let has_stop = r.bool().map_err(e)?;
    let stop = r.f64().map_err(e)?;
    let last_successful_time = r.f64().map_err(e)?;
    let outputs_stale = r.bool().map_err(e)?;
    let mut values = Values::from_start(info.variables);
    let n = r.u64().map_err(e)? as usize;
    if n != values.real.len() {
        return Err(format!(
            "the serialized state has {n} Real values but the model has {}.",
            values.real.len()
        ));
    }
    for v in values.real.iter_mut() {
        *v = r.f64().map_err(e)?;
    }
    let n = r.u64().map_err(e)? as usize;
    if n != values.integer.len() {
        return Err(format!(
            "the serialized state has {n} Integer values but the model has {}.",
            values.integer.len()
        ));
    }
    for v in values.integer.iter_mut() {
        *v = r.i32().map_err(e)?;
    }
    let n = r.u64().map_err(e)? as usize;
    if n != values.boolean.len() {
        return Err(format!(
            "the serialized state has {n} Boolean values but the model has {}.",
            values.boolean.len()
        ));
    }
    for v in values.boolean.iter_mut() {
        *v = r.bool().map_err(e)?;
    }
    let model = M::restore(&values, start_time, &mut r)
        .map_err(|err| format!("the model state could not be read: {err}"))?;
    r.finish().map_err(e)?;
    if !(time.is_finite() && start_time.is_finite() && last_successful_time.is_finite()) {
        return Err("the serialized times are not finite.".into());
    }
    Ok(Snapshot {
        state,
        time,
        start_time,
        stop_time: has_stop.then_some(stop),
        last_successful_time,
        outputs_stale,
        values,
        model,
    })
}
