//! The static rules on modelDescription.xml (FMI 2.0.4 standard, sections cited per rule in
//! docs/VERIFY.md). Each finding names the rule and the variable / element that broke it.

use std::collections::{HashMap, HashSet};

use super::model::{default_initial, ModelDescription, Unknown, VarType, Variable};
use super::Finding;

fn at(v: &Variable, index: usize) -> String {
    format!("ModelVariables: variable '{}' (index {}, line {})", v.name, index + 1, v.line)
}

pub fn check(md: &ModelDescription) -> Vec<Finding> {
    let mut f = Vec::new();
    root(md, &mut f);
    names(md, &mut f);
    variables(md, &mut f);
    units(md, &mut f);
    default_experiment(md, &mut f);
    model_structure(md, &mut f);
    f
}

fn root(md: &ModelDescription, f: &mut Vec<Finding>) {
    match md.attribute("fmiVersion") {
        Some("2.0") => {}
        other => f.push(Finding::new("xml.fmi-version", "fmiModelDescription".into(), format!("fmiVersion is {:?}, expected \"2.0\"", other.unwrap_or("(absent)")))),
    }
    for required in ["modelName", "guid"] {
        if md.attribute(required).map_or(true, |v| v.is_empty()) {
            f.push(Finding::new("xml.required-attributes", "fmiModelDescription".into(), format!("required attribute '{required}' is missing or empty")));
        }
    }
    if let Some(n) = md.attribute("variableNamingConvention") {
        if n != "flat" && n != "structured" {
            f.push(Finding::new("xml.required-attributes", "fmiModelDescription".into(), format!("variableNamingConvention=\"{n}\" is neither flat nor structured")));
        }
    }
    match &md.co_simulation {
        None => f.push(Finding::new("xml.co-simulation", "fmiModelDescription".into(), "no <CoSimulation> element: not a co-simulation FMU".into())),
        Some(cs) => {
            match cs.model_identifier.as_deref() {
                None | Some("") => f.push(Finding::new("xml.co-simulation", format!("CoSimulation (line {})", cs.line), "modelIdentifier is missing".into())),
                Some(id) if !is_c_identifier(id) => f.push(Finding::new(
                    "xml.co-simulation",
                    format!("CoSimulation (line {})", cs.line),
                    format!("modelIdentifier '{id}' is not a valid C identifier (FMI 2.0, 2.2.1: it prefixes the function names and names the binary)"),
                )),
                _ => {}
            }
            // The capability flags' values (xs:boolean: true, false, 1, 0) are xml.schema's.
        }
    }
}

fn is_c_identifier(s: &str) -> bool {
    let mut chars = s.chars();
    matches!(chars.next(), Some(c) if c == '_' || c.is_ascii_alphabetic()) && chars.all(|c| c == '_' || c.is_ascii_alphanumeric())
}

fn names(md: &ModelDescription, f: &mut Vec<Finding>) {
    let mut seen: HashMap<&str, usize> = HashMap::new();
    for (i, v) in md.variables.iter().enumerate() {
        if let Some(first) = seen.insert(&v.name, i) {
            f.push(Finding::new("xml.unique-names", at(v, i), format!("the name is already used by variable index {} (FMI 2.0, 2.2.7: names must be unique)", first + 1)));
        }
        let structured = md.naming_convention() == "structured";
        if structured {
            if let Err(e) = structured_name(&v.name) {
                f.push(Finding::new("xml.structured-names", at(v, i), format!("not a legal name for variableNamingConvention=\"structured\" (FMI 2.0, 2.2.9): {e}")));
            }
        } else if v.name.contains(['\r', '\n', '\t']) {
            f.push(Finding::new("xml.structured-names", at(v, i), "a flat name must not contain CR, LF or TAB (FMI 2.0, 2.2.9)".into()));
        }
    }
}

/// The grammar of FMI 2.0, 2.2.9 (EBNF), the same fmpy parses with lark:
/// name = identifier | "der(" identifier ["," unsignedInteger] ")";
/// identifier = B-name [arrayIndices] {"." B-name [arrayIndices]};
/// B-name = nondigit {digit | nondigit} | Q-name; arrayIndices = "[" unsignedInteger {"," unsignedInteger} "]".
pub fn structured_name(name: &str) -> Result<(), String> {
    let s: Vec<char> = name.chars().collect();
    let mut p = Parser { s: &s, i: 0 };
    if name.starts_with("der(") {
        p.i = 4;
        p.identifier()?;
        if p.eat(',') {
            p.unsigned()?;
        }
        if !p.eat(')') {
            return Err(format!("expected ')' at position {}", p.i + 1));
        }
    } else {
        p.identifier()?;
    }
    if p.i != s.len() {
        return Err(format!("unexpected '{}' at position {}", s[p.i], p.i + 1));
    }
    Ok(())
}

struct Parser<'a> {
    s: &'a [char],
    i: usize,
}

impl Parser<'_> {
    fn peek(&self) -> Option<char> {
        self.s.get(self.i).copied()
    }
    fn eat(&mut self, c: char) -> bool {
        if self.peek() == Some(c) {
            self.i += 1;
            true
        } else {
            false
        }
    }
    fn unsigned(&mut self) -> Result<(), String> {
        let start = self.i;
        while matches!(self.peek(), Some(c) if c.is_ascii_digit()) {
            self.i += 1;
        }
        if self.i == start {
            Err(format!("expected a digit at position {}", self.i + 1))
        } else {
            Ok(())
        }
    }
    fn bname(&mut self) -> Result<(), String> {
        match self.peek() {
            Some('\'') => {
                self.i += 1;
                let start = self.i;
                loop {
                    match self.peek() {
                        None => return Err("unterminated quoted name".into()),
                        Some('\'') => break,
                        Some('\\') => {
                            self.i += 1;
                            match self.peek() {
                                Some('\'' | '"' | '?' | '\\' | 'a' | 'b' | 'f' | 'n' | 'r' | 't' | 'v') => self.i += 1,
                                _ => return Err(format!("illegal escape at position {}", self.i + 1)),
                            }
                        }
                        Some(c) if c.is_ascii_alphanumeric() || c == '_' || "!#$%&()*+,-./:;<>=?@[]^{}|~ ".contains(c) => self.i += 1,
                        Some(c) => return Err(format!("'{c}' is not allowed in a quoted name (position {})", self.i + 1)),
                    }
                }
                if self.i == start {
                    return Err("empty quoted name".into());
                }
                self.i += 1;
                Ok(())
            }
            Some(c) if c == '_' || c.is_ascii_alphabetic() => {
                while matches!(self.peek(), Some(c) if c == '_' || c.is_ascii_alphanumeric()) {
                    self.i += 1;
                }
                Ok(())
            }
            Some(c) => Err(format!("'{c}' cannot start a name (position {})", self.i + 1)),
            None => Err("empty name".into()),
        }
    }
    fn identifier(&mut self) -> Result<(), String> {
        loop {
            self.bname()?;
            if self.eat('[') {
                self.unsigned()?;
                while self.eat(',') {
                    self.unsigned()?;
                }
                if !self.eat(']') {
                    return Err(format!("expected ']' at position {}", self.i + 1));
                }
            }
            if !self.eat('.') {
                return Ok(());
            }
        }
    }
}

const CAUSALITIES: &[&str] = &["parameter", "calculatedParameter", "input", "output", "local", "independent"];
const VARIABILITIES: &[&str] = &["constant", "fixed", "tunable", "discrete", "continuous"];

/// FMI 2.0, 2.2.7, the causality x variability table: the legal cells (A-F); every other cell
/// (a-e) is forbidden.
fn legal_combination(causality: &str, variability: &str) -> bool {
    matches!(
        (causality, variability),
        ("parameter" | "calculatedParameter" | "local", "fixed" | "tunable")
            | ("output" | "local", "constant")
            | ("input" | "output" | "local", "discrete" | "continuous")
            | ("independent", "continuous")
    )
}

/// FMI 2.0, 2.2.7, the table of `initial`: which values each legal cell allows.
fn allowed_initial(causality: &str, variability: &str) -> &'static [&'static str] {
    match (causality, variability) {
        ("output" | "local", "constant") | ("parameter", _) => &["exact"],
        ("calculatedParameter" | "local", "fixed" | "tunable") => &["calculated", "approx"],
        ("output" | "local", _) => &["calculated", "exact", "approx"],
        // Inputs (D): the table gives no initial; "exact", what their start value means, is
        // tolerated as fmpy and FMI 3.0 do, so such FMUs are not failed on a reading.
        ("input", _) => &["exact"],
        // The independent variable (F): no initial attribute.
        _ => &[],
    }
}

fn variables(md: &ModelDescription, f: &mut Vec<Finding>) {
    for (i, v) in md.variables.iter().enumerate() {
        let loc = at(v, i);
        let Some(t) = v.var_type else {
            f.push(Finding::new("xml.required-attributes", loc, "no type element (Real, Integer, Boolean, String or Enumeration)".into()));
            continue;
        };
        if !CAUSALITIES.contains(&v.causality.as_str()) {
            f.push(Finding::new("xml.causality-variability", loc.clone(), format!("causality=\"{}\" is not an FMI 2.0 causality", v.causality)));
            continue;
        }
        if !VARIABILITIES.contains(&v.variability.as_str()) {
            f.push(Finding::new("xml.causality-variability", loc.clone(), format!("variability=\"{}\" is not an FMI 2.0 variability", v.variability)));
            continue;
        }
        if t != VarType::Real && v.variability == "continuous" {
            f.push(Finding::new("xml.causality-variability", loc.clone(), format!("a {} variable cannot be continuous (FMI 2.0, 2.2.7: only Real)", t.name())));
        }
        if !legal_combination(&v.causality, &v.variability) {
            f.push(Finding::new(
                "xml.causality-variability",
                loc.clone(),
                format!("causality=\"{}\" with variability=\"{}\" is not allowed (FMI 2.0, 2.2.7, table of causality/variability)", v.causality, v.variability),
            ));
            continue;
        }
        if let Some(initial) = &v.initial {
            let allowed = allowed_initial(&v.causality, &v.variability);
            if !allowed.contains(&initial.as_str()) {
                let what = if allowed.is_empty() { "no initial attribute is allowed".to_string() } else { format!("allowed: {}", allowed.join(", ")) };
                f.push(Finding::new(
                    "xml.initial",
                    loc.clone(),
                    format!("initial=\"{initial}\" is not allowed for causality=\"{}\", variability=\"{}\" ({what}; FMI 2.0, 2.2.7)", v.causality, v.variability),
                ));
                continue;
            }
        }
        let initial = v.initial.as_deref().or(default_initial(&v.causality, &v.variability));
        let needs_start = matches!(initial, Some("exact" | "approx")) || v.causality == "input";
        if needs_start && v.start.is_none() {
            f.push(Finding::new("xml.start-values", loc.clone(), format!("no start value, required for causality=\"{}\" with initial={:?} (FMI 2.0, 2.2.7)", v.causality, initial.unwrap_or("-"))));
        }
        if v.start.is_some() && (initial == Some("calculated") || v.causality == "independent") {
            f.push(Finding::new("xml.start-values", loc.clone(), format!("has a start value, forbidden for initial=\"calculated\" and the independent variable (FMI 2.0, 2.2.7)")));
        }
        if let Some(s) = &v.start {
            let ok = match t {
                VarType::Real => s.trim().parse::<f64>().is_ok(),
                VarType::Integer | VarType::Enumeration => s.trim().parse::<i32>().is_ok(),
                VarType::Boolean => matches!(s.trim(), "true" | "false" | "1" | "0"),
                VarType::String => true,
            };
            if !ok {
                f.push(Finding::new("xml.start-values", loc.clone(), format!("start=\"{s}\" is not a {} value", t.name())));
            }
        }
        if v.value_reference.is_none() {
            continue;
        }
        if let Some(d) = &v.derivative {
            match d.trim().parse::<usize>() {
                Ok(k) if k >= 1 && k <= md.variables.len() => {
                    if md.variables[k - 1].var_type != Some(VarType::Real) {
                        f.push(Finding::new("xml.derivative", loc.clone(), format!("derivative=\"{d}\" references variable '{}', which is not Real", md.variables[k - 1].name)));
                    }
                }
                _ => f.push(Finding::new("xml.derivative", loc.clone(), format!("derivative=\"{d}\" is not the index of a variable (1..={})", md.variables.len()))),
            }
        }
    }
    // Variables of one type sharing a value reference are aliases (FMI 2.0, 2.2.7); they must
    // then agree on variability (and only one may be settable); we check the first part.
    let mut by_vr: HashMap<(u32, &'static str), usize> = HashMap::new();
    for (i, v) in md.variables.iter().enumerate() {
        if let (Some(vr), Some(t)) = (v.value_reference, v.var_type) {
            let key = (vr, if t == VarType::Enumeration { "Integer" } else { t.name() });
            if let Some(&j) = by_vr.get(&key) {
                if md.variables[j].variability != v.variability {
                    f.push(Finding::new(
                        "xml.aliases",
                        at(v, i),
                        format!("shares valueReference {vr} with '{}' but has another variability (aliases must have the same variability)", md.variables[j].name),
                    ));
                }
            } else {
                by_vr.insert(key, i);
            }
        }
    }
}

fn units(md: &ModelDescription, f: &mut Vec<Finding>) {
    let defined: HashMap<&str, &Vec<String>> = md.units.iter().map(|u| (u.name.as_str(), &u.display_units)).collect();
    for (i, v) in md.variables.iter().enumerate() {
        let declared = match &v.declared_type {
            None => None,
            Some(name) => match md.types.iter().find(|t| &t.name == name) {
                Some(t) => Some(t),
                None => {
                    f.push(Finding::new("xml.units", at(v, i), format!("declaredType '{name}' is not defined in TypeDefinitions")));
                    None
                }
            },
        };
        let unit = v.unit.as_deref().or(declared.and_then(|t| t.unit.as_deref()));
        let display = v.display_unit.as_deref().or(declared.and_then(|t| t.display_unit.as_deref()));
        if let Some(u) = unit {
            match defined.get(u) {
                None => f.push(Finding::new("xml.units", at(v, i), format!("unit '{u}' is not defined in UnitDefinitions (FMI 2.0, 2.2.2)"))),
                Some(displays) => {
                    if let Some(d) = display {
                        if !displays.iter().any(|x| x == d) {
                            f.push(Finding::new("xml.units", at(v, i), format!("display unit '{d}' is not defined for unit '{u}' (FMI 2.0, 2.2.2)")));
                        }
                    }
                }
            }
        } else if let Some(d) = display {
            f.push(Finding::new("xml.units", at(v, i), format!("display unit '{d}' given without a unit")));
        }
    }
}

fn default_experiment(md: &ModelDescription, f: &mut Vec<Finding>) {
    let Some(de) = &md.default_experiment else { return };
    let mut values = HashMap::new();
    for (name, value) in [("startTime", &de.start_time), ("stopTime", &de.stop_time), ("tolerance", &de.tolerance), ("stepSize", &de.step_size)] {
        if let Some(s) = value {
            match s.trim().parse::<f64>() {
                Ok(x) if x.is_finite() => {
                    values.insert(name, x);
                }
                _ => f.push(Finding::new("xml.default-experiment", "DefaultExperiment".into(), format!("{name}=\"{s}\" is not a finite number"))),
            }
        }
    }
    if let (Some(a), Some(b)) = (values.get("startTime"), values.get("stopTime")) {
        if b <= a {
            f.push(Finding::new("xml.default-experiment", "DefaultExperiment".into(), format!("stopTime {b} is not after startTime {a}")));
        }
    }
    for name in ["stepSize", "tolerance"] {
        if let Some(&x) = values.get(name) {
            if x <= 0.0 {
                f.push(Finding::new("xml.default-experiment", "DefaultExperiment".into(), format!("{name} {x} must be > 0")));
            }
        }
    }
}

/// The 1-based variable index of an Unknown, or a finding.
fn unknown_index(md: &ModelDescription, list: &str, u: &Unknown, f: &mut Vec<Finding>) -> Option<usize> {
    match u.index.trim().parse::<usize>() {
        Ok(k) if k >= 1 && k <= md.variables.len() => Some(k),
        _ => {
            f.push(Finding::new(
                "structure.indices",
                format!("ModelStructure/{list}: Unknown (line {})", u.line),
                format!("index=\"{}\" is not the index of a variable (1..={})", u.index, md.variables.len()),
            ));
            None
        }
    }
}

fn model_structure(md: &ModelDescription, f: &mut Vec<Finding>) {
    if !md.has_model_structure {
        f.push(Finding::new("structure.outputs", "fmiModelDescription".into(), "no <ModelStructure> element (required, FMI 2.0, 2.2.8)".into()));
        return;
    }
    let n = md.variables.len();
    // States: the variables some derivative references (knowns of the Outputs in ME; in CS
    // FMI 2.0 lets Outputs depend on inputs only, but states are tolerated as fmpy does).
    let states: HashSet<usize> = md.variables.iter().filter_map(|v| v.derivative.as_deref()?.trim().parse::<usize>().ok()).collect();

    // Outputs: exactly the causality="output" variables, in the order of ModelVariables (2.2.8).
    let expected: Vec<usize> = md.variables.iter().enumerate().filter(|(_, v)| v.causality == "output").map(|(i, _)| i + 1).collect();
    let listed: Vec<usize> = md.outputs.iter().filter_map(|u| unknown_index(md, "Outputs", u, f)).collect();
    for &k in &expected {
        if !listed.contains(&k) {
            f.push(Finding::new("structure.outputs", "ModelStructure/Outputs".into(), format!("output variable '{}' (index {k}) is not listed", md.variables[k - 1].name)));
        }
    }
    for (u, &k) in md.outputs.iter().zip(&listed) {
        if !expected.contains(&k) {
            f.push(Finding::new(
                "structure.outputs",
                format!("ModelStructure/Outputs: Unknown index {k} (line {})", u.line),
                format!("variable '{}' has causality=\"{}\", not output", md.variables[k - 1].name, md.variables[k - 1].causality),
            ));
        }
    }
    let mut counts = HashMap::new();
    for &k in &listed {
        *counts.entry(k).or_insert(0) += 1;
    }
    for (&k, &c) in &counts {
        if c > 1 {
            f.push(Finding::new("structure.outputs", "ModelStructure/Outputs".into(), format!("variable '{}' (index {k}) is listed {c} times", md.variables[k - 1].name)));
        }
    }
    let in_both: Vec<usize> = listed.iter().copied().filter(|k| expected.contains(k)).collect();
    if in_both.windows(2).any(|w| w[0] >= w[1]) && counts.values().all(|&c| c == 1) {
        f.push(Finding::new("structure.outputs", "ModelStructure/Outputs".into(), format!("the Unknowns are not in the order of ModelVariables (indices {:?})", listed)));
    }

    // Derivatives: each references a variable with a derivative attribute.
    let mut derivative_indices = Vec::new();
    for u in &md.derivatives {
        if let Some(k) = unknown_index(md, "Derivatives", u, f) {
            derivative_indices.push(k);
            if md.variables[k - 1].derivative.is_none() {
                f.push(Finding::new(
                    "structure.derivatives",
                    format!("ModelStructure/Derivatives: Unknown index {k} (line {})", u.line),
                    format!("variable '{}' has no derivative attribute, so it is not a state derivative", md.variables[k - 1].name),
                ));
            }
        }
    }
    for (i, v) in md.variables.iter().enumerate() {
        if v.derivative.is_some() && !derivative_indices.contains(&(i + 1)) {
            f.push(Finding::new("structure.derivatives", "ModelStructure/Derivatives".into(), format!("state derivative '{}' (index {}) is not listed", v.name, i + 1)));
        }
    }

    // InitialUnknowns: exactly outputs with initial approx/calculated, calculated parameters,
    // and states / derivatives with initial approx/calculated (FMI 2.0, 2.2.8).
    let mut required: Vec<usize> = Vec::new();
    for (i, v) in md.variables.iter().enumerate() {
        let initial = v.effective_initial();
        let unknown_initial = matches!(initial, Some("approx" | "calculated"));
        let is_state_or_derivative = states.contains(&(i + 1)) || (v.derivative.is_some() && derivative_indices.contains(&(i + 1)));
        if (v.causality == "output" && unknown_initial) || v.causality == "calculatedParameter" || (is_state_or_derivative && unknown_initial) {
            required.push(i + 1);
        }
    }
    let initial_listed: Vec<(usize, &Unknown)> = md.initial_unknowns.iter().filter_map(|u| Some((unknown_index(md, "InitialUnknowns", u, f)?, u))).collect();
    for &k in &required {
        if !initial_listed.iter().any(|(j, _)| *j == k) {
            let v = &md.variables[k - 1];
            f.push(Finding::new(
                "structure.initial-unknowns",
                "ModelStructure/InitialUnknowns".into(),
                format!("variable '{}' (index {k}, causality=\"{}\", initial=\"{}\") is not listed", v.name, v.causality, v.effective_initial().unwrap_or("-")),
            ));
        }
    }
    for (k, u) in &initial_listed {
        if !required.contains(k) {
            let v = &md.variables[k - 1];
            f.push(Finding::new(
                "structure.initial-unknowns",
                format!("ModelStructure/InitialUnknowns: Unknown index {k} (line {})", u.line),
                format!("variable '{}' (causality=\"{}\", initial=\"{}\") is not an initial unknown", v.name, v.causality, v.effective_initial().unwrap_or("-")),
            ));
        }
    }
    if initial_listed.windows(2).any(|w| w[0].0 >= w[1].0) {
        f.push(Finding::new("structure.initial-unknowns", "ModelStructure/InitialUnknowns".into(), "the Unknowns are not in ascending index order (FMI 2.0, 2.2.8)".into()));
    }

    // dependencies / dependenciesKind of every list.
    for (list, unknowns, kinds) in [
        ("Outputs", &md.outputs, &["dependent", "constant", "fixed", "tunable", "discrete"][..]),
        ("Derivatives", &md.derivatives, &["dependent", "constant", "fixed", "tunable", "discrete"][..]),
        ("InitialUnknowns", &md.initial_unknowns, &["dependent", "constant"][..]),
    ] {
        for u in unknowns.iter() {
            let loc = format!("ModelStructure/{list}: Unknown index {} (line {})", u.index, u.line);
            let deps: Vec<&str> = u.dependencies.as_deref().map(|d| d.split_whitespace().collect()).unwrap_or_default();
            for d in &deps {
                match d.parse::<usize>() {
                    Ok(k) if k >= 1 && k <= n => {
                        let v = &md.variables[k - 1];
                        // The knowns of 2.2.8: inputs, states and the independent variable;
                        // in Initialization Mode also everything with initial="exact".
                        let always = v.causality == "input" || v.causality == "independent" || states.contains(&k);
                        let known = always || (list == "InitialUnknowns" && v.effective_initial() == Some("exact"));
                        if !known {
                            f.push(Finding::new(
                                "structure.dependencies",
                                loc.clone(),
                                format!("dependency {k} ('{}', causality=\"{}\") is not a known this list may depend on (FMI 2.0, 2.2.8)", v.name, v.causality),
                            ));
                        }
                    }
                    _ => f.push(Finding::new("structure.dependencies", loc.clone(), format!("dependency '{d}' is not the index of a variable (1..={n})"))),
                }
            }
            if let Some(kind) = &u.dependencies_kind {
                let ks: Vec<&str> = kind.split_whitespace().collect();
                if u.dependencies.is_none() {
                    f.push(Finding::new("structure.dependencies", loc.clone(), "dependenciesKind is given without dependencies".into()));
                } else if ks.len() != deps.len() {
                    f.push(Finding::new("structure.dependencies", loc.clone(), format!("dependenciesKind has {} entries, dependencies {}", ks.len(), deps.len())));
                }
                for k in ks {
                    if !kinds.contains(&k) {
                        f.push(Finding::new("structure.dependencies", loc.clone(), format!("dependenciesKind '{k}' is not allowed in {list} (allowed: {})", kinds.join(", "))));
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn structured_names_follow_the_grammar_of_2_2_9() {
        for good in ["x", "_a1", "a.b.c", "a[1]", "a[1,2].b[3]", "der(x)", "der(a.b,2)", "'quoted name'", "'it\\'s'", "rotor.'s 1'[2]"] {
            assert!(structured_name(good).is_ok(), "{good}: {:?}", structured_name(good));
        }
        for bad in ["", "1x", "a b", "a.", "a[]", "a[1", "der(x", "der(x,)", "''", "'unterminated", "a..b", "a[-1]"] {
            assert!(structured_name(bad).is_err(), "{bad} accepted");
        }
    }

    #[test]
    fn the_causality_variability_and_initial_tables() {
        assert!(legal_combination("parameter", "fixed") && legal_combination("parameter", "tunable"));
        assert!(!legal_combination("parameter", "continuous") && !legal_combination("input", "fixed") && !legal_combination("independent", "discrete"));
        assert!(legal_combination("output", "constant") && !legal_combination("input", "constant"));
        assert_eq!(allowed_initial("parameter", "fixed"), &["exact"]);
        assert_eq!(allowed_initial("input", "continuous"), &["exact"]);
        assert_eq!(allowed_initial("independent", "continuous"), &[] as &[&str]);
        assert!(allowed_initial("output", "continuous").contains(&"exact"));
        assert!(!allowed_initial("calculatedParameter", "fixed").contains(&"exact"));
    }
}
