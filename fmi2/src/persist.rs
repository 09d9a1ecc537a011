//! Byte-level save/load of a model's internal state.
//!
//! `fmi2SerializeFMUstate` must capture *everything* that influences the continuation of a
//! simulation: integrator states, filter memories, random-generator states, network weights.
//! Every model struct implements [`Persist`] by writing its fields in a fixed order; the FMI
//! layer wraps the bytes in a versioned, length- and checksum-protected envelope.
//!
//! Floating-point values are stored by their IEEE-754 bit pattern (`f64::to_bits`), so a
//! restored state continues bit for bit.

use std::fmt;

/// A failure to read a serialized state: truncated data, an impossible length, a bad tag.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct StateError(pub String);

impl fmt::Display for StateError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for StateError {}

/// Appends little-endian fields to a byte buffer.
#[derive(Debug, Default, Clone)]
pub struct StateWriter {
    buf: Vec<u8>,
}

impl StateWriter {
    pub fn new() -> Self {
        Self::default()
    }
    pub fn u64(&mut self, v: u64) {
        self.buf.extend_from_slice(&v.to_le_bytes());
    }
    pub fn u32(&mut self, v: u32) {
        self.buf.extend_from_slice(&v.to_le_bytes());
    }
    pub fn i32(&mut self, v: i32) {
        self.buf.extend_from_slice(&v.to_le_bytes());
    }
    pub fn f64(&mut self, v: f64) {
        self.u64(v.to_bits());
    }
    pub fn bool(&mut self, v: bool) {
        self.buf.push(u8::from(v));
    }
    pub fn bytes(&mut self, v: &[u8]) {
        self.u64(v.len() as u64);
        self.buf.extend_from_slice(v);
    }
    pub fn str(&mut self, v: &str) {
        self.bytes(v.as_bytes());
    }
    /// Writes any [`Persist`] value (convenience for `value.save(self)`).
    pub fn put<T: Persist + ?Sized>(&mut self, v: &T) {
        v.save(self);
    }
    pub fn len(&self) -> usize {
        self.buf.len()
    }
    pub fn is_empty(&self) -> bool {
        self.buf.is_empty()
    }
    pub fn into_bytes(self) -> Vec<u8> {
        self.buf
    }
}

/// Reads the fields written by [`StateWriter`], failing cleanly on truncated input.
#[derive(Debug, Clone)]
pub struct StateReader<'a> {
    data: &'a [u8],
    pos: usize,
}

impl<'a> StateReader<'a> {
    pub fn new(data: &'a [u8]) -> Self {
        Self { data, pos: 0 }
    }

    fn take(&mut self, n: usize, what: &str) -> Result<&'a [u8], StateError> {
        let remaining = self.data.len() - self.pos;
        if n > remaining {
            return Err(StateError(format!(
                "The serialized state ends after {} bytes while reading {what} ({n} bytes needed, {remaining} left).",
                self.data.len()
            )));
        }
        let s = &self.data[self.pos..self.pos + n];
        self.pos += n;
        Ok(s)
    }

    pub fn u64(&mut self) -> Result<u64, StateError> {
        let b = self.take(8, "a 64-bit field")?;
        Ok(u64::from_le_bytes(b.try_into().expect("8 bytes")))
    }
    pub fn u32(&mut self) -> Result<u32, StateError> {
        let b = self.take(4, "a 32-bit field")?;
        Ok(u32::from_le_bytes(b.try_into().expect("4 bytes")))
    }
    pub fn i32(&mut self) -> Result<i32, StateError> {
        let b = self.take(4, "a 32-bit field")?;
        Ok(i32::from_le_bytes(b.try_into().expect("4 bytes")))
    }
    pub fn f64(&mut self) -> Result<f64, StateError> {
        Ok(f64::from_bits(self.u64()?))
    }
    pub fn bool(&mut self) -> Result<bool, StateError> {
        match self.take(1, "a Boolean")?[0] {
            0 => Ok(false),
            1 => Ok(true),
            other => Err(StateError(format!(
                "A Boolean field at byte {} holds {other}, which is neither 0 nor 1.",
                self.pos - 1
            ))),
        }
    }
    /// Reads a length prefix and checks that `elem_size * len` bytes can follow.
    pub fn len_prefix(&mut self, elem_size: usize) -> Result<usize, StateError> {
        let n = self.u64()?;
        let remaining = (self.data.len() - self.pos) as u64;
        if n.saturating_mul(elem_size.max(1) as u64) > remaining {
            return Err(StateError(format!(
                "A length field says {n} elements of {elem_size} bytes follow, but only {remaining} bytes are left."
            )));
        }
        Ok(n as usize)
    }
    pub fn bytes(&mut self) -> Result<&'a [u8], StateError> {
        let n = self.len_prefix(1)?;
        self.take(n, "a byte string")
    }
    pub fn string(&mut self) -> Result<String, StateError> {
        let b = self.bytes()?;
        String::from_utf8(b.to_vec())
            .map_err(|_| StateError("A string field is not valid UTF-8.".into()))
    }
    /// Loads any [`Persist`] value in place (convenience for `value.load(self)`).
    pub fn get<T: Persist + ?Sized>(&mut self, v: &mut T) -> Result<(), StateError> {
        v.load(self)
    }
    pub fn remaining(&self) -> usize {
        self.data.len() - self.pos
    }
    /// Fails unless every byte was consumed (trailing bytes mean a format mismatch).
    pub fn finish(&self) -> Result<(), StateError> {
        if self.remaining() != 0 {
            return Err(StateError(format!(
                "The serialized state has {} unexpected trailing bytes after the model state.",
                self.remaining()
            )));
        }
        Ok(())
    }
}

/// A value whose complete internal state can be written and read back bit for bit.
///
/// `load` may leave `self` partially overwritten when it fails; callers that need atomicity
/// (the FMI layer does) load into a clone and swap it in on success.
pub trait Persist {
    fn save(&self, w: &mut StateWriter);
    fn load(&mut self, r: &mut StateReader<'_>) -> Result<(), StateError>;
}

impl Persist for f64 {
    fn save(&self, w: &mut StateWriter) {
        w.f64(*self)
    }
    fn load(&mut self, r: &mut StateReader<'_>) -> Result<(), StateError> {
        *self = r.f64()?;
        Ok(())
    }
}

impl Persist for u64 {
    fn save(&self, w: &mut StateWriter) {
        w.u64(*self)
    }
    fn load(&mut self, r: &mut StateReader<'_>) -> Result<(), StateError> {
        *self = r.u64()?;
        Ok(())
    }
}

impl Persist for u32 {
    fn save(&self, w: &mut StateWriter) {
        w.u32(*self)
    }
    fn load(&mut self, r: &mut StateReader<'_>) -> Result<(), StateError> {
        *self = r.u32()?;
        Ok(())
    }
}

impl Persist for i32 {
    fn save(&self, w: &mut StateWriter) {
        w.i32(*self)
    }
    fn load(&mut self, r: &mut StateReader<'_>) -> Result<(), StateError> {
        *self = r.i32()?;
        Ok(())
    }
}

impl Persist for usize {
    fn save(&self, w: &mut StateWriter) {
        w.u64(*self as u64)
    }
    fn load(&mut self, r: &mut StateReader<'_>) -> Result<(), StateError> {
        let v = r.u64()?;
        *self = usize::try_from(v)
            .map_err(|_| StateError(format!("An index field holds {v}, too large here.")))?;
        Ok(())
    }
}

impl Persist for bool {
    fn save(&self, w: &mut StateWriter) {
        w.bool(*self)
    }
    fn load(&mut self, r: &mut StateReader<'_>) -> Result<(), StateError> {
        *self = r.bool()?;
        Ok(())
    }
}

impl<T: Persist, const N: usize> Persist for [T; N] {
    fn save(&self, w: &mut StateWriter) {
        for v in self {
            v.save(w);
        }
    }
    fn load(&mut self, r: &mut StateReader<'_>) -> Result<(), StateError> {
        for v in self {
            v.load(r)?;
        }
        Ok(())
    }
}

/// Vectors are stored with their length; loading replaces the contents and the length.
impl<T: Persist + Default> Persist for Vec<T> {
    fn save(&self, w: &mut StateWriter) {
        w.u64(self.len() as u64);
        for v in self {
            v.save(w);
        }
    }
    fn load(&mut self, r: &mut StateReader<'_>) -> Result<(), StateError> {
        let n = r.len_prefix(1)?;
        self.clear();
        self.reserve(n);
        for _ in 0..n {
            let mut v = T::default();
            v.load(r)?;
            self.push(v);
        }
        Ok(())
    }
}

impl<T: Persist + Default> Persist for Option<T> {
    fn save(&self, w: &mut StateWriter) {
        match self {
            Some(v) => {
                w.bool(true);
                v.save(w);
            }
            None => w.bool(false),
        }
    }
    fn load(&mut self, r: &mut StateReader<'_>) -> Result<(), StateError> {
        if r.bool()? {
            let mut v = T::default();
            v.load(r)?;
            *self = Some(v);
        } else {
            *self = None;
        }
        Ok(())
    }
}

/// Implements [`Persist`] for a struct by saving and loading the listed fields in order.
///
/// ```ignore
/// persist_fields!(Eso { z, u_prev });
/// ```
#[macro_export]
macro_rules! persist_fields {
    ($ty:ty { $($field:ident),* $(,)? }) => {
        impl $crate::persist::Persist for $ty {
            fn save(&self, w: &mut $crate::persist::StateWriter) {
                $( $crate::persist::Persist::save(&self.$field, w); )*
            }
            fn load(
                &mut self,
                r: &mut $crate::persist::StateReader<'_>,
            ) -> ::std::result::Result<(), $crate::persist::StateError> {
                $( $crate::persist::Persist::load(&mut self.$field, r)?; )*
                Ok(())
            }
        }
    };
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Default, Debug, PartialEq, Clone)]
    struct Demo {
        a: f64,
        b: [f64; 3],
        c: Vec<f64>,
        d: bool,
        e: u64,
    }
    persist_fields!(Demo { a, b, c, d, e });

    #[test]
    fn round_trip_is_bit_exact() {
        let v = Demo {
            a: -0.0,
            b: [f64::MIN_POSITIVE, 1.0 / 3.0, -7.5e300],
            c: vec![1.0, 2.0, f64::EPSILON],
            d: true,
            e: u64::MAX,
        };
        let mut w = StateWriter::new();
        v.save(&mut w);
        let bytes = w.into_bytes();
        let mut back = Demo::default();
        let mut r = StateReader::new(&bytes);
        back.load(&mut r).unwrap();
        r.finish().unwrap();
        assert_eq!(back.a.to_bits(), v.a.to_bits());
        assert_eq!(back, v);
    }

    #[test]
    fn every_truncation_fails() {
        let v = Demo {
            c: vec![1.0; 4],
            ..Default::default()
        };
        let mut w = StateWriter::new();
        v.save(&mut w);
        let bytes = w.into_bytes();
        for n in 0..bytes.len() {
            let mut back = Demo::default();
            let mut r = StateReader::new(&bytes[..n]);
            assert!(
                back.load(&mut r).is_err(),
                "truncation to {n} bytes accepted"
            );
        }
    }

    #[test]
    fn absurd_length_is_refused_without_allocating() {
        let mut w = StateWriter::new();
        w.u64(u64::MAX / 2);
        let bytes = w.into_bytes();
        let mut v: Vec<f64> = Vec::new();
        let err = v.load(&mut StateReader::new(&bytes)).unwrap_err();
        assert!(err.0.contains("length field"), "{err}");
    }
}
