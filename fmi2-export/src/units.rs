//! SI units and display units known to the project's FMUs.
//!
//! A variable names its unit; the modelDescription lists, in `UnitDefinitions`, exactly the
//! units its variables use, with their SI base-unit exponents and display units.

use std::f64::consts::PI;

/// Exponents of the SI base units (and rad, which FMI lists as a base unit).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct BaseUnit {
    pub kg: i32,
    pub m: i32,
    pub s: i32,
    pub a: i32,
    pub rad: i32,
}

#[derive(Debug, PartialEq)]
pub struct DisplayUnit {
    pub name: &'static str,
    /// `display value = factor * value + offset`, as FMI 2.0 defines it.
    pub factor: f64,
}

#[derive(Debug, PartialEq)]
pub struct Unit {
    pub name: &'static str,
    pub base: BaseUnit,
    pub display_units: &'static [DisplayUnit],
}

const fn base(kg: i32, m: i32, s: i32, a: i32, rad: i32) -> BaseUnit {
    BaseUnit { kg, m, s, a, rad }
}

pub static UNITS: &[Unit] = &[
    Unit {
        name: "m",
        base: base(0, 1, 0, 0, 0),
        display_units: &[DisplayUnit { name: "mm", factor: 1e3 }, DisplayUnit { name: "um", factor: 1e6 }],
    },
    Unit { name: "m/s", base: base(0, 1, -1, 0, 0), display_units: &[DisplayUnit { name: "mm/s", factor: 1e3 }] },
    Unit { name: "m2", base: base(0, 2, 0, 0, 0), display_units: &[DisplayUnit { name: "cm2", factor: 1e4 }] },
    Unit { name: "N", base: base(1, 1, -2, 0, 0), display_units: &[DisplayUnit { name: "kN", factor: 1e-3 }] },
    Unit { name: "N/A", base: base(1, 1, -2, -1, 0), display_units: &[] },
    Unit { name: "N/m", base: base(1, 0, -2, 0, 0), display_units: &[DisplayUnit { name: "N/mm", factor: 1e-3 }] },
    Unit { name: "N.s/m", base: base(1, 0, -1, 0, 0), display_units: &[] },
    Unit { name: "Pa", base: base(1, -1, -2, 0, 0), display_units: &[DisplayUnit { name: "GPa", factor: 1e-9 }] },
    Unit { name: "s/m", base: base(0, -1, 1, 0, 0), display_units: &[] },
    Unit { name: "N.m2/A2", base: base(1, 3, -2, -2, 0), display_units: &[] },
    Unit { name: "A", base: base(0, 0, 0, 1, 0), display_units: &[] },
    Unit { name: "s", base: base(0, 0, 1, 0, 0), display_units: &[DisplayUnit { name: "ms", factor: 1e3 }] },
    Unit { name: "rad", base: base(0, 0, 0, 0, 1), display_units: &[DisplayUnit { name: "deg", factor: 180.0 / PI }] },
    Unit {
        name: "rad/s",
        base: base(0, 0, -1, 0, 1),
        display_units: &[
            DisplayUnit { name: "Hz", factor: 1.0 / (2.0 * PI) },
            DisplayUnit { name: "rpm", factor: 60.0 / (2.0 * PI) },
        ],
    },
    Unit { name: "1", base: base(0, 0, 0, 0, 0), display_units: &[] },
];

pub fn lookup(name: &str) -> Option<&'static Unit> {
    UNITS.iter().find(|u| u.name == name)
}
