"""Writes the schema corpus: malformed copies of tests/data/drive_fmu/modelDescription.xml, each
breaking one rule of the FMI 2.0 XSD, and cases.tsv (file, what is broken, a fragment of the
xml.schema finding `rotorfmu verify` must report); and unusual copies the XSD accepts
(valid-*.xml, valid.tsv), which verify's xml.schema must pass. rotorfmu/tests/verify.rs checks verify's
findings, tests/test_schema_corpus.py that fmpy (and the XSD through lxml) rejects each.

    .venv/bin/python tests/data/schema_corpus/make_corpus.py
"""

from pathlib import Path

HERE = Path(__file__).resolve().parent
BASE = (HERE.parent / "drive_fmu" / "modelDescription.xml").read_text()

SV_U = '<ScalarVariable name="u" valueReference="1" causality="input" variability="continuous" description="the driven input">'
REAL_U = '<Real unit="m" min="-1" max="1" start="0"/>'
REAL_X = '<Real unit="m" displayUnit="mm"/>'
DE = '<DefaultExperiment startTime="0" stopTime="1" stepSize="0.01"/>'
OUTPUTS = """<Outputs>
      <Unknown index="3" dependencies=""/>
    </Outputs>"""
INITIAL_UNKNOWNS = """<InitialUnknowns>
      <Unknown index="3" dependencies=""/>
    </InitialUnknowns>"""
UNITS_START = "<UnitDefinitions>"
UNIT_M = """<Unit name="m">
      <BaseUnit m="1"/>
      <DisplayUnit name="mm" factor="1000"/>
    </Unit>"""
TYPES_START = "<TypeDefinitions>"
MODE_TYPE = """<Enumeration>
        <Item name="off" value="0"/>
        <Item name="on" value="1" description="integrating"/>
      </Enumeration>"""
LOG = """<LogCategories>
    <Category name="logStatusError" description="refused calls"/>
  </LogCategories>"""
VENDOR = """<VendorAnnotations>
    <Tool name="rotorfmu-tests">
      <Corpus base="true"/>
    </Tool>
  </VendorAnnotations>"""


def block(start, end):
    """The text from start to the matching end (inclusive) in BASE."""
    i = BASE.index(start)
    return BASE[i:BASE.index(end, i) + len(end)]


UNITS = block("<UnitDefinitions>", "</UnitDefinitions>")
TYPES = block("<TypeDefinitions>", "</TypeDefinitions>")
VARIABLES = block("<ModelVariables>", "</ModelVariables>")
STRUCTURE = block("<ModelStructure>", "</ModelStructure>")
SOURCE_FILES = block("<SourceFiles>", "</SourceFiles>")
ANNOTATIONS_X = block("<Annotations>", "</Annotations>")

# (file stem, what is broken, [(old, new), ...], fragment of verify's xml.schema finding)
CASES = [
    # Empty containers the schema requires to hold at least one element.
    ("empty-model-variables", "ModelVariables without a ScalarVariable", [(VARIABLES, "<ModelVariables/>")], "ModelVariables (line"),
    ("empty-unit-definitions", "UnitDefinitions without a Unit", [(UNITS, "<UnitDefinitions></UnitDefinitions>")], "incomplete content: missing Unit"),
    ("empty-type-definitions", "TypeDefinitions without a SimpleType", [(TYPES, "<TypeDefinitions/>")], "incomplete content: missing SimpleType"),
    ("empty-log-categories", "LogCategories without a Category", [(LOG, "<LogCategories/>")], "incomplete content: missing Category"),
    ("empty-outputs", "Outputs without an Unknown", [(OUTPUTS, "<Outputs/>")], "fmiModelDescription/ModelStructure/Outputs (line"),
    ("empty-initial-unknowns", "InitialUnknowns without an Unknown", [(INITIAL_UNKNOWNS, "<InitialUnknowns></InitialUnknowns>")], "incomplete content: missing Unknown"),
    ("empty-vendor-annotations", "VendorAnnotations without a Tool", [(VENDOR, "<VendorAnnotations/>")], "incomplete content: missing Tool"),
    ("empty-source-files", "SourceFiles without a File", [(SOURCE_FILES, "<SourceFiles/>")], "incomplete content: missing File"),
    ("empty-enumeration-type", "an Enumeration type without an Item", [(MODE_TYPE, "<Enumeration/>")], "incomplete content: missing Item"),
    ("variable-without-type", "a ScalarVariable without a type element", [(f"{SV_U}\n      {REAL_U}\n", f"{SV_U}\n")], "missing Real, Integer, Boolean, String, Enumeration"),
    ("empty-annotations", "Annotations without a Tool", [(ANNOTATIONS_X, "<Annotations/>")], "incomplete content: missing Tool"),
    # Required elements and attributes missing.
    ("no-model-structure", "no ModelStructure", [(STRUCTURE, "")], "incomplete content: missing ModelStructure"),
    ("no-model-variables", "no ModelVariables", [(VARIABLES, "")], "element <ModelStructure> is not expected here; expected: ModelVariables"),
    ("no-model-name", "no modelName", [(' modelName="drive"', "")], "the required attribute 'modelName' is missing"),
    ("no-guid", "no guid", [(' guid="{5d1f0c2a-7b1e-4c55-9a0e-3f1d2c4b6a01}"', "")], "the required attribute 'guid' is missing"),
    ("no-fmi-version", "no fmiVersion", [(' fmiVersion="2.0"', "")], "the required attribute 'fmiVersion' is missing"),
    ("no-model-identifier", "CoSimulation without modelIdentifier", [(' modelIdentifier="drive"', "")], "the required attribute 'modelIdentifier' is missing"),
    ("no-value-reference", "a ScalarVariable without valueReference", [(' name="u" valueReference="1"', ' name="u"')], "the required attribute 'valueReference' is missing"),
    ("no-variable-name", "a ScalarVariable without name", [(' name="u" valueReference="1"', ' valueReference="1"')], "the required attribute 'name' is missing"),
    ("no-unknown-index", "an Unknown without index", [('<Unknown index="3" dependencies=""/>\n    </Outputs>', '<Unknown dependencies=""/>\n    </Outputs>')], "the required attribute 'index' is missing"),
    ("no-unit-name", "a Unit without name", [('<Unit name="m">', "<Unit>")], "the required attribute 'name' is missing"),
    ("no-item-value", "an enumeration Item without value", [('<Item name="off" value="0"/>', '<Item name="off"/>')], "the required attribute 'value' is missing"),
    ("no-category-name", "a log Category without name", [('<Category name="logStatusError" ', "<Category ")], "the required attribute 'name' is missing"),
    ("no-tool-name", "a Tool without name", [('<Tool name="rotorfmu-tests">\n      <Corpus', "<Tool>\n      <Corpus")], "the required attribute 'name' is missing"),
    ("no-enumeration-declared-type", "an Enumeration variable without declaredType",
     [('<Integer min="1" max="9" start="3"/>', '<Enumeration start="1"/>')], "the required attribute 'declaredType' is missing"),
    # Attribute values not of their XSD type.
    ("negative-value-reference", "valueReference=\"-1\"", [('valueReference="1"', 'valueReference="-1"')], "attribute 'valueReference': \"-1\" is not a valid xs:unsignedInt"),
    ("value-reference-too-large", "valueReference beyond 32 bits", [('valueReference="1"', 'valueReference="4294967296"')], "\"4294967296\" is not a valid xs:unsignedInt"),
    ("fractional-event-indicators", "numberOfEventIndicators=\"1.5\"", [('numberOfEventIndicators="0"', 'numberOfEventIndicators="1.5"')], "attribute 'numberOfEventIndicators'"),
    ("yes-as-boolean", "canGetAndSetFMUstate=\"yes\"", [('canGetAndSetFMUstate="true"', 'canGetAndSetFMUstate="yes"')], "\"yes\" is not a valid xs:boolean"),
    ("capitalised-boolean", "a Boolean start=\"True\"", [('<Boolean start="true"/>', '<Boolean start="True"/>')], "\"True\" is not a valid xs:boolean"),
    ("negative-derivative-order", "maxOutputDerivativeOrder=\"-1\"", [('maxOutputDerivativeOrder="0"', 'maxOutputDerivativeOrder="-1"')], "attribute 'maxOutputDerivativeOrder'"),
    ("stop-time-with-unit", "stopTime=\"1s\"", [(DE, DE.replace('stopTime="1"', 'stopTime="1s"'))], "\"1s\" is not a valid xs:double"),
    ("empty-step-size", "stepSize=\"\"", [(DE, DE.replace('stepSize="0.01"', 'stepSize=""'))], "attribute 'stepSize'"),
    ("decimal-comma", "a Real start with a decimal comma", [(REAL_U, REAL_U.replace('start="0"', 'start="0,5"'))], "\"0,5\" is not a valid xs:double"),
    ("lower-case-infinity", "a Real max=\"inf\" (xs:double spells INF)", [(REAL_U, REAL_U.replace('max="1"', 'max="inf"'))], "\"inf\" is not a valid xs:double"),
    ("real-integer-start", "an Integer start=\"3.0\"", [('<Integer min="1" max="9" start="3"/>', '<Integer min="1" max="9" start="3.0"/>')], "\"3.0\" is not a valid xs:int"),
    ("integer-beyond-int", "an Integer max beyond 32 bits", [('<Integer min="1" max="9" start="3"/>', '<Integer min="1" max="2147483648" start="3"/>')], "\"2147483648\" is not a valid xs:int"),
    ("word-index", "an Unknown index=\"three\"", [('<Unknown index="3" dependencies=""/>\n    </Outputs>', '<Unknown index="three" dependencies=""/>\n    </Outputs>')], "\"three\" is not a valid xs:unsignedInt"),
    ("comma-dependencies", "dependencies=\"1,2\" (a list is blank-separated)", [('<Unknown index="3" dependencies=""/>\n    </Outputs>', '<Unknown index="3" dependencies="1,2"/>\n    </Outputs>')], "is not a list of xs:unsignedInt"),
    ("fractional-base-unit-exponent", "BaseUnit m=\"1.0\"", [('<BaseUnit m="1"/>', '<BaseUnit m="1.0"/>')], "\"1.0\" is not a valid xs:int"),
    ("display-unit-factor-text", "DisplayUnit factor=\"x1000\"", [('factor="1000"', 'factor="x1000"')], "\"x1000\" is not a valid xs:double"),
    ("local-date-format", "generationDateAndTime in a local format", [('generationDateAndTime="2026-12-22T12:00:00Z"', 'generationDateAndTime="22.12.2026 12:00"')], "is not a valid xs:dateTime"),
    ("date-without-time", "generationDateAndTime without the time", [('generationDateAndTime="2026-12-22T12:00:00Z"', 'generationDateAndTime="2026-12-22"')], "is not a valid xs:dateTime"),
    ("impossible-date", "generationDateAndTime on 30 February", [('generationDateAndTime="2026-12-22T12:00:00Z"', 'generationDateAndTime="2026-02-30T12:00:00Z"')], "is not a valid xs:dateTime"),
    ("word-item-value", "an Item value=\"on\"", [('<Item name="on" value="1"', '<Item name="on" value="on"')], "\"on\" is not a valid xs:int"),
    ("negative-derivative", "derivative=\"-2\"", [(REAL_X, '<Real unit="m" displayUnit="mm" derivative="-2"/>')], "attribute 'derivative'"),
    # Elements in the wrong order.
    ("default-experiment-after-variables", "DefaultExperiment after ModelVariables",
     [(f"  {DE}\n", ""), ("</ModelVariables>\n", f"</ModelVariables>\n  {DE}\n")], "element <DefaultExperiment> is not expected here; expected: ModelStructure"),
    ("units-after-types", "UnitDefinitions after TypeDefinitions", [(f"  {UNITS}\n", ""), (f"  {TYPES}\n", f"  {TYPES}\n  {UNITS}\n")], "element <UnitDefinitions> is not expected here"),
    ("structure-before-variables", "ModelStructure before ModelVariables", [(f"  {VARIABLES}\n", ""), (f"  {STRUCTURE}\n", f"  {STRUCTURE}\n  {VARIABLES}\n")],
     "element <ModelStructure> is not expected here"),
    ("initial-unknowns-before-outputs", "InitialUnknowns before Outputs", [(f"{OUTPUTS}\n    {INITIAL_UNKNOWNS}", f"{INITIAL_UNKNOWNS}\n    {OUTPUTS}")],
     "element <Outputs> is not expected here"),
    ("annotations-before-type", "a variable's Annotations before its Real", [(f"{REAL_X}\n      {ANNOTATIONS_X}", f"{ANNOTATIONS_X}\n      {REAL_X}")], "element <Annotations> is not expected here; expected: Real"),
    ("display-unit-before-base-unit", "DisplayUnit before BaseUnit",
     [('<BaseUnit m="1"/>\n      <DisplayUnit name="mm" factor="1000"/>', '<DisplayUnit name="mm" factor="1000"/>\n      <BaseUnit m="1"/>')], "element <BaseUnit> is not expected here"),
    ("log-categories-before-types", "LogCategories before TypeDefinitions", [(f"  {LOG}\n", ""), (f"  {TYPES}\n", f"  {LOG}\n  {TYPES}\n")], "element <TypeDefinitions> is not expected here"),
    # Elements too often.
    ("two-type-elements", "a ScalarVariable with a Real and an Integer", [(REAL_U, REAL_U + '\n      <Integer start="0"/>')], "element <Integer> is not expected here"),
    ("two-default-experiments", "two DefaultExperiment elements", [(DE, DE + "\n  " + DE)], "element <DefaultExperiment> is not expected here"),
    ("two-model-structures", "two ModelStructure elements", [(STRUCTURE, STRUCTURE + "\n  " + STRUCTURE)], "element <ModelStructure> is not expected here; expected: (the end of the element)"),
    ("two-base-units", "a Unit with two BaseUnit elements", [('<BaseUnit m="1"/>', '<BaseUnit m="1"/>\n      <BaseUnit s="0"/>')], "element <BaseUnit> is not expected here"),
    ("two-elements-in-tool", "a Tool with two elements (the schema's xs:any holds one)", [('<Corpus base="true"/>', '<Corpus base="true"/>\n      <Corpus base="false"/>')], "<Tool> holds at most one element"),
    # Unknown elements.
    ("unknown-root-child", "an unknown element <Extras> in fmiModelDescription", [(f"  {DE}\n", f"  {DE}\n  <Extras/>\n")], "element <Extras> is not expected here"),
    ("derivative-typo", "<Derivative> (for Derivatives) in ModelStructure", [(OUTPUTS, OUTPUTS + '\n    <Derivative>\n      <Unknown index="3"/>\n    </Derivative>')], "element <Derivative> is not expected here"),
    ("variable-as-variable", "<Variable> instead of <ScalarVariable>", [('<ScalarVariable name="label"', '<Variable name="label"'), ('<String start="drive &amp; co"/>\n    </ScalarVariable>', '<String start="drive &amp; co"/>\n    </Variable>')],
     "element <Variable> is not expected here; expected: ScalarVariable"),
    ("bare-type-in-variables", "a <Real> directly in ModelVariables", [("</ModelVariables>", '  <Real start="0"/>\n  </ModelVariables>')], "element <Real> is not expected here"),
    ("child-of-default-experiment", "an element inside DefaultExperiment (empty content)", [(DE, DE.replace("/>", "><Solver/></DefaultExperiment>"))], "child element <Solver> is not allowed: the content type is empty"),
    ("child-of-real", "an element inside a variable's Real", [(REAL_U, REAL_U.replace("/>", "><Nominal/></Real>"))], "child element <Nominal> is not allowed"),
    ("prefixed-element", "a namespaced element in ModelStructure", [(OUTPUTS, OUTPUTS + '\n    <ext:Hint xmlns:ext="urn:ext"/>')], "element <ext:Hint> is not expected here"),
    # Undeclared attributes.
    ("unknown-variable-attribute", "a ScalarVariable attribute unit=\"m\" (it belongs on Real)", [(SV_U, SV_U.replace('causality="input"', 'causality="input" unit="m"'))], "attribute 'unit' is not allowed"),
    ("attribute-on-wrong-element", "causality on the Real element", [(REAL_U, REAL_U.replace("<Real ", '<Real causality="input" '))], "attribute 'causality' is not allowed"),
    ("misspelt-capability", "canHandleVariableStepSize (for canHandleVariableCommunicationStepSize)", [("canHandleVariableCommunicationStepSize=", "canHandleVariableStepSize=")], "attribute 'canHandleVariableStepSize' is not allowed"),
    ("wrong-case-attribute", "DefaultExperiment stoptime (lower case)", [(DE, DE.replace("stopTime", "stoptime"))], "attribute 'stoptime' is not allowed"),
    ("xml-lang", "xml:lang on the root (not declared by the schema)", [(' fmiVersion="2.0"', ' xml:lang="en" fmiVersion="2.0"')], "attribute 'xml:lang' is not allowed"),
    ("start-on-boolean-type", "a start on a SimpleType's Real", [('<Real unit="1/s" min="0" max="10"/>', '<Real unit="1/s" min="0" max="10" start="1"/>')], "attribute 'start' is not allowed"),
    # Values outside their enumeration.
    ("capitalised-causality", "causality=\"Input\"", [('causality="input"', 'causality="Input"')], "\"Input\" is not one of parameter, calculatedParameter, input"),
    ("misspelt-variability", "variability=\"continous\"", [('causality="input" variability="continuous"', 'causality="input" variability="continous"')], "\"continous\" is not one of constant, fixed"),
    ("unknown-initial", "initial=\"guess\"", [('causality="output" variability="continuous" initial="calculated"', 'causality="output" variability="continuous" initial="guess"')], "\"guess\" is not one of exact, approx, calculated"),
    ("blank-in-enumeration", "initial=\"exact \" (an enumeration is not trimmed)", [('name="gain" valueReference="0" causality="parameter" variability="fixed" initial="exact"', 'name="gain" valueReference="0" causality="parameter" variability="fixed" initial="exact "')], "\"exact \" is not one of"),
    ("unknown-naming-convention", "variableNamingConvention=\"hierarchical\"", [('variableNamingConvention="flat"', 'variableNamingConvention="hierarchical"')], "\"hierarchical\" is not one of flat, structured"),
    ("unknown-dependency-kind", "dependenciesKind=\"linear\"", [('<Unknown index="3" dependencies=""/>\n    </Outputs>', '<Unknown index="3" dependencies="2" dependenciesKind="linear"/>\n    </Outputs>')],
     "is not a list of dependent, constant, fixed, tunable, discrete ('linear')"),
    ("fmi-version-204", "fmiVersion=\"2.0.4\" (the schema fixes \"2.0\")", [('fmiVersion="2.0"', 'fmiVersion="2.0.4"')], "\"2.0.4\" is not the fixed value \"2.0\""),
    # Character content where the schema allows none.
    ("text-in-model-variables", "text inside ModelVariables", [("<ModelVariables>\n", "<ModelVariables>\n    variables:\n")], "character content is not allowed (element-only content)"),
    ("text-in-real", "text inside a variable's Real", [(REAL_U, REAL_U.replace("/>", ">0.5</Real>"))], "character content is not allowed: the content type is empty"),
    ("default-namespace", "a default namespace on the root (the schema's elements are in none)", [('<fmiModelDescription ', '<fmiModelDescription xmlns="http://fmi-standard.org/2.0" ')], "default namespace"),
]

# Unusual but valid by the XSD: verify's xml.schema must pass them as lxml does (the other
# direction of the agreement). (file stem, what is unusual, edits)
VALID = [
    ("base", "the base itself", []),
    ("special-doubles", "INF, -INF and NaN as doubles, an exponent, a leading point", [(REAL_U, '<Real unit="m" min="-INF" max="INF" nominal="1e0" start=".0"/>'), (DE, DE.replace('stopTime="1"', 'stopTime=" 1.0E0 "'))]),
    ("signed-unsigned", "valueReference=\"+1\" and leading zeros", [('valueReference="1"', 'valueReference="+001"')]),
    ("schema-location", "xsi:noNamespaceSchemaLocation on the root", [(' fmiVersion="2.0"', ' xsi:noNamespaceSchemaLocation="http://fmi-standard.org/downloads/fmi2ModelDescription.xsd" fmiVersion="2.0"')]),
    ("co-simulation-then-model-exchange", "CoSimulation before ModelExchange (the XSD's sequence repeats twice)",
     [("  <UnitDefinitions>", '  <ModelExchange modelIdentifier="drive"/>\n  <UnitDefinitions>')]),
    ("boolean-type-any-content", "a Boolean SimpleType with content (xs:anyType)",
     [("</TypeDefinitions>", '  <SimpleType name="Switch">\n      <Boolean><Anything/>text</Boolean>\n    </SimpleType>\n  </TypeDefinitions>')]),
    ("comments-and-blanks", "comments, a processing instruction and blank lines between elements", [("<ModelVariables>\n", "<ModelVariables>\n    <!-- variables -->\n\n    <?tool hint?>\n")]),
    ("dependency-lists", "dependencies and dependenciesKind lists with extra blanks",
     [('<Unknown index="3" dependencies=""/>\n    </Outputs>', '<Unknown index="3" dependencies="  2 " dependenciesKind=" dependent  "/>\n    </Outputs>')]),
    ("date-with-offset", "a generationDateAndTime with fractional seconds and an offset", [('generationDateAndTime="2026-12-22T12:00:00Z"', 'generationDateAndTime="2026-12-22T12:00:00.250+01:00"')]),
    ("boolean-digits", "booleans as 1 and 0", [('canGetAndSetFMUstate="true"', 'canGetAndSetFMUstate="1"'), ('<Boolean start="true"/>', '<Boolean start="1"/>')]),
]


def apply(edits):
    text = BASE
    for old, new in edits:
        assert text.count(old) == 1, f"{old!r} occurs {text.count(old)} times"
        text = text.replace(old, new)
    assert text != BASE or not edits
    return text


def main():
    for old in HERE.glob("*.xml"):
        old.unlink()
    rows = ["# file\twhat is broken\tfragment of verify's xml.schema finding"]
    for n, (stem, what, edits, expect) in enumerate(CASES, 1):
        name = f"{n:02d}-{stem}.xml"
        (HERE / name).write_text(apply(edits))
        rows.append(f"{name}\t{what}\t{expect}")
    (HERE / "cases.tsv").write_text("\n".join(rows) + "\n")
    rows = ["# file\twhat is unusual (and valid)"]
    for n, (stem, what, edits) in enumerate(VALID, 1):
        name = f"valid-{n:02d}-{stem}.xml"
        (HERE / name).write_text(apply(edits) if edits else BASE)
        rows.append(f"{name}\t{what}")
    (HERE / "valid.tsv").write_text("\n".join(rows) + "\n")
    print(f"{len(CASES)} malformed and {len(VALID)} valid cases written to {HERE}")


if __name__ == "__main__":
    main()
