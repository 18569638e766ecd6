//! Tag texts of a PBF read: the file's distinct texts ([`Interner`]), tags as code pairs
//! ([`TagRuns`]) and a block's string table as the tags see it ([`BlockTexts`]).

use std::collections::{HashMap, HashSet};
use std::hash::{BuildHasherDefault, Hasher};

/// A fast, non-cryptographic hasher (the `FxHash` of rustc: a rotate, xor and multiply
/// per 8 bytes) for the reader's maps of tag texts and ids: `SipHash`, the standard
/// one, was a few percent of a whole read. A file crafted for collisions only slows
/// its own read.
#[derive(Default, Clone, Copy)]
pub(super) struct FxHasher(u64);

impl FxHasher {
    #[inline]
    fn add(&mut self, w: u64) {
        self.0 = (self.0.rotate_left(5) ^ w).wrapping_mul(0x51_7c_c1_b7_27_22_0a_95);
    }
}

impl Hasher for FxHasher {
    #[inline]
    fn write(&mut self, bytes: &[u8]) {
        let mut chunks = bytes.chunks_exact(8);
        for c in &mut chunks {
            self.add(u64::from_le_bytes(c.try_into().expect("8 bytes")));
        }
        let rest = chunks.remainder();
        if !rest.is_empty() {
            let mut w = [0u8; 8];
            w[..rest.len()].copy_from_slice(rest);
            self.add(u64::from_le_bytes(w));
        }
    }

    #[inline]
    fn write_u8(&mut self, i: u8) {
        self.add(u64::from(i));
    }

    #[inline]
    fn write_u64(&mut self, i: u64) {
        self.add(i);
    }

    #[inline]
    fn write_i64(&mut self, i: i64) {
        self.add(i as u64);
    }

    #[inline]
    fn write_usize(&mut self, i: usize) {
        self.add(i as u64);
    }

    #[inline]
    fn finish(&self) -> u64 {
        self.0
    }
}

/// A map hashed with [`FxHasher`].
pub(super) type FastMap<K, V> = HashMap<K, V, BuildHasherDefault<FxHasher>>;
/// A set hashed with [`FxHasher`].
pub(super) type FastSet<K> = HashSet<K, BuildHasherDefault<FxHasher>>;

/// Distinct texts and their codes, in order of first use.
#[derive(Default)]
pub(super) struct Interner {
    pub(super) codes: FastMap<String, u32>,
    pub(super) strings: Vec<String>,
}

impl Interner {
    pub(super) fn code(&mut self, s: &str) -> u32 {
        if let Some(&c) = self.codes.get(s) {
            return c;
        }
        let c = u32::try_from(self.strings.len()).expect("fewer than 2^32 distinct tag texts");
        self.codes.insert(s.to_owned(), c);
        self.strings.push(s.to_owned());
        c
    }
}

/// Tags as code pairs (into an [`Interner`], or a block's [`BlockTexts`]) with CSR
/// offsets.
#[derive(Default)]
pub(super) struct TagRuns {
    pub(super) offsets: Vec<usize>,
    pub(super) keys: Vec<u32>,
    pub(super) values: Vec<u32>,
}

impl TagRuns {
    /// End a run: the pairs pushed since the last one.
    pub(super) fn end_run(&mut self) {
        if self.offsets.is_empty() {
            self.offsets.push(0);
        }
        self.offsets.push(self.keys.len());
    }

    pub(super) fn range(&self, i: usize) -> std::ops::Range<usize> {
        self.offsets[i]..self.offsets[i + 1]
    }
}

/// A block's string table as the tags see it: each entry's text (None when it is not
/// UTF-8), whether it is a wanted key, and the block's own code of each entry used so
/// far (numbered in order of first use, as an [`Interner`] would): tags are coded by
/// their string-table indices, with no hashing or UTF-8 check per tag.
pub(super) struct BlockTexts<'b> {
    pub(super) texts: Vec<Option<&'b str>>,
    pub(super) wanted: Vec<bool>,
    pub(super) codes: Vec<u32>,
    pub(super) strings: Vec<String>,
}

impl<'b> BlockTexts<'b> {
    pub(super) fn new(table: &[&'b [u8]], wanted: &FastSet<&str>) -> Self {
        let texts: Vec<Option<&str>> = table.iter().map(|b| std::str::from_utf8(b).ok()).collect();
        // the lengths of the wanted keys first: most texts are not hashed at all
        let (mut lens, mut long) = (0u128, false);
        for k in wanted {
            if k.len() < 128 {
                lens |= 1 << k.len();
            } else {
                long = true;
            }
        }
        let length_wanted = |t: &str| {
            if t.len() < 128 {
                lens >> t.len() & 1 == 1
            } else {
                long
            }
        };
        let wanted = texts
            .iter()
            .map(|t| t.is_some_and(|t| length_wanted(t) && wanted.contains(t)))
            .collect();
        Self {
            codes: vec![u32::MAX; texts.len()],
            texts,
            wanted,
            strings: Vec::new(),
        }
    }

    /// Whether string-table entry `i` is a text.
    pub(super) fn is_text(&self, i: usize) -> bool {
        self.texts.get(i).is_some_and(Option::is_some)
    }

    /// Whether the tags among string-table index pairs `raw` have a wanted key, the tags
    /// read as `osmpbf`'s tag iterator reads them: up to the first pair with an index out
    /// of the table or a text that is not UTF-8.
    pub(super) fn has_wanted_key(&self, raw: impl Iterator<Item = (u32, u32)>) -> bool {
        for (k, v) in raw.map(|(k, v)| (k as usize, v as usize)) {
            if !(self.is_text(k) && self.is_text(v)) {
                return false;
            }
            if self.wanted[k] {
                return true;
            }
        }
        false
    }

    /// The texts of the tags among `raw`, read as `osmpbf`'s tag iterator reads them (up
    /// to the first pair that is not two texts).
    pub(super) fn tag_texts<'t>(
        &'t self,
        raw: impl Iterator<Item = (u32, u32)> + 't,
    ) -> impl Iterator<Item = (&'b str, &'b str)> + 't {
        raw.map_while(|(k, v)| {
            let text = |i: u32| self.texts.get(i as usize).copied().flatten();
            Some((text(k)?, text(v)?))
        })
    }

    /// The block's code of string-table entry `i` (a text).
    pub(super) fn code(&mut self, i: usize) -> u32 {
        if self.codes[i] == u32::MAX {
            self.codes[i] = u32::try_from(self.strings.len()).expect("distinct texts of a block");
            self.strings
                .push(self.texts[i].unwrap_or_default().to_owned());
        }
        self.codes[i]
    }

    /// One run of `runs`: the codes of the tags among `raw` (read as in [`Self::has_wanted_key`]).
    pub(super) fn push_run(&mut self, runs: &mut TagRuns, raw: impl Iterator<Item = (u32, u32)>) {
        for (k, v) in raw.map(|(k, v)| (k as usize, v as usize)) {
            if !(self.is_text(k) && self.is_text(v)) {
                break;
            }
            let (k, v) = (self.code(k), self.code(v));
            runs.keys.push(k);
            runs.values.push(v);
        }
        runs.end_run();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interned_texts_are_stored_once() {
        let mut texts = Interner::default();
        let codes: Vec<u32> = ["building", "yes", "name", "yes", "building", "house"]
            .iter()
            .map(|s| texts.code(s))
            .collect();
        assert_eq!(texts.strings, ["building", "yes", "name", "house"]);
        assert_eq!(codes, [0, 1, 2, 1, 0, 3]);
    }

    #[test]
    fn block_texts_code_tags_as_the_tag_iterator_reads_them() {
        let table: Vec<Vec<u8>> = ["", "building", "yes", "name", "house"]
            .iter()
            .map(|s| s.as_bytes().to_vec())
            .chain([vec![0xff, 0xfe]]) // 5: not UTF-8
            .collect();
        let table: Vec<&[u8]> = table.iter().map(Vec::as_slice).collect();
        let wanted: FastSet<&str> = ["building"].into_iter().collect();
        let mut texts = BlockTexts::new(&table, &wanted);
        let tags: Vec<_> = texts
            .tag_texts([(3, 2), (1, 5), (1, 2)].into_iter())
            .collect();
        assert_eq!(tags, [("name", "yes")]);
        assert!(texts.has_wanted_key([(3, 2), (1, 4)].into_iter()));
        assert!(!texts.has_wanted_key([(3, 2)].into_iter()));
        // an entry that is not UTF-8, or out of the table, ends the tags
        assert!(!texts.has_wanted_key([(3, 5), (1, 4)].into_iter()));
        assert!(!texts.has_wanted_key([(3, 9), (1, 4)].into_iter()));
        let mut runs = TagRuns::default();
        texts.push_run(&mut runs, [(1, 2), (3, 2)].into_iter());
        texts.push_run(&mut runs, [(1, 4), (5, 2), (1, 2)].into_iter());
        assert_eq!(texts.strings, ["building", "yes", "name", "house"]);
        assert_eq!(runs.keys, [0, 2, 0]);
        assert_eq!(runs.values, [1, 1, 3]);
        assert_eq!(runs.range(1), 2..3);
    }
}
