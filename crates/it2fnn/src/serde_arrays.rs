//! Serde for const-generic arrays without `alloc` (serde itself implements
//! arrays only up to a fixed length, not for a generic `N`).

use core::fmt;
use core::marker::PhantomData;
use serde::de::{Deserialize, Deserializer, Error, SeqAccess, Visitor};
use serde::ser::{Serialize, SerializeTuple, Serializer};

/// Serializes `[T; N]` as a sequence of `N` elements.
pub(crate) fn serialize<S: Serializer, T: Serialize, const N: usize>(
    a: &[T; N],
    s: S,
) -> Result<S::Ok, S::Error> {
    let mut t = s.serialize_tuple(N)?;
    for x in a {
        t.serialize_element(x)?;
    }
    t.end()
}

struct ArrayVisitor<T, const N: usize>(PhantomData<T>);

impl<'de, T: Deserialize<'de> + Copy + Default, const N: usize> Visitor<'de>
    for ArrayVisitor<T, N>
{
    type Value = [T; N];
    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "a sequence of {N} elements")
    }
    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<[T; N], A::Error> {
        let mut out = [T::default(); N];
        for (k, slot) in out.iter_mut().enumerate() {
            *slot = seq
                .next_element()?
                .ok_or_else(|| A::Error::invalid_length(k, &self))?;
        }
        if seq.next_element::<T>()?.is_some() {
            return Err(A::Error::invalid_length(N + 1, &self));
        }
        Ok(out)
    }
}

/// Deserializes `[T; N]` from a sequence of exactly `N` elements.
pub(crate) fn deserialize<'de, D: Deserializer<'de>, T, const N: usize>(
    d: D,
) -> Result<[T; N], D::Error>
where
    T: Deserialize<'de> + Copy + Default,
{
    d.deserialize_tuple(N, ArrayVisitor::<T, N>(PhantomData))
}

/// The same for a nested array `[[T; J]; I]` (a sequence of `I` rows).
pub(crate) mod nested {
    use super::*;

    #[derive(Clone, Copy)]
    struct Row<T, const J: usize>([T; J]);

    impl<T: Copy + Default, const J: usize> Default for Row<T, J> {
        fn default() -> Self {
            Row([T::default(); J])
        }
    }

    impl<T: Serialize, const J: usize> Serialize for Row<T, J> {
        fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
            super::serialize(&self.0, s)
        }
    }

    impl<'de, T: Deserialize<'de> + Copy + Default, const J: usize> Deserialize<'de> for Row<T, J> {
        fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
            super::deserialize(d).map(Row)
        }
    }

    pub(crate) fn serialize<S: Serializer, T: Serialize + Copy, const I: usize, const J: usize>(
        a: &[[T; J]; I],
        s: S,
    ) -> Result<S::Ok, S::Error> {
        let mut t = s.serialize_tuple(I)?;
        for row in a {
            t.serialize_element(&Row(*row))?;
        }
        t.end()
    }

    pub(crate) fn deserialize<'de, D: Deserializer<'de>, T, const I: usize, const J: usize>(
        d: D,
    ) -> Result<[[T; J]; I], D::Error>
    where
        T: Deserialize<'de> + Copy + Default,
    {
        let rows: [Row<T, J>; I] = super::deserialize(d)?;
        let mut out = [[T::default(); J]; I];
        for (o, r) in out.iter_mut().zip(rows.iter()) {
            *o = r.0;
        }
        Ok(out)
    }
}
