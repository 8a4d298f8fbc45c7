//! The variable table: every FMU variable declared once.
//!
//! One declaration gives the `ScalarVariable` of modelDescription.xml (with its unit, range,
//! start value and ModelStructure dependencies), the slot that `fmi2Get*` / `fmi2Set*` read and
//! write, the rules for who may set it when, and its row in the HTML documentation.
//! Value references are the 0-based position in the table (unique across types).

use crate::units::{self, Unit};
use std::fmt;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Causality {
    Parameter,
    CalculatedParameter,
    Input,
    Output,
    Local,
}

impl Causality {
    pub fn as_str(self) -> &'static str {
        match self {
            Causality::Parameter => "parameter",
            Causality::CalculatedParameter => "calculatedParameter",
            Causality::Input => "input",
            Causality::Output => "output",
            Causality::Local => "local",
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Variability {
    Constant,
    Fixed,
    Tunable,
    Discrete,
    Continuous,
}

impl Variability {
    pub fn as_str(self) -> &'static str {
        match self {
            Variability::Constant => "constant",
            Variability::Fixed => "fixed",
            Variability::Tunable => "tunable",
            Variability::Discrete => "discrete",
            Variability::Continuous => "continuous",
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Initial {
    Exact,
    Approx,
    Calculated,
}

impl Initial {
    pub fn as_str(self) -> &'static str {
        match self {
            Initial::Exact => "exact",
            Initial::Approx => "approx",
            Initial::Calculated => "calculated",
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    Real,
    Integer,
    Boolean,
}

impl Kind {
    pub fn as_str(self) -> &'static str {
        match self {
            Kind::Real => "Real",
            Kind::Integer => "Integer",
            Kind::Boolean => "Boolean",
        }
    }
}

/// A start value (or current value) of any supported type.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Value {
    Real(f64),
    Integer(i32),
    Boolean(bool),
}

impl Value {
    pub fn kind(self) -> Kind {
        match self {
            Value::Real(_) => Kind::Real,
            Value::Integer(_) => Kind::Integer,
            Value::Boolean(_) => Kind::Boolean,
        }
    }
}

impl fmt::Display for Value {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Value::Real(x) => f.write_str(&format_real(*x)),
            Value::Integer(i) => write!(f, "{i}"),
            Value::Boolean(b) => write!(f, "{b}"),
        }
    }
}

/// Shortest round-trip text of a real: plain notation for ordinary magnitudes, exponent
/// notation for very small or large ones (so `1.2e-3` does not become `0.0012000000000000001`,
/// and `1e-12` does not become a long string of zeros).
pub fn format_real(x: f64) -> String {
    let a = x.abs();
    if a == 0.0 || (1e-3..1e7).contains(&a) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

/// One scalar variable.
#[derive(Clone, Debug)]
pub struct Variable {
    pub name: String,
    pub description: String,
    pub kind: Kind,
    pub causality: Causality,
    pub variability: Variability,
    pub initial: Option<Initial>,
    pub start: Option<Value>,
    pub unit: Option<&'static Unit>,
    pub display_unit: Option<&'static str>,
    pub min: Option<f64>,
    pub max: Option<f64>,
    /// Outputs: names of the inputs this output depends on directly during stepping
    /// (`dependencies` of ModelStructure/Outputs). Empty: depends on states only.
    pub step_dependencies: Vec<String>,
    /// Initial unknowns: names of the knowns (inputs and exact parameters) it depends on in
    /// Initialization Mode (`dependencies` of ModelStructure/InitialUnknowns).
    pub initial_dependencies: Vec<String>,
    /// Position among the variables of the same kind.
    pub(crate) slot: usize,
}

impl Variable {
    /// May an `fmi2Set*` change this variable in Instantiated or Initialization Mode?
    /// (FMI 2.0, 4.2.4: variables with initial exact or approx, and inputs.)
    pub fn settable_before_init(&self) -> bool {
        self.variability != Variability::Constant
            && (self.causality == Causality::Input
                || matches!(self.initial, Some(Initial::Exact) | Some(Initial::Approx)))
            && self.causality != Causality::Output
            && self.causality != Causality::CalculatedParameter
    }

    /// May an `fmi2Set*` change this variable after initialization? Only inputs and tunable
    /// parameters (FMI 2.0, 4.2.4).
    pub fn settable_while_stepping(&self) -> bool {
        self.causality == Causality::Input
            || (self.causality == Causality::Parameter && self.variability == Variability::Tunable)
    }

    /// Checks a value against type, finiteness and the declared range.
    pub fn check(&self, value: Value) -> Result<(), String> {
        if value.kind() != self.kind {
            return Err(format!(
                "'{}' is a {} variable, not {}",
                self.name,
                self.kind.as_str(),
                value.kind().as_str()
            ));
        }
        let x = match value {
            Value::Real(x) => x,
            Value::Integer(i) => i as f64,
            Value::Boolean(_) => return Ok(()),
        };
        if !x.is_finite() {
            return Err(format!("'{}' = {x}: not a finite number", self.name));
        }
        // No allocation unless the value is refused: this runs on every fmi2Set* call.
        let unit = || self.unit.map(|u| format!(" {}", u.name)).unwrap_or_default();
        if let Some(min) = self.min.filter(|&min| x < min) {
            return Err(format!("'{}' = {}{} is below its minimum {}", self.name, value, unit(), format_real(min)));
        }
        if let Some(max) = self.max.filter(|&max| x > max) {
            return Err(format!("'{}' = {}{} is above its maximum {}", self.name, value, unit(), format_real(max)));
        }
        Ok(())
    }
}

/// Typed handles a model keeps to read and write its variables without any lookup.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RealVar(pub(crate) usize);
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct IntegerVar(pub(crate) usize);
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct BooleanVar(pub(crate) usize);

/// Current values of all variables, one vector per type.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Values {
    pub(crate) reals: Vec<f64>,
    pub(crate) integers: Vec<i32>,
    pub(crate) booleans: Vec<bool>,
}

impl std::ops::Index<RealVar> for Values {
    type Output = f64;
    fn index(&self, v: RealVar) -> &f64 {
        &self.reals[v.0]
    }
}
impl std::ops::IndexMut<RealVar> for Values {
    fn index_mut(&mut self, v: RealVar) -> &mut f64 {
        &mut self.reals[v.0]
    }
}
impl std::ops::Index<IntegerVar> for Values {
    type Output = i32;
    fn index(&self, v: IntegerVar) -> &i32 {
        &self.integers[v.0]
    }
}
impl std::ops::IndexMut<IntegerVar> for Values {
    fn index_mut(&mut self, v: IntegerVar) -> &mut i32 {
        &mut self.integers[v.0]
    }
}
impl std::ops::Index<BooleanVar> for Values {
    type Output = bool;
    fn index(&self, v: BooleanVar) -> &bool {
        &self.booleans[v.0]
    }
}
impl std::ops::IndexMut<BooleanVar> for Values {
    fn index_mut(&mut self, v: BooleanVar) -> &mut bool {
        &mut self.booleans[v.0]
    }
}

impl Values {
    /// The value of a variable of the table these values belong to.
    pub fn get(&self, var: &Variable) -> Value {
        match var.kind {
            Kind::Real => Value::Real(self.reals[var.slot]),
            Kind::Integer => Value::Integer(self.integers[var.slot]),
            Kind::Boolean => Value::Boolean(self.booleans[var.slot]),
        }
    }

    /// Sets a variable of the table these values belong to (unchecked: see [`Variable::check`]).
    pub fn set(&mut self, var: &Variable, value: Value) {
        match value {
            Value::Real(x) => self.reals[var.slot] = x,
            Value::Integer(i) => self.integers[var.slot] = i,
            Value::Boolean(b) => self.booleans[var.slot] = b,
        }
    }
}

impl Values {
    /// Number of doubles [`Values::write_f64`] writes: every value, Integers and Booleans exactly.
    pub fn f64_len(&self) -> usize {
        self.reals.len() + self.integers.len() + self.booleans.len()
    }

    /// All values as doubles (Reals, then Integers, then Booleans as 0/1), for a model that keeps
    /// other models' values in its own state (the system FMU).
    pub fn write_f64(&self, out: &mut [f64]) {
        let (reals, rest) = out.split_at_mut(self.reals.len());
        let (integers, booleans) = rest.split_at_mut(self.integers.len());
        reals.copy_from_slice(&self.reals);
        for (o, &i) in integers.iter_mut().zip(&self.integers) {
            *o = i as f64;
        }
        for (o, &b) in booleans.iter_mut().zip(&self.booleans) {
            *o = b as u8 as f64;
        }
    }

    /// Reads what [`Values::write_f64`] wrote into values of the same shape; refuses doubles that
    /// are no Integer or Boolean where one is expected.
    pub fn read_f64(&mut self, data: &[f64]) -> Result<(), String> {
        if data.len() != self.f64_len() {
            return Err(format!("{} values where {} were expected", data.len(), self.f64_len()));
        }
        let (reals, rest) = data.split_at(self.reals.len());
        let (integers, booleans) = rest.split_at(self.integers.len());
        if integers.iter().any(|&x| x.fract() != 0.0 || x < i32::MIN as f64 || x > i32::MAX as f64) || booleans.iter().any(|&x| x != 0.0 && x != 1.0) {
            return Err("an Integer or Boolean value is not a whole number of its range".into());
        }
        self.reals.copy_from_slice(reals);
        for (i, &x) in self.integers.iter_mut().zip(integers) {
            *i = x as i32;
        }
        for (b, &x) in self.booleans.iter_mut().zip(booleans) {
            *b = x == 1.0;
        }
        Ok(())
    }
}

/// A declaration in progress. Start from [`Decl::parameter`], [`Decl::input`],
/// [`Decl::output`] or [`Decl::calculated`], refine, then hand it to [`TableBuilder`].
#[derive(Clone, Debug)]
pub struct Decl {
    var: Variable,
}

impl Decl {
    fn new(name: &str, description: &str, causality: Causality, variability: Variability, initial: Option<Initial>) -> Self {
        Decl {
            var: Variable {
                name: name.to_string(),
                description: description.to_string(),
                kind: Kind::Real,
                causality,
                variability,
                initial,
                start: None,
                unit: None,
                display_unit: None,
                min: None,
                max: None,
                step_dependencies: Vec::new(),
                initial_dependencies: Vec::new(),
                slot: 0,
            },
        }
    }

    /// A declaration like `var` (causality, variability, initial, type, start, unit, range)
    /// under another name, without dependencies: how a composite model (the system FMU)
    /// re-declares the variables of its parts.
    pub fn like(var: &Variable, name: &str) -> Self {
        let mut copy = var.clone();
        copy.name = name.to_string();
        copy.step_dependencies.clear();
        copy.initial_dependencies.clear();
        copy.slot = 0;
        Decl { var: copy }
    }

    /// Replaces the start value, keeping the type.
    pub fn with_start(mut self, value: Value) -> Self {
        self.var.start = Some(value);
        self
    }

    /// Direct dependencies during stepping and in Initialization Mode (ModelStructure).
    pub fn dependencies(mut self, step: Vec<String>, initial: Vec<String>) -> Self {
        self.var.step_dependencies = step;
        self.var.initial_dependencies = initial;
        self
    }

    /// A fixed parameter with a start value (initial = exact).
    pub fn parameter(name: &str, description: &str) -> Self {
        Self::new(name, description, Causality::Parameter, Variability::Fixed, Some(Initial::Exact))
    }

    /// A continuous input (inputs need a start value in FMI 2.0).
    pub fn input(name: &str, description: &str) -> Self {
        Self::new(name, description, Causality::Input, Variability::Continuous, None)
    }

    /// A continuous output computed by the model (initial = calculated).
    pub fn output(name: &str, description: &str) -> Self {
        Self::new(name, description, Causality::Output, Variability::Continuous, Some(Initial::Calculated))
    }

    /// A calculated parameter, derived from parameters at initialization.
    pub fn calculated(name: &str, description: &str) -> Self {
        Self::new(name, description, Causality::CalculatedParameter, Variability::Fixed, Some(Initial::Calculated))
    }

    pub fn tunable(mut self) -> Self {
        self.var.variability = Variability::Tunable;
        self
    }

    pub fn discrete(mut self) -> Self {
        self.var.variability = Variability::Discrete;
        self
    }

    pub fn unit(mut self, name: &str) -> Self {
        self.var.unit = Some(units::lookup(name).unwrap_or_else(|| panic!("unit '{name}' is not in the unit table")));
        self
    }

    /// Display unit; must belong to the variable's unit.
    pub fn display(mut self, name: &str) -> Self {
        let unit = self.var.unit.expect("set the unit before the display unit");
        let display = unit
            .display_units
            .iter()
            .find(|d| d.name == name)
            .unwrap_or_else(|| panic!("display unit '{name}' is not defined for unit '{}'", unit.name));
        self.var.display_unit = Some(display.name);
        self
    }

    pub fn start(mut self, value: impl Into<Value>) -> Self {
        let value = value.into();
        self.var.kind = value.kind();
        self.var.start = Some(value);
        self
    }

    pub fn range(mut self, min: f64, max: f64) -> Self {
        self.var.min = Some(min);
        self.var.max = Some(max);
        self
    }

    pub fn min(mut self, min: f64) -> Self {
        self.var.min = Some(min);
        self
    }

    /// Direct feedthrough of these inputs to this output during stepping.
    pub fn feedthrough(mut self, inputs: &[&str]) -> Self {
        self.var.step_dependencies = inputs.iter().map(|s| s.to_string()).collect();
        self
    }

    /// The knowns this initial unknown depends on in Initialization Mode.
    pub fn initially_depends_on<S: AsRef<str>>(mut self, knowns: &[S]) -> Self {
        self.var.initial_dependencies = knowns.iter().map(|s| s.as_ref().to_string()).collect();
        self
    }

    /// Declares the variable Real (the default) without a start value (calculated values).
    pub fn real(mut self) -> Self {
        self.var.kind = Kind::Real;
        self
    }

    pub fn boolean(mut self) -> Self {
        self.var.kind = Kind::Boolean;
        self
    }
}

impl From<f64> for Value {
    fn from(x: f64) -> Self {
        Value::Real(x)
    }
}
impl From<i32> for Value {
    fn from(i: i32) -> Self {
        Value::Integer(i)
    }
}
impl From<bool> for Value {
    fn from(b: bool) -> Self {
        Value::Boolean(b)
    }
}

/// Builds a [`VariableTable`] and hands out typed handles.
#[derive(Default)]
pub struct TableBuilder {
    vars: Vec<Variable>,
    counts: [usize; 3],
}

impl TableBuilder {
    pub fn new() -> Self {
        Self::default()
    }

    fn push(&mut self, decl: Decl, kind: Kind) -> usize {
        let mut var = decl.var;
        assert_eq!(var.kind, kind, "variable '{}' declared as {:?} but used as {:?}", var.name, var.kind, kind);
        assert!(!self.vars.iter().any(|v| v.name == var.name), "variable '{}' declared twice", var.name);
        let k = kind as usize;
        var.slot = self.counts[k];
        self.counts[k] += 1;
        let slot = var.slot;
        self.vars.push(var);
        slot
    }

    pub fn real(&mut self, decl: Decl) -> RealVar {
        RealVar(self.push(decl.real_kind(), Kind::Real))
    }

    pub fn integer(&mut self, decl: Decl) -> IntegerVar {
        IntegerVar(self.push(decl, Kind::Integer))
    }

    pub fn boolean(&mut self, decl: Decl) -> BooleanVar {
        BooleanVar(self.push(decl.boolean(), Kind::Boolean))
    }

    /// Finishes the table; checks what the FMI 2.0 standard requires of each combination.
    pub fn build(self) -> VariableTable {
        for v in &self.vars {
            let needs_start = matches!(v.causality, Causality::Input | Causality::Parameter)
                || matches!(v.initial, Some(Initial::Exact) | Some(Initial::Approx));
            assert!(!needs_start || v.start.is_some(), "variable '{}' needs a start value", v.name);
            // FMI 2.0, 2.2.7: only Real variables may be continuous (fmpy refuses the XML).
            assert!(
                v.kind == Kind::Real || v.variability != Variability::Continuous,
                "{} variable '{}' cannot be continuous: declare it discrete",
                v.kind.as_str(),
                v.name
            );
            assert!(
                v.initial != Some(Initial::Calculated) || v.start.is_none(),
                "variable '{}' is calculated and must not have a start value",
                v.name
            );
            for dep in v.step_dependencies.iter().chain(&v.initial_dependencies) {
                assert!(self.vars.iter().any(|w| &w.name == dep), "'{}' depends on unknown variable '{dep}'", v.name);
            }
        }
        VariableTable { vars: self.vars, counts: self.counts }
    }
}

impl Decl {
    fn real_kind(mut self) -> Self {
        if self.var.start.is_none() {
            self.var.kind = Kind::Real;
        }
        self
    }
}

/// The finished table.
#[derive(Clone, Debug)]
pub struct VariableTable {
    vars: Vec<Variable>,
    counts: [usize; 3],
}

impl VariableTable {
    pub fn variables(&self) -> &[Variable] {
        &self.vars
    }

    /// The variable behind a value reference.
    pub fn get(&self, vr: u32) -> Option<&Variable> {
        self.vars.get(vr as usize)
    }

    pub fn by_name(&self, name: &str) -> Option<(u32, &Variable)> {
        self.vars.iter().enumerate().find(|(_, v)| v.name == name).map(|(i, v)| (i as u32, v))
    }

    /// 1-based index in ModelVariables (what ModelStructure refers to).
    pub fn index_of(&self, name: &str) -> Option<usize> {
        self.vars.iter().position(|v| v.name == name).map(|i| i + 1)
    }

    /// Values holding every start value (calculated variables start at zero / false).
    pub fn start_values(&self) -> Values {
        let mut values = Values {
            reals: vec![0.0; self.counts[Kind::Real as usize]],
            integers: vec![0; self.counts[Kind::Integer as usize]],
            booleans: vec![false; self.counts[Kind::Boolean as usize]],
        };
        for v in &self.vars {
            if let Some(start) = v.start {
                values.set(v, start);
            }
        }
        values
    }

    /// Replaces the start value of a parameter (from a description file), checked against the
    /// declared type and range.
    pub fn set_start(&mut self, name: &str, value: Value) -> Result<(), String> {
        let var = self
            .vars
            .iter_mut()
            .find(|v| v.name == name)
            .ok_or_else(|| format!("'{name}' is not a variable of this FMU"))?;
        if var.causality != Causality::Parameter {
            return Err(format!("'{name}' is a {} and has no settable start value", var.causality.as_str()));
        }
        var.check(value)?;
        var.start = Some(value);
        Ok(())
    }
}
