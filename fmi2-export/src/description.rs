//! modelDescription.xml and documentation/index.html, both generated from the variable table.
//!
//! The GUID is derived from the XML itself (SHA-256 of the document with an empty GUID), so
//! two FMUs share a GUID exactly when their interfaces, start values and metadata are equal.

use crate::units::{Unit, UNITS};
use crate::variables::{format_real, Causality, Initial, Kind, VariableTable};
use serde::Serialize;
use sha2::{Digest, Sha256};

/// Identity and capabilities of an FMU, the same for every description it is exported from.
#[derive(Clone, Debug)]
pub struct ModelInfo {
    pub model_name: String,
    pub model_identifier: &'static str,
    pub description: String,
    pub version: &'static str,
    /// Default experiment step size [s] offered to masters.
    pub default_step: f64,
    pub default_stop: f64,
    /// SHA-256 of the description file the FMU was exported from (it lives in resources/). It is
    /// written into the XML, so the GUID also changes when a part of the description that has
    /// no variable (a rotor's geometry) changes.
    pub description_digest: Option<String>,
}

/// Log categories every FMU of the project declares.
pub const LOG_CATEGORIES: &[(&str, &str)] = &[
    ("logStatusWarning", "Warnings: the FMU continued"),
    ("logStatusDiscard", "A step could not be completed; the last good state is kept"),
    ("logStatusError", "Rejected calls and invalid values; the FMU state is unchanged"),
    ("logStatusFatal", "Internal failures; the instance must be freed"),
    ("logCalls", "Every fmi2 call with its arguments"),
];

const GENERATION_TOOL: &str = concat!("rotorfmu ", env!("CARGO_PKG_VERSION"));

#[derive(Serialize)]
#[serde(rename = "fmiModelDescription")]
struct FmiModelDescription<'a> {
    #[serde(rename = "@fmiVersion")]
    fmi_version: &'a str,
    #[serde(rename = "@modelName")]
    model_name: &'a str,
    #[serde(rename = "@guid")]
    guid: &'a str,
    #[serde(rename = "@description")]
    description: &'a str,
    #[serde(rename = "@version")]
    version: &'a str,
    #[serde(rename = "@generationTool")]
    generation_tool: &'a str,
    #[serde(rename = "@variableNamingConvention")]
    naming: &'a str,
    #[serde(rename = "@numberOfEventIndicators")]
    event_indicators: u32,
    #[serde(rename = "CoSimulation")]
    co_simulation: CoSimulation<'a>,
    #[serde(rename = "UnitDefinitions", skip_serializing_if = "UnitDefinitions::is_empty")]
    unit_definitions: UnitDefinitions,
    #[serde(rename = "LogCategories")]
    log_categories: LogCategories,
    #[serde(rename = "DefaultExperiment")]
    default_experiment: DefaultExperiment,
    #[serde(rename = "VendorAnnotations", skip_serializing_if = "Option::is_none")]
    vendor_annotations: Option<VendorAnnotations>,
    #[serde(rename = "ModelVariables")]
    model_variables: ModelVariables,
    #[serde(rename = "ModelStructure")]
    model_structure: ModelStructure,
}

#[derive(Serialize)]
struct CoSimulation<'a> {
    #[serde(rename = "@modelIdentifier")]
    model_identifier: &'a str,
    #[serde(rename = "@needsExecutionTool")]
    needs_execution_tool: bool,
    #[serde(rename = "@canHandleVariableCommunicationStepSize")]
    variable_step: bool,
    #[serde(rename = "@canInterpolateInputs")]
    interpolate_inputs: bool,
    #[serde(rename = "@maxOutputDerivativeOrder")]
    max_output_derivative_order: u32,
    #[serde(rename = "@canRunAsynchronuously")]
    asynchronous: bool,
    #[serde(rename = "@canBeInstantiatedOnlyOncePerProcess")]
    once_per_process: bool,
    #[serde(rename = "@canNotUseMemoryManagementFunctions")]
    no_memory_functions: bool,
    #[serde(rename = "@canGetAndSetFMUstate")]
    get_set_state: bool,
    #[serde(rename = "@canSerializeFMUstate")]
    serialize_state: bool,
    #[serde(rename = "@providesDirectionalDerivative")]
    directional_derivative: bool,
}

#[derive(Serialize)]
struct UnitDefinitions {
    #[serde(rename = "Unit")]
    units: Vec<UnitXml>,
}

impl UnitDefinitions {
    fn is_empty(&self) -> bool {
        self.units.is_empty()
    }
}

#[derive(Serialize)]
struct UnitXml {
    #[serde(rename = "@name")]
    name: &'static str,
    #[serde(rename = "BaseUnit")]
    base: BaseUnitXml,
    #[serde(rename = "DisplayUnit")]
    display: Vec<DisplayUnitXml>,
}

#[derive(Serialize)]
struct BaseUnitXml {
    #[serde(rename = "@kg", skip_serializing_if = "is_zero")]
    kg: i32,
    #[serde(rename = "@m", skip_serializing_if = "is_zero")]
    m: i32,
    #[serde(rename = "@s", skip_serializing_if = "is_zero")]
    s: i32,
    #[serde(rename = "@A", skip_serializing_if = "is_zero")]
    a: i32,
    #[serde(rename = "@rad", skip_serializing_if = "is_zero")]
    rad: i32,
}

fn is_zero(x: &i32) -> bool {
    *x == 0
}

#[derive(Serialize)]
struct DisplayUnitXml {
    #[serde(rename = "@name")]
    name: &'static str,
    #[serde(rename = "@factor")]
    factor: String,
}

#[derive(Serialize)]
struct LogCategories {
    #[serde(rename = "Category")]
    categories: Vec<Category>,
}

#[derive(Serialize)]
struct Category {
    #[serde(rename = "@name")]
    name: &'static str,
    #[serde(rename = "@description")]
    description: &'static str,
}

#[derive(Serialize)]
struct DefaultExperiment {
    #[serde(rename = "@startTime")]
    start: String,
    #[serde(rename = "@stopTime")]
    stop: String,
    #[serde(rename = "@stepSize")]
    step: String,
}

#[derive(Serialize)]
struct VendorAnnotations {
    #[serde(rename = "Tool")]
    tool: Tool,
}

#[derive(Serialize)]
struct Tool {
    #[serde(rename = "@name")]
    name: &'static str,
    #[serde(rename = "Description")]
    description: DescriptionDigest,
}

#[derive(Serialize)]
struct DescriptionDigest {
    #[serde(rename = "@file")]
    file: &'static str,
    #[serde(rename = "@sha256")]
    sha256: String,
}

#[derive(Serialize)]
struct ModelVariables {
    #[serde(rename = "ScalarVariable")]
    variables: Vec<ScalarVariable>,
}

#[derive(Serialize)]
struct ScalarVariable {
    #[serde(rename = "@name")]
    name: String,
    #[serde(rename = "@valueReference")]
    value_reference: u32,
    #[serde(rename = "@description", skip_serializing_if = "String::is_empty")]
    description: String,
    #[serde(rename = "@causality")]
    causality: &'static str,
    #[serde(rename = "@variability")]
    variability: &'static str,
    #[serde(rename = "@initial", skip_serializing_if = "Option::is_none")]
    initial: Option<&'static str>,
    #[serde(rename = "$value")]
    typed: TypedAttributes,
}

#[derive(Serialize)]
enum TypedAttributes {
    Real(RealXml),
    Integer(IntegerXml),
    Boolean(BooleanXml),
}

#[derive(Serialize)]
struct RealXml {
    #[serde(rename = "@unit", skip_serializing_if = "Option::is_none")]
    unit: Option<&'static str>,
    #[serde(rename = "@displayUnit", skip_serializing_if = "Option::is_none")]
    display_unit: Option<&'static str>,
    #[serde(rename = "@min", skip_serializing_if = "Option::is_none")]
    min: Option<String>,
    #[serde(rename = "@max", skip_serializing_if = "Option::is_none")]
    max: Option<String>,
    #[serde(rename = "@start", skip_serializing_if = "Option::is_none")]
    start: Option<String>,
}

#[derive(Serialize)]
struct IntegerXml {
    #[serde(rename = "@min", skip_serializing_if = "Option::is_none")]
    min: Option<String>,
    #[serde(rename = "@max", skip_serializing_if = "Option::is_none")]
    max: Option<String>,
    #[serde(rename = "@start", skip_serializing_if = "Option::is_none")]
    start: Option<String>,
}

#[derive(Serialize)]
struct BooleanXml {
    #[serde(rename = "@start", skip_serializing_if = "Option::is_none")]
    start: Option<String>,
}

#[derive(Serialize)]
struct ModelStructure {
    #[serde(rename = "Outputs", skip_serializing_if = "Unknowns::is_empty")]
    outputs: Unknowns,
    #[serde(rename = "InitialUnknowns", skip_serializing_if = "Unknowns::is_empty")]
    initial_unknowns: Unknowns,
}

#[derive(Serialize)]
struct Unknowns {
    #[serde(rename = "Unknown")]
    unknowns: Vec<UnknownXml>,
}

impl Unknowns {
    fn is_empty(&self) -> bool {
        self.unknowns.is_empty()
    }
}

#[derive(Serialize)]
struct UnknownXml {
    #[serde(rename = "@index")]
    index: usize,
    #[serde(rename = "@dependencies")]
    dependencies: String,
}

/// Space-separated ascending 1-based indices of the named variables.
fn dependency_list(table: &VariableTable, names: &[String]) -> String {
    let mut indices: Vec<usize> = names
        .iter()
        .map(|n| table.index_of(n).expect("dependencies are checked when the table is built"))
        .collect();
    indices.sort_unstable();
    indices.dedup();
    indices.iter().map(|i| i.to_string()).collect::<Vec<_>>().join(" ")
}

fn used_units(table: &VariableTable) -> Vec<&'static Unit> {
    // In the order of the unit table, so the XML does not depend on declaration order.
    UNITS
        .iter()
        .filter(|u| table.variables().iter().any(|v| v.unit.map(|vu| vu.name) == Some(u.name)))
        .collect()
}

/// The modelDescription.xml of `table`, with its GUID filled in.
pub fn model_description_xml(info: &ModelInfo, table: &VariableTable) -> String {
    let without_guid = render(info, table, "");
    let guid = guid_of(&without_guid);
    render(info, table, &guid)
}

/// Lower-case hex SHA-256 of a text.
pub fn sha256_hex(text: &str) -> String {
    Sha256::digest(text.as_bytes()).iter().map(|b| format!("{b:02x}")).collect()
}

/// GUID of a description: the first 128 bits of SHA-256, in the usual 8-4-4-4-12 braces form.
pub fn guid_of(xml_without_guid: &str) -> String {
    let digest = Sha256::digest(xml_without_guid.as_bytes());
    let hex: String = digest.iter().take(16).map(|b| format!("{b:02x}")).collect();
    format!("{{{}-{}-{}-{}-{}}}", &hex[0..8], &hex[8..12], &hex[12..16], &hex[16..20], &hex[20..32])
}

/// Extracts the GUID attribute from a generated description.
pub fn guid_in(xml: &str) -> Option<&str> {
    let start = xml.find("guid=\"")? + 6;
    let len = xml[start..].find('"')?;
    Some(&xml[start..start + len])
}

fn render(info: &ModelInfo, table: &VariableTable, guid: &str) -> String {
    let vars = table.variables();
    let scalar_variables = vars
        .iter()
        .enumerate()
        .map(|(vr, v)| {
            let start = v.start.map(|s| s.to_string());
            let typed = match v.kind {
                Kind::Real => TypedAttributes::Real(RealXml {
                    unit: v.unit.map(|u| u.name),
                    display_unit: v.display_unit,
                    min: v.min.map(format_real),
                    max: v.max.map(format_real),
                    start,
                }),
                Kind::Integer => TypedAttributes::Integer(IntegerXml {
                    min: v.min.map(|x| format!("{}", x as i32)),
                    max: v.max.map(|x| format!("{}", x as i32)),
                    start,
                }),
                Kind::Boolean => TypedAttributes::Boolean(BooleanXml { start }),
            };
            ScalarVariable {
                name: v.name.clone(),
                value_reference: vr as u32,
                description: v.description.clone(),
                causality: v.causality.as_str(),
                variability: v.variability.as_str(),
                // Inputs carry no `initial` in FMI 2.0; parameters default to exact.
                initial: match v.causality {
                    Causality::Input => None,
                    _ => v.initial.map(Initial::as_str),
                },
                typed,
            }
        })
        .collect();

    let outputs = vars
        .iter()
        .filter(|v| v.causality == Causality::Output)
        .map(|v| UnknownXml {
            index: table.index_of(&v.name).unwrap(),
            dependencies: dependency_list(table, &v.step_dependencies),
        })
        .collect();
    // InitialUnknowns (FMI 2.0, 2.2.8): outputs with initial approx/calculated and all
    // calculated parameters, in index order; knowns are inputs and initial = exact variables.
    let initial_unknowns = vars
        .iter()
        .filter(|v| {
            v.causality == Causality::CalculatedParameter
                || (v.causality == Causality::Output && matches!(v.initial, Some(Initial::Approx) | Some(Initial::Calculated)))
        })
        .map(|v| UnknownXml {
            index: table.index_of(&v.name).unwrap(),
            dependencies: dependency_list(table, &v.initial_dependencies),
        })
        .collect();

    let document = FmiModelDescription {
        fmi_version: "2.0",
        model_name: &info.model_name,
        guid,
        description: &info.description,
        version: info.version,
        generation_tool: GENERATION_TOOL,
        naming: "structured",
        event_indicators: 0,
        co_simulation: CoSimulation {
            model_identifier: info.model_identifier,
            needs_execution_tool: false,
            variable_step: true,
            interpolate_inputs: false,
            max_output_derivative_order: 0,
            asynchronous: false,
            once_per_process: false,
            no_memory_functions: true,
            get_set_state: true,
            serialize_state: true,
            directional_derivative: false,
        },
        unit_definitions: UnitDefinitions {
            units: used_units(table)
                .into_iter()
                .map(|u| UnitXml {
                    name: u.name,
                    base: BaseUnitXml { kg: u.base.kg, m: u.base.m, s: u.base.s, a: u.base.a, rad: u.base.rad },
                    display: u
                        .display_units
                        .iter()
                        .map(|d| DisplayUnitXml { name: d.name, factor: format!("{}", d.factor) })
                        .collect(),
                })
                .collect(),
        },
        log_categories: LogCategories {
            categories: LOG_CATEGORIES.iter().map(|&(name, description)| Category { name, description }).collect(),
        },
        default_experiment: DefaultExperiment {
            start: "0".into(),
            stop: format_real(info.default_stop),
            step: format_real(info.default_step),
        },
        vendor_annotations: info.description_digest.as_ref().map(|digest| VendorAnnotations {
            tool: Tool {
                name: "rotorfmu",
                description: DescriptionDigest { file: "resources/description.toml", sha256: digest.clone() },
            },
        }),
        model_variables: ModelVariables { variables: scalar_variables },
        model_structure: ModelStructure {
            outputs: Unknowns { unknowns: outputs },
            initial_unknowns: Unknowns { unknowns: initial_unknowns },
        },
    };

    let mut body = String::new();
    let mut serializer = quick_xml::se::Serializer::new(&mut body);
    serializer.indent(' ', 2);
    document.serialize(serializer).expect("the model description serializes");
    format!("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n{body}\n")
}

fn html_escape(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}

/// The Behaviour line on direct feedthrough, from the outputs' ModelStructure dependencies.
fn feedthrough_html(table: &VariableTable) -> String {
    let direct: Vec<String> = table
        .variables()
        .iter()
        .filter(|v| v.causality == Causality::Output && !v.step_dependencies.is_empty())
        .map(|v| {
            let inputs: Vec<String> = v.step_dependencies.iter().map(|d| format!("<code>{}</code>", html_escape(d))).collect();
            format!("<code>{}</code> on {}", html_escape(&v.name), inputs.join(", "))
        })
        .collect();
    if direct.is_empty() {
        "Outputs depend on the internal state only (no direct feedthrough): ModelStructure lists no output dependencies.".into()
    } else {
        format!(
            "Direct feedthrough (an algebraic map; a set input changes these outputs at once, and masters must order or iterate \
             the loop through them): {}.",
            direct.join("; ")
        )
    }
}

/// documentation/index.html: the interface of this FMU, one row per variable.
pub fn documentation_html(info: &ModelInfo, table: &VariableTable, guid: &str) -> String {
    let mut rows = String::new();
    for (vr, v) in table.variables().iter().enumerate() {
        let unit = v.unit.map(|u| u.name).unwrap_or("");
        let display = v.display_unit.map(|d| format!(" (shown in {d})")).unwrap_or_default();
        let fmt = |x: Option<f64>| x.map(format_real).unwrap_or_default();
        rows.push_str(&format!(
            "<tr><td><code>{}</code></td><td>{vr}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}{}</td><td>{}</td><td>{}</td><td>{}</td></tr>\n",
            html_escape(&v.name),
            v.kind.as_str(),
            v.causality.as_str(),
            v.variability.as_str(),
            v.start.map(|s| s.to_string()).unwrap_or_default(),
            unit,
            display,
            fmt(v.min),
            fmt(v.max),
            html_escape(&v.description),
        ));
    }
    format!(
        r#"<!DOCTYPE html>
<html lang="en">
<head><meta charset="utf-8"><title>{name}</title>
<style>body{{font-family:sans-serif;max-width:70em;margin:2em auto}}table{{border-collapse:collapse}}td,th{{border:1px solid #ccc;padding:0.2em 0.5em;text-align:left}}</style>
</head>
<body>
<h1>{name}</h1>
<p>{description}</p>
<p>FMI 2.0 Co-Simulation, model identifier <code>{id}</code>, GUID <code>{guid}</code>, generated by {tool}.
Forces are those acting on the rotor, positive along the coordinate axes; all values in SI units.</p>
<h2>Variables</h2>
<table>
<tr><th>name</th><th>value reference</th><th>type</th><th>causality</th><th>variability</th><th>start</th><th>unit</th><th>min</th><th>max</th><th>description</th></tr>
{rows}</table>
<h2>Behaviour</h2>
<ul>
<li>Inputs are held constant over each communication step (zero-order hold).</li>
<li>{feedthrough}</li>
<li>Invalid values are refused with <code>fmi2Error</code> and a log message; the instance keeps its last valid state.</li>
<li>The FMU state can be saved, restored and serialized (<code>fmi2GetFMUstate</code>, <code>fmi2SerializeFMUstate</code>).</li>
</ul>
</body>
</html>
"#,
        name = html_escape(&info.model_name),
        description = html_escape(&info.description),
        feedthrough = feedthrough_html(table),
        id = info.model_identifier,
        tool = GENERATION_TOOL,
    )
}
