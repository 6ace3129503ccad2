//! The static NUL-terminated strings of the property table (names, units, descriptions),
//! built at compile time from [`PROPERTIES`] for `tr_prop_name`, `tr_prop_unit` and
//! `tr_prop_description`.
#![forbid(unsafe_code)]

use std::ffi::c_char;

use crate::params::{idx, PropertyDef, PROPERTIES};

/// A column of the property table.
#[derive(Clone, Copy)]
pub(crate) enum Field {
    /// The snake_case name.
    Name,
    /// The SI unit.
    Unit,
    /// The description.
    Description,
}

const fn field(p: &PropertyDef, f: Field) -> &'static str {
    match f {
        Field::Name => p.name,
        Field::Unit => p.unit,
        Field::Description => p.description,
    }
}

const fn table_len(f: Field) -> usize {
    let mut n = 0;
    let mut i = 0;
    while i < idx::COUNT {
        n += field(&PROPERTIES[i], f).len() + 1;
        i += 1;
    }
    n
}

/// All strings of one column, each followed by NUL (an interior NUL fails the build).
const fn table<const N: usize>(f: Field) -> [u8; N] {
    let mut buf = [0u8; N];
    let mut k = 0;
    let mut i = 0;
    while i < idx::COUNT {
        let s = field(&PROPERTIES[i], f).as_bytes();
        let mut j = 0;
        while j < s.len() {
            assert!(s[j] != 0, "property strings must not contain NUL");
            buf[k] = s[j];
            k += 1;
            j += 1;
        }
        buf[k] = 0;
        k += 1;
        i += 1;
    }
    assert!(k == N);
    buf
}

const fn offsets(f: Field) -> [usize; idx::COUNT] {
    let mut out = [0usize; idx::COUNT];
    let mut k = 0;
    let mut i = 0;
    while i < idx::COUNT {
        out[i] = k;
        k += field(&PROPERTIES[i], f).len() + 1;
        i += 1;
    }
    out
}

const NAME_LEN: usize = table_len(Field::Name);
const UNIT_LEN: usize = table_len(Field::Unit);
const DESC_LEN: usize = table_len(Field::Description);
static NAMES: [u8; NAME_LEN] = table::<NAME_LEN>(Field::Name);
static UNITS: [u8; UNIT_LEN] = table::<UNIT_LEN>(Field::Unit);
static DESCRIPTIONS: [u8; DESC_LEN] = table::<DESC_LEN>(Field::Description);
static NAME_OFFSETS: [usize; idx::COUNT] = offsets(Field::Name);
static UNIT_OFFSETS: [usize; idx::COUNT] = offsets(Field::Unit);
static DESC_OFFSETS: [usize; idx::COUNT] = offsets(Field::Description);

/// The static string of property `i` in one column, or NULL past the end.
fn table_str(bytes: &'static [u8], offs: &[usize; idx::COUNT], i: usize) -> *const c_char {
    match offs.get(i) {
        Some(&o) => bytes[o..].as_ptr().cast(),
        None => std::ptr::null(),
    }
}

/// The static string of column `f` for property `i`, or NULL when `i >= idx::COUNT`.
pub(crate) fn property_str(f: Field, i: usize) -> *const c_char {
    match f {
        Field::Name => table_str(&NAMES, &NAME_OFFSETS, i),
        Field::Unit => table_str(&UNITS, &UNIT_OFFSETS, i),
        Field::Description => table_str(&DESCRIPTIONS, &DESC_OFFSETS, i),
    }
}
