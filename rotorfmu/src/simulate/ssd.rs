//! SystemStructure.ssd (SSP 1.0) read into plain structs: the one System's components, their
//! parameter bindings (inline or in an .ssv file of the archive), the connections, the
//! DefaultExperiment and the OSP fixed-step annotation. Element names are matched by their
//! local name, so any namespace prefix works (libcosim insists on `ssd:`; we do not).

use std::path::Path;

use quick_xml::events::{BytesStart, Event};
use quick_xml::{Reader, XmlVersion};

#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    Real(f64),
    Integer(i32),
    Boolean(bool),
}

#[derive(Debug, Clone)]
pub struct Component {
    pub name: String,
    /// Relative to the archive's root, as written in `source`.
    pub source: String,
    /// Parameter bindings in document order: variable name and value.
    pub parameters: Vec<(String, Value)>,
}

#[derive(Debug, Clone)]
pub struct Connection {
    pub start_element: String,
    pub start_connector: String,
    pub end_element: String,
    pub end_connector: String,
}

#[derive(Debug, Clone, Default)]
pub struct Ssd {
    pub system_name: String,
    pub components: Vec<Component>,
    pub connections: Vec<Connection>,
    pub start_time: Option<f64>,
    pub stop_time: Option<f64>,
    /// `osp:FixedStepAlgorithm baseStepSize` (SSP 1.0 itself has no step size).
    pub base_step_size: Option<f64>,
}

fn local(name: &str) -> &str {
    name.rsplit(':').next().unwrap_or(name)
}

fn attributes(e: &BytesStart) -> Result<Vec<(String, String)>, String> {
    let mut out = Vec::new();
    for a in e.attributes() {
        let a = a.map_err(|err| format!("malformed attribute: {err}"))?;
        let key: String = a.key.as_ref().to_owned();
        let value = a.normalized_value(XmlVersion::Implicit1_0).map_err(|err| format!("attribute '{key}': {err}"))?;
        out.push((local(&key).to_string(), value.into_owned()));
    }
    Ok(out)
}

fn get<'a>(attrs: &'a [(String, String)], name: &str) -> Option<&'a str> {
    attrs.iter().find(|(k, _)| k == name).map(|(_, v)| v.as_str())
}

fn required<'a>(attrs: &'a [(String, String)], name: &str, element: &str) -> Result<&'a str, String> {
    get(attrs, name).ok_or_else(|| format!("<{element}> without the attribute '{name}'"))
}

fn time(attrs: &[(String, String)], name: &str, element: &str) -> Result<Option<f64>, String> {
    get(attrs, name)
        .map(|v| v.trim().parse::<f64>().ok().filter(|x| x.is_finite()).ok_or_else(|| format!("<{element} {name}=\"{v}\">: not a finite number")))
        .transpose()
}

/// The `ssv:Parameter` elements of a parameter set (SystemStructureParameterValues), with an
/// optional binding `prefix` removed from their names.
fn parameter_values(text: &str, prefix: &str, out: &mut Vec<(String, Value)>) -> Result<(), String> {
    let mut reader = Reader::from_str(text);
    let mut current: Option<String> = None;
    loop {
        let event = reader.read_event().map_err(|e| format!("not well-formed XML: {e}"))?;
        let (element, empty) = match &event {
            Event::Start(e) => (e.clone(), false),
            Event::Empty(e) => (e.clone(), true),
            Event::End(e) => {
                let name: String = e.name().as_ref().to_owned();
                if local(&name) == "Parameter" {
                    current = None;
                }
                continue;
            }
            Event::Eof => return Ok(()),
            _ => continue,
        };
        let name: String = element.name().as_ref().to_owned();
        let attrs = attributes(&element)?;
        match (local(&name), current.as_ref()) {
            ("Parameter", _) => {
                let full = required(&attrs, "name", "Parameter")?;
                let stripped = full.strip_prefix(prefix).unwrap_or(full).to_string();
                if !empty {
                    current = Some(stripped);
                }
            }
            (kind @ ("Real" | "Integer" | "Boolean" | "String" | "Enumeration" | "Binary"), Some(parameter)) => {
                let text = required(&attrs, "value", kind)?;
                let value = match kind {
                    "Real" => Value::Real(text.trim().parse().map_err(|_| format!("parameter '{parameter}': Real value \"{text}\" is not a number"))?),
                    "Integer" => Value::Integer(text.trim().parse().map_err(|_| format!("parameter '{parameter}': Integer value \"{text}\" is not an integer"))?),
                    "Boolean" => Value::Boolean(match text.trim() {
                        "true" | "1" => true,
                        "false" | "0" => false,
                        _ => return Err(format!("parameter '{parameter}': Boolean value \"{text}\" is not true or false")),
                    }),
                    other => return Err(format!("parameter '{parameter}': {other} values are not supported (Real, Integer, Boolean)")),
                };
                out.push((parameter.clone(), value));
            }
            _ => {}
        }
    }
}

/// Parses the SSD; `archive_root` is where the archive was unpacked (for `.ssv` sources).
pub fn parse(text: &str, archive_root: &Path) -> Result<Ssd, String> {
    let mut reader = Reader::from_str(text);
    let mut ssd = Ssd::default();
    let mut path: Vec<String> = Vec::new();
    // Inline parameter sets are collected as text spans and read by `parameter_values`.
    let mut inline_binding: Option<(usize, String)> = None;
    let mut systems = 0;
    loop {
        let before = reader.buffer_position() as usize;
        let event = reader.read_event().map_err(|e| format!("SystemStructure.ssd: not well-formed XML: {e}"))?;
        let (element, empty) = match &event {
            Event::Start(e) => (e.clone(), false),
            Event::Empty(e) => (e.clone(), true),
            Event::End(e) => {
                let name: String = e.name().as_ref().to_owned();
                if local(&name) == "ParameterBinding" {
                    if let Some((start, prefix)) = inline_binding.take() {
                        let span = &text[start..reader.buffer_position() as usize];
                        let component = ssd.components.last_mut().ok_or("a ParameterBinding outside a Component")?;
                        parameter_values(span, &prefix, &mut component.parameters)
                            .map_err(|e| format!("SystemStructure.ssd: component '{}': {e}", component.name))?;
                    }
                }
                path.pop();
                continue;
            }
            Event::Eof => break,
            _ => continue,
        };
        let name: String = element.name().as_ref().to_owned();
        let name = local(&name).to_string();
        let attrs = attributes(&element).map_err(|e| format!("SystemStructure.ssd: <{name}>: {e}"))?;
        let parent = path.last().map(String::as_str).unwrap_or("");
        match (parent, name.as_str()) {
            ("", "SystemStructureDescription") => {}
            ("", other) => return Err(format!("SystemStructure.ssd: the root element is <{other}>, expected <ssd:SystemStructureDescription>")),
            ("SystemStructureDescription", "System") => {
                systems += 1;
                ssd.system_name = get(&attrs, "name").unwrap_or_default().to_string();
            }
            ("Elements", "System") => return Err("SystemStructure.ssd: nested systems are not supported".into()),
            ("Elements", "SignalDictionaryReference") => return Err("SystemStructure.ssd: signal dictionaries are not supported".into()),
            ("Elements", "Component") => {
                let component = required(&attrs, "name", "Component")?.to_string();
                if let Some(kind) = get(&attrs, "type").filter(|t| *t != "application/x-fmu-sharedlibrary") {
                    return Err(format!("SystemStructure.ssd: component '{component}' has type \"{kind}\"; only FMUs (application/x-fmu-sharedlibrary) are supported"));
                }
                let source = required(&attrs, "source", "Component")?.to_string();
                ssd.components.push(Component { name: component, source, parameters: Vec::new() });
            }
            ("ParameterBindings", "ParameterBinding") => {
                let prefix = get(&attrs, "prefix").unwrap_or_default().to_string();
                let component = ssd.components.last_mut().filter(|_| path.iter().any(|p| p == "Component"));
                let Some(component) = component else {
                    return Err("SystemStructure.ssd: parameter bindings of a system are not supported (only of components)".into());
                };
                match get(&attrs, "source") {
                    Some(source) => {
                        let file = archive_root.join(source);
                        let values = std::fs::read_to_string(&file).map_err(|e| format!("SystemStructure.ssd: component '{}': parameter file {source}: {e}", component.name))?;
                        parameter_values(&values, &prefix, &mut component.parameters)
                            .map_err(|e| format!("SystemStructure.ssd: component '{}': {source}: {e}", component.name))?;
                    }
                    None if !empty => inline_binding = Some((before, prefix)),
                    None => {}
                }
            }
            ("Connections", "Connection") => {
                let connection = Connection {
                    start_element: get(&attrs, "startElement").unwrap_or_default().to_string(),
                    start_connector: required(&attrs, "startConnector", "Connection")?.to_string(),
                    end_element: get(&attrs, "endElement").unwrap_or_default().to_string(),
                    end_connector: required(&attrs, "endConnector", "Connection")?.to_string(),
                };
                if connection.start_element.is_empty() || connection.end_element.is_empty() {
                    return Err(format!(
                        "SystemStructure.ssd: connection {}.{} -> {}.{}: system-level connectors are not supported",
                        connection.start_element, connection.start_connector, connection.end_element, connection.end_connector
                    ));
                }
                ssd.connections.push(connection);
            }
            ("Connection", "LinearTransformation" | "BooleanMappingTransformation" | "IntegerMappingTransformation" | "EnumerationMappingTransformation") => {
                let c = ssd.connections.last().ok_or("a transformation outside a Connection")?;
                return Err(format!(
                    "SystemStructure.ssd: connection {}.{} -> {}.{}: {name} is not supported",
                    c.start_element, c.start_connector, c.end_element, c.end_connector
                ));
            }
            ("SystemStructureDescription", "DefaultExperiment") => {
                ssd.start_time = time(&attrs, "startTime", "DefaultExperiment")?;
                ssd.stop_time = time(&attrs, "stopTime", "DefaultExperiment")?;
            }
            ("Algorithm", "FixedStepAlgorithm") => ssd.base_step_size = time(&attrs, "baseStepSize", "osp:FixedStepAlgorithm")?,
            _ => {}
        }
        if !empty {
            path.push(name);
        }
    }
    if systems != 1 {
        return Err(format!("SystemStructure.ssd: expected one <ssd:System>, found {systems}"));
    }
    Ok(ssd)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Another tool's SSD: other prefixes for the SSP namespaces, a binding with a prefix, an
    /// Integer and a Boolean value, a connection written before the components it joins.
    const OTHER_PREFIXES: &str = r#"<?xml version="1.0"?>
<a:SystemStructureDescription xmlns:a="http://ssp-standard.org/SSP1/SystemStructureDescription" xmlns:v="http://ssp-standard.org/SSP1/SystemStructureParameterValues" version="1.0" name="s">
  <a:System name="plant">
    <a:Elements>
      <a:Component name="m" source="resources/m.fmu">
        <a:ParameterBindings>
          <a:ParameterBinding prefix="m.">
            <a:ParameterValues>
              <v:ParameterSet version="1.0" name="set"><v:Parameters>
                <v:Parameter name="m.k"><v:Real value="2.5"/></v:Parameter>
                <v:Parameter name="m.n"><v:Integer value="3"/></v:Parameter>
                <v:Parameter name="m.on"><v:Boolean value="true"/></v:Parameter>
              </v:Parameters></v:ParameterSet>
            </a:ParameterValues>
          </a:ParameterBinding>
        </a:ParameterBindings>
      </a:Component>
      <a:Component name="c" source="resources/c.fmu"/>
    </a:Elements>
    <a:Connections>
      <a:Connection startElement="m" startConnector="y" endElement="c" endConnector="u"/>
    </a:Connections>
  </a:System>
  <a:DefaultExperiment startTime="0.5" stopTime="2"/>
</a:SystemStructureDescription>"#;

    #[test]
    fn reads_an_ssd_with_other_prefixes_and_a_prefixed_binding() {
        let ssd = parse(OTHER_PREFIXES, Path::new("/nonexistent")).unwrap();
        assert_eq!(ssd.system_name, "plant");
        assert_eq!(ssd.components.iter().map(|c| (c.name.as_str(), c.source.as_str())).collect::<Vec<_>>(), [("m", "resources/m.fmu"), ("c", "resources/c.fmu")]);
        assert_eq!(
            ssd.components[0].parameters,
            [("k".to_string(), Value::Real(2.5)), ("n".to_string(), Value::Integer(3)), ("on".to_string(), Value::Boolean(true))]
        );
        assert!(ssd.components[1].parameters.is_empty());
        let c = &ssd.connections[0];
        assert_eq!((c.start_element.as_str(), c.start_connector.as_str(), c.end_element.as_str(), c.end_connector.as_str()), ("m", "y", "c", "u"));
        assert_eq!((ssd.start_time, ssd.stop_time, ssd.base_step_size), (Some(0.5), Some(2.0), None));
    }

    #[test]
    fn reads_a_parameter_set_from_an_ssv_file_of_the_archive() {
        let dir = std::env::temp_dir().join(format!("rotorfmu-ssd-test-{}", std::process::id()));
        std::fs::create_dir_all(dir.join("resources")).unwrap();
        std::fs::write(
            dir.join("resources/m.ssv"),
            r#"<ssv:ParameterSet xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues" version="1.0" name="p"><ssv:Parameters><ssv:Parameter name="k"><ssv:Real value="-1e-3"/></ssv:Parameter></ssv:Parameters></ssv:ParameterSet>"#,
        )
        .unwrap();
        let text = OTHER_PREFIXES.replace(r#"<a:ParameterBinding prefix="m.">"#, r#"<a:ParameterBinding source="resources/m.ssv"/><a:ParameterBinding prefix="m.">"#);
        let ssd = parse(&text, &dir).unwrap();
        std::fs::remove_dir_all(&dir).unwrap();
        assert_eq!(ssd.components[0].parameters[0], ("k".to_string(), Value::Real(-1e-3)));
        assert_eq!(ssd.components[0].parameters.len(), 4);
    }

    #[test]
    fn refuses_what_the_master_cannot_run() {
        let cases = [
            (OTHER_PREFIXES.replace(r#"startElement="m" "#, ""), "system-level connectors are not supported"),
            (
                OTHER_PREFIXES.replace(r#"endConnector="u"/>"#, r#"endConnector="u"><a:LinearTransformation factor="2"/></a:Connection>"#),
                "LinearTransformation is not supported",
            ),
            (OTHER_PREFIXES.replace(r#"<a:Component name="c" source="resources/c.fmu"/>"#, r#"<a:System name="inner"/>"#), "nested systems"),
            (OTHER_PREFIXES.replace(r#"value="2.5""#, r#"value="fast""#), "Real value \"fast\" is not a number"),
            (OTHER_PREFIXES.replace("</a:System>", ""), "not well-formed"),
        ];
        for (text, expected) in cases {
            let error = parse(&text, Path::new("/nonexistent")).unwrap_err();
            assert!(error.contains(expected), "expected \"{expected}\" in: {error}");
        }
    }
}
