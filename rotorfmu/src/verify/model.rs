//! modelDescription.xml read into plain structs, leniently: anything malformed becomes a
//! finding (in `parse`), never a panic, so the rules can still report on the rest.

use quick_xml::events::{BytesStart, Event};
use quick_xml::{Reader, XmlVersion};

use super::Finding;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum VarType {
    Real,
    Integer,
    Boolean,
    String,
    Enumeration,
}

impl VarType {
    pub fn name(self) -> &'static str {
        match self {
            VarType::Real => "Real",
            VarType::Integer => "Integer",
            VarType::Boolean => "Boolean",
            VarType::String => "String",
            VarType::Enumeration => "Enumeration",
        }
    }
}

#[derive(Debug, Clone, Default)]
pub struct Variable {
    pub name: String,
    pub value_reference: Option<u32>,
    /// The attribute as written, defaults applied (FMI 2.0 2.2.7: causality "local",
    /// variability "continuous"); `initial` as written (None: absent).
    pub causality: String,
    pub variability: String,
    pub initial: Option<String>,
    pub var_type: Option<VarType>,
    pub start: Option<String>,
    /// `min`, `max`, `nominal` of the type element, as written.
    pub min: Option<String>,
    pub max: Option<String>,
    pub nominal: Option<String>,
    pub unit: Option<String>,
    pub display_unit: Option<String>,
    pub declared_type: Option<String>,
    /// `derivative` attribute: 1-based index of the state this is the derivative of.
    pub derivative: Option<String>,
    pub line: usize,
}

impl Variable {
    /// `initial` after the FMI 2.0 default of its causality/variability (Table in 2.2.7).
    pub fn effective_initial(&self) -> Option<&str> {
        if let Some(i) = &self.initial {
            return Some(i);
        }
        default_initial(&self.causality, &self.variability)
    }
}

/// FMI 2.0, section 2.2.7, the table of `initial` per causality/variability (cases A-E).
pub fn default_initial(causality: &str, variability: &str) -> Option<&'static str> {
    match (causality, variability) {
        ("parameter", "fixed" | "tunable") => Some("exact"),
        ("calculatedParameter", "fixed" | "tunable") => Some("calculated"),
        ("local", "fixed" | "tunable") => Some("calculated"),
        ("output" | "local", "constant") => Some("exact"),
        ("output" | "local", "discrete" | "continuous") => Some("calculated"),
        _ => None,
    }
}

#[derive(Debug, Clone, Default)]
pub struct Unknown {
    pub index: String,
    pub dependencies: Option<String>,
    pub dependencies_kind: Option<String>,
    pub line: usize,
}

#[derive(Debug, Clone, Default)]
pub struct Unit {
    pub name: String,
    pub display_units: Vec<String>,
    /// The `BaseUnit` exponents, factor and offset as written (`rotorfmu system` copies them into
    /// the SSP's unit definitions).
    pub base_unit: Vec<(String, String)>,
}

#[derive(Debug, Clone, Default)]
pub struct SimpleType {
    pub name: String,
    pub unit: Option<String>,
    pub display_unit: Option<String>,
}

#[derive(Debug, Clone, Default)]
pub struct CoSimulation {
    pub model_identifier: Option<String>,
    pub attributes: Vec<(String, String)>,
    pub line: usize,
}

impl CoSimulation {
    pub fn flag(&self, name: &str) -> bool {
        self.attributes.iter().any(|(k, v)| k == name && matches!(v.trim(), "true" | "1"))
    }
}

#[derive(Debug, Clone, Default)]
pub struct DefaultExperiment {
    pub start_time: Option<String>,
    pub stop_time: Option<String>,
    pub tolerance: Option<String>,
    pub step_size: Option<String>,
}

#[derive(Debug, Clone, Default)]
pub struct ModelDescription {
    pub root_attributes: Vec<(String, String)>,
    pub co_simulation: Option<CoSimulation>,
    pub units: Vec<Unit>,
    pub types: Vec<SimpleType>,
    pub default_experiment: Option<DefaultExperiment>,
    pub variables: Vec<Variable>,
    pub outputs: Vec<Unknown>,
    pub derivatives: Vec<Unknown>,
    pub initial_unknowns: Vec<Unknown>,
    pub has_model_structure: bool,
    /// The `name`s of `LogCategories/Category`.
    pub log_categories: Vec<String>,
}

impl ModelDescription {
    pub fn attribute(&self, name: &str) -> Option<&str> {
        self.root_attributes.iter().find(|(k, _)| k == name).map(|(_, v)| v.as_str())
    }
    pub fn guid(&self) -> Option<&str> {
        self.attribute("guid")
    }
    pub fn model_identifier(&self) -> Option<&str> {
        self.co_simulation.as_ref().and_then(|c| c.model_identifier.as_deref())
    }
    pub fn naming_convention(&self) -> &str {
        self.attribute("variableNamingConvention").unwrap_or("flat")
    }
}

fn line_of(text: &str, byte: u64) -> usize {
    let end = (byte as usize).min(text.len());
    text.as_bytes()[..end].iter().filter(|&&b| b == b'\n').count() + 1
}

fn attributes(e: &BytesStart, findings: &mut Vec<Finding>, line: usize) -> Vec<(String, String)> {
    let mut out = Vec::new();
    for a in e.attributes() {
        match a {
            Ok(a) => {
                let key = a.key.as_ref().to_owned();
                match a.normalized_value(XmlVersion::Implicit1_0) {
                    Ok(v) => out.push((key, v.into_owned())),
                    Err(err) => findings.push(Finding::new("xml.well-formed", format!("line {line}"), format!("attribute '{key}': {err}"))),
                }
            }
            Err(err) => findings.push(Finding::new("xml.well-formed", format!("line {line}"), format!("malformed attribute: {err}"))),
        }
    }
    out
}

fn get(attrs: &[(String, String)], name: &str) -> Option<String> {
    attrs.iter().find(|(k, _)| k == name).map(|(_, v)| v.clone())
}

/// Reads the XML; well-formedness problems are findings (`xml.well-formed`), and what was read
/// before the first one is returned.
pub fn parse(text: &str) -> (ModelDescription, Vec<Finding>) {
    let mut findings = Vec::new();
    let mut md = ModelDescription::default();
    let mut reader = Reader::from_str(text);
    // Element path, to know where an element sits (ModelStructure/Outputs/Unknown, ...).
    let mut path: Vec<String> = Vec::new();
    let mut saw_root = false;
    loop {
        let position = reader.buffer_position();
        let event = match reader.read_event() {
            Ok(e) => e,
            Err(err) => {
                let line = line_of(text, reader.error_position());
                findings.push(Finding::new("xml.well-formed", format!("modelDescription.xml line {line}"), format!("not well-formed XML: {err}")));
                break;
            }
        };
        let (element, empty) = match &event {
            Event::Start(e) => (e.clone(), false),
            Event::Empty(e) => (e.clone(), true),
            Event::End(_) => {
                path.pop();
                continue;
            }
            Event::Eof => break,
            _ => continue,
        };
        // The position before the read is the element's '<': whitespace between elements is a
        // Text event of its own (the reader does not trim).
        let line = line_of(text, position);
        let name = element.name().as_ref().to_owned();
        let attrs = attributes(&element, &mut findings, line);
        let parent = path.last().map(String::as_str).unwrap_or("");
        match (parent, name.as_str()) {
            ("", "fmiModelDescription") => {
                saw_root = true;
                md.root_attributes = attrs;
            }
            ("", other) => findings.push(Finding::new("xml.well-formed", format!("line {line}"), format!("root element is <{other}>, expected <fmiModelDescription>"))),
            ("fmiModelDescription", "CoSimulation") => {
                md.co_simulation = Some(CoSimulation { model_identifier: get(&attrs, "modelIdentifier"), attributes: attrs, line });
            }
            ("UnitDefinitions", "Unit") => md.units.push(Unit { name: get(&attrs, "name").unwrap_or_default(), ..Default::default() }),
            ("Unit", "BaseUnit") => {
                if let Some(u) = md.units.last_mut() {
                    u.base_unit = attrs.clone();
                }
            }
            ("Unit", "DisplayUnit") => {
                if let Some(u) = md.units.last_mut() {
                    u.display_units.push(get(&attrs, "name").unwrap_or_default());
                }
            }
            ("TypeDefinitions", "SimpleType") => md.types.push(SimpleType { name: get(&attrs, "name").unwrap_or_default(), ..Default::default() }),
            ("SimpleType", "Real") => {
                if let Some(t) = md.types.last_mut() {
                    t.unit = get(&attrs, "unit");
                    t.display_unit = get(&attrs, "displayUnit");
                }
            }
            ("fmiModelDescription", "DefaultExperiment") => {
                md.default_experiment = Some(DefaultExperiment {
                    start_time: get(&attrs, "startTime"),
                    stop_time: get(&attrs, "stopTime"),
                    tolerance: get(&attrs, "tolerance"),
                    step_size: get(&attrs, "stepSize"),
                })
            }
            ("ModelVariables", "ScalarVariable") => {
                let value_reference = match get(&attrs, "valueReference") {
                    None => {
                        findings.push(Finding::new("xml.required-attributes", format!("ModelVariables line {line}"), "ScalarVariable without valueReference".into()));
                        None
                    }
                    Some(v) => match v.trim().parse::<u32>() {
                        Ok(n) => Some(n),
                        Err(_) => {
                            findings.push(Finding::new("xml.required-attributes", format!("ModelVariables line {line}"), format!("valueReference '{v}' is not an unsigned 32-bit integer")));
                            None
                        }
                    },
                };
                let name = get(&attrs, "name").unwrap_or_else(|| {
                    findings.push(Finding::new("xml.required-attributes", format!("ModelVariables line {line}"), "ScalarVariable without name".into()));
                    String::new()
                });
                md.variables.push(Variable {
                    name,
                    value_reference,
                    causality: get(&attrs, "causality").unwrap_or_else(|| "local".into()),
                    variability: get(&attrs, "variability").unwrap_or_else(|| "continuous".into()),
                    initial: get(&attrs, "initial"),
                    line,
                    ..Default::default()
                });
            }
            ("ScalarVariable", t @ ("Real" | "Integer" | "Boolean" | "String" | "Enumeration")) => {
                if let Some(v) = md.variables.last_mut() {
                    v.var_type = Some(match t {
                        "Real" => VarType::Real,
                        "Integer" => VarType::Integer,
                        "Boolean" => VarType::Boolean,
                        "String" => VarType::String,
                        _ => VarType::Enumeration,
                    });
                    v.start = get(&attrs, "start");
                    v.min = get(&attrs, "min");
                    v.max = get(&attrs, "max");
                    v.nominal = get(&attrs, "nominal");
                    v.unit = get(&attrs, "unit");
                    v.display_unit = get(&attrs, "displayUnit");
                    v.declared_type = get(&attrs, "declaredType");
                    v.derivative = get(&attrs, "derivative");
                }
            }
            ("fmiModelDescription", "ModelStructure") => md.has_model_structure = true,
            ("LogCategories", "Category") => md.log_categories.push(get(&attrs, "name").unwrap_or_default()),
            (list @ ("Outputs" | "Derivatives" | "InitialUnknowns"), "Unknown") => {
                let unknown = Unknown {
                    index: get(&attrs, "index").unwrap_or_default(),
                    dependencies: get(&attrs, "dependencies"),
                    dependencies_kind: get(&attrs, "dependenciesKind"),
                    line,
                };
                match list {
                    "Outputs" => md.outputs.push(unknown),
                    "Derivatives" => md.derivatives.push(unknown),
                    _ => md.initial_unknowns.push(unknown),
                }
            }
            _ => {}
        }
        if !empty {
            path.push(name);
        }
    }
    if !saw_root && findings.is_empty() {
        findings.push(Finding::new("xml.well-formed", "modelDescription.xml".into(), "no <fmiModelDescription> element".into()));
    }
    (md, findings)
}
