//! The FMI 2.0 modelDescription XSD (fmi2ModelDescription.xsd and the six files it includes,
//! FMI 2.0.4) as rules of our own: the content model of every element (which children, in which
//! order, how often), its attributes (declared ones only, required ones present, values of their
//! XSD type or enumeration) and no character content where the schema allows none. The schema is
//! transcribed below element by element, in the order of the XSD files, so that a reader can
//! check one against the other; docs/VERIFY.md says why this is not a validator crate.
//!
//! Where libxml2 (which fmpy validates with, through lxml) departs from XML Schema 1.0 the
//! standard is followed: "1e" is not an xs:double (libxml2 accepts it), a dateTime with
//! surrounding blanks is one (its whitespace facet is collapse; libxml2 refuses it).

use quick_xml::events::Event;
use quick_xml::{Reader, XmlVersion};

use super::Finding;

const RULE: &str = "xml.schema";
/// Findings listed per modelDescription; the rest are counted.
const MOST_FINDINGS: usize = 50;

/// The XSD simple types the FMI 2.0 schema uses.
#[derive(Clone, Copy)]
enum Kind {
    /// xs:string, xs:normalizedString: any text.
    Text,
    Double,
    Int,
    UnsignedInt,
    Boolean,
    DateTime,
    /// A restriction of xs:normalizedString by enumeration (whitespace "replace": no trimming).
    OneOf(&'static [&'static str]),
    /// A `fixed` value.
    Fixed(&'static str),
    /// xs:list of xs:unsignedInt.
    UnsignedInts,
    /// xs:list of an enumeration.
    ListOf(&'static [&'static str]),
}

struct Attr {
    name: &'static str,
    kind: Kind,
    required: bool,
}

const fn opt(name: &'static str, kind: Kind) -> Attr {
    Attr { name, kind, required: false }
}

const fn req(name: &'static str, kind: Kind) -> Attr {
    Attr { name, kind, required: true }
}

/// A content model particle: an element, a sequence, a choice, each `min..=max` times
/// (`UNBOUNDED`), as xs:sequence / xs:choice / minOccurs / maxOccurs.
enum Particle {
    Element(&'static str, &'static Type, u32, u32),
    Sequence(&'static [Particle], u32, u32),
    Choice(&'static [Particle], u32, u32),
}

const UNBOUNDED: u32 = u32::MAX;

enum Content {
    /// A complexType with attributes only: no children, no character content, not even blanks.
    Empty,
    /// No type (xs:anyType): any attributes, children and text.
    Anything,
    /// Element-only content: character content other than blanks is refused.
    Elements(Particle),
    /// fmi2Annotation's Tool: `<xs:any processContents="lax" minOccurs="0"/>`, one element of any
    /// name and content.
    AnyOneElement,
}

struct Type {
    attributes: &'static [Attr],
    content: Content,
}

use Kind::*;
use Particle::{Choice, Element as E, Sequence as Seq};

const CAUSALITIES: &[&str] = &["parameter", "calculatedParameter", "input", "output", "local", "independent"];
const VARIABILITIES: &[&str] = &["constant", "fixed", "tunable", "discrete", "continuous"];
const INITIALS: &[&str] = &["exact", "approx", "calculated"];
const DEPENDENCY_KINDS: &[&str] = &["dependent", "constant", "fixed", "tunable", "discrete"];

// fmi2ModelDescription.xsd
static FMI_MODEL_DESCRIPTION: Type = Type {
    attributes: &[
        req("fmiVersion", Fixed("2.0")),
        req("modelName", Text),
        req("guid", Text),
        opt("description", Text),
        opt("author", Text),
        opt("version", Text),
        opt("copyright", Text),
        opt("license", Text),
        opt("generationTool", Text),
        opt("generationDateAndTime", DateTime),
        opt("variableNamingConvention", OneOf(&["flat", "structured"])),
        opt("numberOfEventIndicators", UnsignedInt),
    ],
    content: Content::Elements(Seq(
        &[
            Seq(&[E("ModelExchange", &MODEL_EXCHANGE, 0, 1), E("CoSimulation", &CO_SIMULATION, 0, 1)], 1, 2),
            E("UnitDefinitions", &UNIT_DEFINITIONS, 0, 1),
            E("TypeDefinitions", &TYPE_DEFINITIONS, 0, 1),
            E("LogCategories", &LOG_CATEGORIES, 0, 1),
            E("DefaultExperiment", &DEFAULT_EXPERIMENT, 0, 1),
            E("VendorAnnotations", &ANNOTATION, 0, 1),
            E("ModelVariables", &MODEL_VARIABLES, 1, 1),
            E("ModelStructure", &MODEL_STRUCTURE, 1, 1),
        ],
        1,
        1,
    )),
};

static SOURCE_FILES: Type = Type { attributes: &[], content: Content::Elements(Seq(&[E("File", &FILE, 1, 1)], 1, UNBOUNDED)) };
static FILE: Type = Type { attributes: &[req("name", Text)], content: Content::Empty };

static MODEL_EXCHANGE: Type = Type {
    attributes: &[
        req("modelIdentifier", Text),
        opt("needsExecutionTool", Boolean),
        opt("completedIntegratorStepNotNeeded", Boolean),
        opt("canBeInstantiatedOnlyOncePerProcess", Boolean),
        opt("canNotUseMemoryManagementFunctions", Boolean),
        opt("canGetAndSetFMUstate", Boolean),
        opt("canSerializeFMUstate", Boolean),
        opt("providesDirectionalDerivative", Boolean),
    ],
    content: Content::Elements(Seq(&[E("SourceFiles", &SOURCE_FILES, 0, 1)], 1, 1)),
};

static CO_SIMULATION: Type = Type {
    attributes: &[
        req("modelIdentifier", Text),
        opt("needsExecutionTool", Boolean),
        opt("canHandleVariableCommunicationStepSize", Boolean),
        opt("canInterpolateInputs", Boolean),
        opt("maxOutputDerivativeOrder", UnsignedInt),
        opt("canRunAsynchronuously", Boolean),
        opt("canBeInstantiatedOnlyOncePerProcess", Boolean),
        opt("canNotUseMemoryManagementFunctions", Boolean),
        opt("canGetAndSetFMUstate", Boolean),
        opt("canSerializeFMUstate", Boolean),
        opt("providesDirectionalDerivative", Boolean),
    ],
    content: Content::Elements(Seq(&[E("SourceFiles", &SOURCE_FILES, 0, 1)], 1, 1)),
};

static UNIT_DEFINITIONS: Type = Type { attributes: &[], content: Content::Elements(Seq(&[E("Unit", &UNIT, 1, 1)], 1, UNBOUNDED)) };
static TYPE_DEFINITIONS: Type = Type { attributes: &[], content: Content::Elements(Seq(&[E("SimpleType", &SIMPLE_TYPE, 1, 1)], 1, UNBOUNDED)) };
static LOG_CATEGORIES: Type = Type { attributes: &[], content: Content::Elements(Seq(&[E("Category", &CATEGORY, 1, 1)], 1, UNBOUNDED)) };
static CATEGORY: Type = Type { attributes: &[req("name", Text), opt("description", Text)], content: Content::Empty };

static DEFAULT_EXPERIMENT: Type =
    Type { attributes: &[opt("startTime", Double), opt("stopTime", Double), opt("tolerance", Double), opt("stepSize", Double)], content: Content::Empty };

static MODEL_VARIABLES: Type = Type { attributes: &[], content: Content::Elements(Seq(&[E("ScalarVariable", &SCALAR_VARIABLE, 1, 1)], 1, UNBOUNDED)) };

static MODEL_STRUCTURE: Type = Type {
    attributes: &[],
    content: Content::Elements(Seq(
        &[E("Outputs", &VARIABLE_DEPENDENCY, 0, 1), E("Derivatives", &VARIABLE_DEPENDENCY, 0, 1), E("InitialUnknowns", &VARIABLE_DEPENDENCY, 0, 1)],
        1,
        1,
    )),
};

// fmi2VariableDependency.xsd (InitialUnknowns repeats the same declaration inline).
static VARIABLE_DEPENDENCY: Type = Type { attributes: &[], content: Content::Elements(Seq(&[E("Unknown", &UNKNOWN, 1, 1)], 1, UNBOUNDED)) };
static UNKNOWN: Type =
    Type { attributes: &[req("index", UnsignedInt), opt("dependencies", UnsignedInts), opt("dependenciesKind", ListOf(DEPENDENCY_KINDS))], content: Content::Empty };

// fmi2ScalarVariable.xsd
static SCALAR_VARIABLE: Type = Type {
    attributes: &[
        req("name", Text),
        req("valueReference", UnsignedInt),
        opt("description", Text),
        opt("causality", OneOf(CAUSALITIES)),
        opt("variability", OneOf(VARIABILITIES)),
        opt("initial", OneOf(INITIALS)),
        opt("canHandleMultipleSetPerTimeInstant", Boolean),
    ],
    content: Content::Elements(Seq(
        &[
            Choice(
                &[
                    E("Real", &VARIABLE_REAL, 1, 1),
                    E("Integer", &VARIABLE_INTEGER, 1, 1),
                    E("Boolean", &VARIABLE_BOOLEAN, 1, 1),
                    E("String", &VARIABLE_STRING, 1, 1),
                    E("Enumeration", &VARIABLE_ENUMERATION, 1, 1),
                ],
                1,
                1,
            ),
            E("Annotations", &ANNOTATION, 0, 1),
        ],
        1,
        1,
    )),
};

static VARIABLE_REAL: Type = Type {
    attributes: &[
        opt("declaredType", Text),
        // fmi2RealAttributes (fmi2AttributeGroups.xsd)
        opt("quantity", Text),
        opt("unit", Text),
        opt("displayUnit", Text),
        opt("relativeQuantity", Boolean),
        opt("min", Double),
        opt("max", Double),
        opt("nominal", Double),
        opt("unbounded", Boolean),
        opt("start", Double),
        opt("derivative", UnsignedInt),
        opt("reinit", Boolean),
    ],
    content: Content::Empty,
};
static VARIABLE_INTEGER: Type =
    Type { attributes: &[opt("declaredType", Text), opt("quantity", Text), opt("min", Int), opt("max", Int), opt("start", Int)], content: Content::Empty };
static VARIABLE_BOOLEAN: Type = Type { attributes: &[opt("declaredType", Text), opt("start", Boolean)], content: Content::Empty };
static VARIABLE_STRING: Type = Type { attributes: &[opt("declaredType", Text), opt("start", Text)], content: Content::Empty };
static VARIABLE_ENUMERATION: Type =
    Type { attributes: &[req("declaredType", Text), opt("quantity", Text), opt("min", Int), opt("max", Int), opt("start", Int)], content: Content::Empty };

// fmi2Type.xsd
static SIMPLE_TYPE: Type = Type {
    attributes: &[req("name", Text), opt("description", Text)],
    content: Content::Elements(Seq(
        &[Choice(
            &[
                E("Real", &TYPE_REAL, 1, 1),
                E("Integer", &TYPE_INTEGER, 1, 1),
                E("Boolean", &ANY_TYPE, 1, 1),
                E("String", &ANY_TYPE, 1, 1),
                E("Enumeration", &TYPE_ENUMERATION, 1, 1),
            ],
            1,
            1,
        )],
        1,
        1,
    )),
};
static TYPE_REAL: Type = Type {
    attributes: &[
        opt("quantity", Text),
        opt("unit", Text),
        opt("displayUnit", Text),
        opt("relativeQuantity", Boolean),
        opt("min", Double),
        opt("max", Double),
        opt("nominal", Double),
        opt("unbounded", Boolean),
    ],
    content: Content::Empty,
};
static TYPE_INTEGER: Type = Type { attributes: &[opt("quantity", Text), opt("min", Int), opt("max", Int)], content: Content::Empty };
static TYPE_ENUMERATION: Type = Type { attributes: &[opt("quantity", Text)], content: Content::Elements(Seq(&[E("Item", &ITEM, 1, 1)], 1, UNBOUNDED)) };
static ITEM: Type = Type { attributes: &[req("name", Text), req("value", Int), opt("description", Text)], content: Content::Empty };
/// `<xs:element name="Boolean"/>` in fmi2Type.xsd: no type given, so xs:anyType.
static ANY_TYPE: Type = Type { attributes: &[], content: Content::Anything };

// fmi2Unit.xsd
static UNIT: Type = Type {
    attributes: &[req("name", Text)],
    content: Content::Elements(Seq(&[E("BaseUnit", &BASE_UNIT, 0, 1), Seq(&[E("DisplayUnit", &DISPLAY_UNIT, 1, 1)], 0, UNBOUNDED)], 1, 1)),
};
static BASE_UNIT: Type = Type {
    attributes: &[
        opt("kg", Int),
        opt("m", Int),
        opt("s", Int),
        opt("A", Int),
        opt("K", Int),
        opt("mol", Int),
        opt("cd", Int),
        opt("rad", Int),
        opt("factor", Double),
        opt("offset", Double),
    ],
    content: Content::Empty,
};
static DISPLAY_UNIT: Type = Type { attributes: &[req("name", Text), opt("factor", Double), opt("offset", Double)], content: Content::Empty };

// fmi2Annotation.xsd
static ANNOTATION: Type = Type { attributes: &[], content: Content::Elements(Seq(&[E("Tool", &TOOL, 1, 1)], 1, UNBOUNDED)) };
static TOOL: Type = Type { attributes: &[req("name", Text)], content: Content::AnyOneElement };

/// The document as a tree: what the schema looks at.
struct Node {
    name: String,
    attributes: Vec<(String, String)>,
    children: Vec<Node>,
    /// Character content (CDATA included): any at all, and any other than blanks.
    has_text: bool,
    has_non_blank_text: bool,
    line: usize,
}

fn line_of(text: &str, byte: u64) -> usize {
    let end = (byte as usize).min(text.len());
    text.as_bytes()[..end].iter().filter(|&&b| b == b'\n').count() + 1
}

/// The element tree of a well-formed document (None when it is not: `model::parse` reports that).
fn tree(text: &str) -> Option<Node> {
    let mut reader = Reader::from_str(text);
    let mut stack: Vec<Node> = Vec::new();
    loop {
        let position = reader.buffer_position();
        let event = reader.read_event().ok()?;
        let element = match &event {
            Event::Start(e) | Event::Empty(e) => e,
            Event::End(_) => {
                let done = stack.pop()?;
                match stack.last_mut() {
                    Some(parent) => parent.children.push(done),
                    None => return Some(done),
                }
                continue;
            }
            Event::Text(t) => {
                if let Some(n) = stack.last_mut() {
                    n.has_text = true;
                    n.has_non_blank_text |= t.bytes().any(|b| !b.is_ascii_whitespace());
                }
                continue;
            }
            Event::CData(t) => {
                if let Some(n) = stack.last_mut() {
                    n.has_text |= !t.is_empty();
                    n.has_non_blank_text |= t.bytes().any(|b| !b.is_ascii_whitespace());
                }
                continue;
            }
            Event::GeneralRef(_) => {
                // An entity or character reference in content is character content.
                if let Some(n) = stack.last_mut() {
                    n.has_text = true;
                    n.has_non_blank_text = true;
                }
                continue;
            }
            Event::Eof => return None,
            _ => continue,
        };
        let mut attributes = Vec::new();
        for a in element.attributes() {
            let a = a.ok()?;
            attributes.push((a.key.as_ref().to_owned(), a.normalized_value(XmlVersion::Implicit1_0).ok()?.into_owned()));
        }
        let node = Node {
            name: element.name().as_ref().to_owned(),
            attributes,
            children: Vec::new(),
            has_text: false,
            has_non_blank_text: false,
            line: line_of(text, position),
        };
        if matches!(event, Event::Empty(_)) {
            match stack.last_mut() {
                Some(parent) => parent.children.push(node),
                None => return Some(node),
            }
        } else {
            stack.push(node);
        }
    }
}

/// The findings of the schema on `text` (nothing when it is not well-formed XML).
pub fn check(text: &str) -> Vec<Finding> {
    let Some(root) = tree(text) else { return Vec::new() };
    let mut findings = Vec::new();
    if root.name != "fmiModelDescription" {
        findings.push(Finding::new(RULE, format!("line {}", root.line), format!("root element <{}>: the schema declares only <fmiModelDescription>", root.name)));
        return findings;
    }
    // The schema has no target namespace: a default namespace puts every element outside it.
    if let Some((_, ns)) = root.attributes.iter().find(|(k, v)| k == "xmlns" && !v.is_empty()) {
        findings.push(Finding::new(RULE, format!("fmiModelDescription (line {})", root.line), format!("default namespace \"{ns}\": the FMI 2.0 schema's elements are in no namespace")));
        return findings;
    }
    element(&root, &FMI_MODEL_DESCRIPTION, &root.name, &mut findings);
    if findings.len() > MOST_FINDINGS {
        let more = findings.len() - MOST_FINDINGS;
        findings.truncate(MOST_FINDINGS);
        findings.push(Finding::new(RULE, "modelDescription.xml".into(), format!("and {more} more schema findings")));
    }
    findings
}

fn element(node: &Node, ty: &Type, path: &str, f: &mut Vec<Finding>) {
    let here = format!("{path} (line {})", node.line);
    if !matches!(ty.content, Content::Anything) {
        attributes(node, ty, &here, f);
    }
    match &ty.content {
        Content::Anything => {}
        Content::Empty => {
            if !node.children.is_empty() || node.has_text {
                let what = if node.children.is_empty() { "character content".to_string() } else { format!("child element <{}>", node.children[0].name) };
                f.push(Finding::new(RULE, here, format!("{what} is not allowed: the content type is empty")));
            }
        }
        Content::AnyOneElement => {
            if node.has_non_blank_text {
                f.push(Finding::new(RULE, here.clone(), "character content is not allowed (element-only content)".into()));
            }
            if let Some(extra) = node.children.get(1) {
                f.push(Finding::new(RULE, format!("{path}/{} (line {})", extra.name, extra.line), "not expected: <Tool> holds at most one element".into()));
            }
        }
        Content::Elements(model) => {
            if node.has_non_blank_text {
                f.push(Finding::new(RULE, here.clone(), "character content is not allowed (element-only content)".into()));
            }
            let names: Vec<&str> = node.children.iter().map(|c| c.name.as_str()).collect();
            if let Err((at, expected)) = Nfa::of(model).run(&names) {
                let expected = expected.join(", ");
                match node.children.get(at) {
                    Some(c) => f.push(Finding::new(RULE, format!("{path}/{} (line {})", c.name, c.line), format!("element <{}> is not expected here; expected: {expected}", c.name))),
                    None => f.push(Finding::new(RULE, here.clone(), format!("incomplete content: missing {expected}"))),
                }
            }
            // Children the content model declares are checked by their declaration, even when
            // out of place; undeclared ones were reported above.
            for c in &node.children {
                if let Some(child_type) = declared_child(model, &c.name) {
                    element(c, child_type, &format!("{path}/{}", c.name), f);
                }
            }
        }
    }
}

fn declared_child(p: &Particle, name: &str) -> Option<&'static Type> {
    match p {
        Particle::Element(n, t, _, _) => (*n == name).then_some(*t),
        Particle::Sequence(ps, _, _) | Particle::Choice(ps, _, _) => ps.iter().find_map(|p| declared_child(p, name)),
    }
}

fn attributes(node: &Node, ty: &Type, here: &str, f: &mut Vec<Finding>) {
    for (key, value) in &node.attributes {
        // Namespace declarations are not attributes; the xsi attributes are allowed everywhere
        // (XML Schema 1.0, 3.2.7).
        if key == "xmlns" || key.starts_with("xmlns:") || key.starts_with("xsi:") {
            continue;
        }
        match ty.attributes.iter().find(|a| a.name == key) {
            None => f.push(Finding::new(RULE, here.to_string(), format!("attribute '{key}' is not allowed"))),
            Some(a) => {
                if let Err(why) = valid(a.kind, value) {
                    f.push(Finding::new(RULE, here.to_string(), format!("attribute '{key}': \"{value}\" {why}")));
                }
            }
        }
    }
    for a in ty.attributes.iter().filter(|a| a.required) {
        if !node.attributes.iter().any(|(k, _)| k == a.name) {
            f.push(Finding::new(RULE, here.to_string(), format!("the required attribute '{}' is missing", a.name)));
        }
    }
}

/// Err(why) when `value` is not of the XSD type (after its whitespace facet).
fn valid(kind: Kind, value: &str) -> Result<(), String> {
    let collapsed = value.trim_matches(|c| c == ' ' || c == '\t' || c == '\n' || c == '\r');
    let ok = match kind {
        Text => true,
        Double => is_double(collapsed),
        Int => integer(collapsed).is_some_and(|n| i128::from(i32::MIN) <= n && n <= i128::from(i32::MAX)),
        UnsignedInt => integer(collapsed).is_some_and(|n| (0..=i128::from(u32::MAX)).contains(&n)),
        Boolean => matches!(collapsed, "true" | "false" | "1" | "0"),
        DateTime => is_date_time(collapsed),
        OneOf(values) => {
            if !values.contains(&value) {
                return Err(format!("is not one of {}", values.join(", ")));
            }
            true
        }
        Fixed(v) => {
            if value != v {
                return Err(format!("is not the fixed value \"{v}\""));
            }
            true
        }
        UnsignedInts => {
            if let Some(bad) = value.split_ascii_whitespace().find(|x| valid(UnsignedInt, x).is_err()) {
                return Err(format!("is not a list of xs:unsignedInt ('{bad}')"));
            }
            true
        }
        ListOf(values) => {
            if let Some(bad) = value.split_ascii_whitespace().find(|x| !values.contains(x)) {
                return Err(format!("is not a list of {} ('{bad}')", values.join(", ")));
            }
            true
        }
    };
    if ok {
        return Ok(());
    }
    let name = match kind {
        Double => "xs:double",
        Int => "xs:int",
        UnsignedInt => "xs:unsignedInt",
        Boolean => "xs:boolean (true, false, 1, 0)",
        DateTime => "xs:dateTime (YYYY-MM-DDThh:mm:ss[.s][Z|+hh:mm])",
        _ => "of its type",
    };
    Err(format!("is not a valid {name}"))
}

/// xs:integer lexical form: an optional sign and at least one digit.
fn integer(s: &str) -> Option<i128> {
    let digits = s.strip_prefix(['+', '-']).unwrap_or(s);
    if digits.is_empty() || !digits.bytes().all(|b| b.is_ascii_digit()) || digits.len() > 30 {
        return None;
    }
    s.parse::<i128>().ok()
}

/// xs:double lexical form: (sign) digits with an optional point (at least one digit), an optional
/// exponent e/E (sign) digits; or INF, -INF, NaN.
fn is_double(s: &str) -> bool {
    if matches!(s, "INF" | "-INF" | "NaN") {
        return true;
    }
    let s = s.strip_prefix(['+', '-']).unwrap_or(s);
    let (mantissa, exponent) = match s.find(['e', 'E']) {
        Some(i) => (&s[..i], Some(&s[i + 1..])),
        None => (s, None),
    };
    let (whole, fraction) = mantissa.split_once('.').unwrap_or((mantissa, ""));
    let digits = |x: &str| x.bytes().all(|b| b.is_ascii_digit());
    let mantissa_ok = digits(whole) && digits(fraction) && !(whole.is_empty() && fraction.is_empty());
    let exponent_ok = exponent.is_none_or(|e| {
        let e = e.strip_prefix(['+', '-']).unwrap_or(e);
        !e.is_empty() && digits(e)
    });
    mantissa_ok && exponent_ok
}

/// xs:dateTime: '-'? yyyy '-' mm '-' dd 'T' hh ':' mm ':' ss ('.' s+)? (Z | (+|-)hh:mm)?, with
/// the day within its month (leap years) and 24:00:00 allowed (XML Schema 1.0, 3.2.7).
fn is_date_time(s: &str) -> bool {
    let s = s.strip_prefix('-').unwrap_or(s);
    let Some((date, time)) = s.split_once('T') else { return false };
    let fields: Vec<&str> = date.split('-').collect();
    let number = |x: &str, len: usize| (x.len() == len && x.bytes().all(|b| b.is_ascii_digit())).then(|| x.parse::<u32>().unwrap_or(0));
    let [year, month, day] = fields[..] else { return false };
    if year.len() < 4 || (year.len() > 4 && year.starts_with('0')) || !year.bytes().all(|b| b.is_ascii_digit()) {
        return false;
    }
    let year_value: u64 = year.parse().unwrap_or(0);
    let (Some(month), Some(day)) = (number(month, 2), number(day, 2)) else { return false };
    let leap = year_value % 4 == 0 && (year_value % 100 != 0 || year_value % 400 == 0);
    let days = match month {
        1 | 3 | 5 | 7 | 8 | 10 | 12 => 31,
        4 | 6 | 9 | 11 => 30,
        2 if leap => 29,
        2 => 28,
        _ => return false,
    };
    if year_value == 0 || day == 0 || day > days {
        return false;
    }
    // The time, then the optional zone.
    let (clock, zone) = match time.find(['Z', '+', '-']) {
        Some(i) => (&time[..i], &time[i..]),
        None => (time, ""),
    };
    let (hms, fraction) = clock.split_once('.').unwrap_or((clock, ""));
    if clock.contains('.') && (fraction.is_empty() || !fraction.bytes().all(|b| b.is_ascii_digit())) {
        return false;
    }
    let parts: Vec<&str> = hms.split(':').collect();
    let [h, m, sec] = parts[..] else { return false };
    let (Some(h), Some(m), Some(sec)) = (number(h, 2), number(m, 2), number(sec, 2)) else { return false };
    let midnight_end = h == 24 && m == 0 && sec == 0 && fraction.bytes().all(|b| b == b'0');
    if !(midnight_end || (h < 24 && m < 60 && sec < 60)) {
        return false;
    }
    match zone {
        "" | "Z" => true,
        z => {
            let Some((zh, zm)) = z[1..].split_once(':') else { return false };
            let (Some(zh), Some(zm)) = (number(zh, 2), number(zm, 2)) else { return false };
            zm < 60 && (zh < 14 || (zh == 14 && zm == 0))
        }
    }
}

/// A content model compiled to a Thompson NFA over child element names: the children are
/// matched with the set of reachable states, so the first child no state accepts, and what the
/// states before it would have accepted, name the problem.
struct Nfa {
    /// Per state: epsilon moves, and moves on an element name.
    epsilon: Vec<Vec<usize>>,
    on: Vec<Vec<(&'static str, usize)>>,
    accept: usize,
}

impl Nfa {
    fn of(p: &Particle) -> Nfa {
        let mut n = Nfa { epsilon: Vec::new(), on: Vec::new(), accept: 0 };
        let start = n.state();
        let end = n.build(p, start);
        n.accept = end;
        n
    }

    fn state(&mut self) -> usize {
        self.epsilon.push(Vec::new());
        self.on.push(Vec::new());
        self.epsilon.len() - 1
    }

    /// Adds `p` from state `from`; returns the state after it.
    fn build(&mut self, p: &Particle, from: usize) -> usize {
        let (min, max) = match p {
            Particle::Element(_, _, a, b) | Particle::Sequence(_, a, b) | Particle::Choice(_, a, b) => (*a, *b),
        };
        let mut at = from;
        // The required repetitions, then the optional ones (or a loop when unbounded).
        for _ in 0..min {
            at = self.once(p, at);
        }
        if max == UNBOUNDED {
            let loop_start = self.state();
            self.epsilon[at].push(loop_start);
            let loop_end = self.once(p, loop_start);
            self.epsilon[loop_end].push(loop_start);
            let after = self.state();
            self.epsilon[loop_start].push(after);
            return after;
        }
        let after = self.state();
        for _ in min..max {
            self.epsilon[at].push(after);
            at = self.once(p, at);
        }
        self.epsilon[at].push(after);
        after
    }

    fn once(&mut self, p: &Particle, from: usize) -> usize {
        match p {
            Particle::Element(name, _, _, _) => {
                let to = self.state();
                self.on[from].push((name, to));
                to
            }
            Particle::Sequence(ps, _, _) => ps.iter().fold(from, |at, q| self.build(q, at)),
            Particle::Choice(ps, _, _) => {
                let end = self.state();
                for q in ps.iter() {
                    let branch = self.build(q, from);
                    self.epsilon[branch].push(end);
                }
                end
            }
        }
    }

    fn closure(&self, states: Vec<usize>) -> Vec<usize> {
        let mut seen = vec![false; self.epsilon.len()];
        let mut stack = states;
        let mut out = Vec::new();
        while let Some(s) = stack.pop() {
            if !std::mem::replace(&mut seen[s], true) {
                out.push(s);
                stack.extend(&self.epsilon[s]);
            }
        }
        out
    }

    fn expected(&self, states: &[usize]) -> Vec<String> {
        let mut names: Vec<String> = Vec::new();
        for &s in states {
            for (n, _) in &self.on[s] {
                if !names.iter().any(|x| x == n) {
                    names.push(n.to_string());
                }
            }
        }
        if states.contains(&self.accept) {
            names.push("(the end of the element)".into());
        }
        names
    }

    /// Ok, or Err((index of the first child not accepted, or the number of children when the
    /// content ends too early; the element names expected there)).
    fn run(&self, names: &[&str]) -> Result<(), (usize, Vec<String>)> {
        let mut states = self.closure(vec![0]);
        for (i, name) in names.iter().enumerate() {
            let next: Vec<usize> = states.iter().flat_map(|&s| self.on[s].iter().filter(|(n, _)| n == name).map(|(_, to)| *to)).collect();
            if next.is_empty() {
                return Err((i, self.expected(&states)));
            }
            states = self.closure(next);
        }
        if states.contains(&self.accept) {
            Ok(())
        } else {
            Err((names.len(), self.expected(&states)))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn simple_types_follow_xml_schema() {
        for d in ["1", "-1.5", "+.5", "1.", "1e5", "2.5E-3", "INF", "-INF", "NaN", " 3 "] {
            assert!(valid(Double, d).is_ok(), "{d}");
        }
        for d in ["", "1e", "e5", ".", "inf", "+INF", "1,5", "0x10", "1 2"] {
            assert!(valid(Double, d).is_err(), "{d}");
        }
        assert!(valid(Int, "2147483647").is_ok() && valid(Int, "-2147483648").is_ok() && valid(Int, "+007").is_ok());
        assert!(valid(Int, "2147483648").is_err() && valid(Int, "1.0").is_err() && valid(Int, "").is_err());
        assert!(valid(UnsignedInt, "4294967295").is_ok() && valid(UnsignedInt, "-0").is_ok());
        assert!(valid(UnsignedInt, "4294967296").is_err() && valid(UnsignedInt, "-1").is_err());
        assert!(valid(Boolean, " true ").is_ok() && valid(Boolean, "TRUE").is_err() && valid(Boolean, "yes").is_err());
        for t in ["2020-01-01T00:00:00Z", "2020-01-01T00:00:00", "2020-02-29T24:00:00", "2020-01-01T10:00:00.123+05:30", "12020-01-01T00:00:00Z"] {
            assert!(is_date_time(t), "{t}");
        }
        for t in ["2020-01-01", "2020-01-01T00:00Z", "2019-02-29T00:00:00Z", "2020-13-01T00:00:00Z", "2020-01-01T24:00:01Z", "2020-1-01T00:00:00Z", "2020-01-01T00:00:00+15:00"] {
            assert!(!is_date_time(t), "{t}");
        }
    }

    #[test]
    fn content_models_accept_what_the_xsd_accepts() {
        let Content::Elements(root) = &FMI_MODEL_DESCRIPTION.content else { unreachable!() };
        let nfa = Nfa::of(root);
        assert!(nfa.run(&["CoSimulation", "ModelVariables", "ModelStructure"]).is_ok());
        assert!(nfa.run(&["ModelExchange", "CoSimulation", "UnitDefinitions", "TypeDefinitions", "LogCategories", "DefaultExperiment", "VendorAnnotations", "ModelVariables", "ModelStructure"]).is_ok());
        // (ModelExchange?, CoSimulation?) twice at most: CoSimulation before ModelExchange is legal.
        assert!(nfa.run(&["CoSimulation", "ModelExchange", "ModelVariables", "ModelStructure"]).is_ok());
        assert!(nfa.run(&["CoSimulation", "CoSimulation", "CoSimulation", "ModelVariables", "ModelStructure"]).is_err());
        assert_eq!(nfa.run(&["CoSimulation", "ModelVariables", "DefaultExperiment", "ModelStructure"]).unwrap_err().0, 2);
        let (at, expected) = nfa.run(&["CoSimulation", "ModelVariables"]).unwrap_err();
        assert_eq!((at, expected), (2, vec!["ModelStructure".to_string()]));
        let Content::Elements(unit) = &UNIT.content else { unreachable!() };
        let nfa = Nfa::of(unit);
        assert!(nfa.run(&[]).is_ok() && nfa.run(&["BaseUnit", "DisplayUnit", "DisplayUnit"]).is_ok() && nfa.run(&["DisplayUnit"]).is_ok());
        assert!(nfa.run(&["DisplayUnit", "BaseUnit"]).is_err() && nfa.run(&["BaseUnit", "BaseUnit"]).is_err());
    }
}
