//! Bounded sequences: postcard sequences with a compile-time length limit. See the module docs of [`super`].

use super::*;

/// Bytes of postcard's varint of `n`.
pub(super) const fn varint_len(mut n: usize) -> usize {
    let mut k = 1;
    while n >= 0x80 {
        n >>= 7;
        k += 1;
    }
    k
}

/// A postcard sequence of at most `N` items. Decoding an over-long sequence
/// does not fail in postcard: the extra items are read and dropped and their
/// count kept, so validation can report [`Error::CapacityExceeded`] with the
/// number requested.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct Bounded<T, const N: usize> {
    items: heapless::Vec<T, N>,
    requested: usize,
}

impl<T, const N: usize> Bounded<T, N> {
    pub(super) const fn new() -> Self {
        Bounded {
            items: heapless::Vec::new(),
            requested: 0,
        }
    }
    /// Appends (capacity was checked by the caller's source).
    pub(super) fn push(&mut self, v: T) {
        self.requested += 1;
        let _ = self.items.push(v);
    }
    pub(super) fn from_iter(it: impl IntoIterator<Item = T>) -> Self {
        let mut b = Self::new();
        for v in it {
            b.push(v);
        }
        b
    }
    /// The items, or the capacity error naming `what`.
    pub(super) fn get(&self, what: Item) -> Result<&[T], Error> {
        if self.requested > N {
            Err(Error::CapacityExceeded {
                what,
                limit: N,
                requested: self.requested,
            })
        } else {
            Ok(&self.items)
        }
    }
}

impl<T: Serialize, const N: usize> Serialize for Bounded<T, N> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_seq(self.items.iter())
    }
}

impl<'de, T: Deserialize<'de>, const N: usize> Deserialize<'de> for Bounded<T, N> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V<T, const N: usize>(core::marker::PhantomData<T>);
        impl<'de, T: Deserialize<'de>, const N: usize> Visitor<'de> for V<T, N> {
            type Value = Bounded<T, N>;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("a sequence")
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Self::Value, A::Error> {
                // Every item takes at least one byte, so a huge length field
                // ends at the end of the payload.
                let mut b = Bounded::new();
                while let Some(v) = seq.next_element::<T>()? {
                    b.push(v);
                }
                Ok(b)
            }
        }
        d.deserialize_seq(V::<T, N>(core::marker::PhantomData))
    }
}

impl<T: MaxSize, const N: usize> MaxSize for Bounded<T, N> {
    const POSTCARD_MAX_SIZE: usize = varint_len(N) + N * T::POSTCARD_MAX_SIZE;
}

/// Borrowed bytes of at most `N` (decoded without a copy).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Bytes<'a, const N: usize>(pub(super) &'a [u8]);

impl<const N: usize> Serialize for Bytes<'_, N> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_bytes(self.0)
    }
}

impl<'de: 'a, 'a, const N: usize> Deserialize<'de> for Bytes<'a, N> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V<const N: usize>;
        impl<'de, const N: usize> Visitor<'de> for V<N> {
            type Value = Bytes<'de, N>;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("bytes")
            }
            fn visit_borrowed_bytes<E: serde::de::Error>(
                self,
                v: &'de [u8],
            ) -> Result<Self::Value, E> {
                Ok(Bytes(v))
            }
        }
        d.deserialize_bytes(V::<N>)
    }
}

impl<const N: usize> MaxSize for Bytes<'_, N> {
    const POSTCARD_MAX_SIZE: usize = varint_len(N) + N;
}
