//! The three reports of a run: a summary for people, JUnit XML for CI, JSON for scripts.

use serde_json::{json, Value};

use super::{Finding, Outcome, RULES};

#[derive(PartialEq)]
enum Status {
    Pass,
    Fail,
    Skip(String),
}

fn status(o: &Outcome, rule: &str) -> Status {
    if o.findings.iter().any(|f| f.rule == rule) {
        Status::Fail
    } else if let Some((_, why)) = o.skipped.iter().find(|(r, _)| r == rule) {
        Status::Skip(why.clone())
    } else {
        Status::Pass
    }
}

fn findings_of<'a>(o: &'a Outcome, rule: &'a str) -> impl Iterator<Item = &'a Finding> + 'a {
    o.findings.iter().filter(move |f| f.rule == rule)
}

/// Rules a finding names that are not in RULES (none expected; kept so nothing is lost).
fn unlisted(o: &Outcome) -> Vec<&Finding> {
    o.findings.iter().filter(|f| !RULES.iter().any(|(r, _)| *r == f.rule)).collect()
}

pub fn summary(o: &Outcome) -> String {
    let mut s = format!("rotorfmu verify {}\n", o.fmu.display());
    let info = |k: &str| o.info.get(k).map(|v| v.to_string().trim_matches('"').to_string());
    if let (Some(id), Some(guid)) = (info("model_identifier"), info("guid")) {
        s.push_str(&format!("  model {id} ({}), GUID {guid}, {} variables", info("model_name").unwrap_or_default(), info("variables").unwrap_or_default()));
        if let Some(g) = info("glibc_newest") {
            s.push_str(&format!(", needs {g}"));
        }
        s.push('\n');
    }
    if let Some(sim) = o.info.get("probe.simulate") {
        s.push_str(&format!("  standard run: {} steps to t = {} in {:.3} s\n", sim["steps"], sim["final_time"], sim["simulation_seconds"].as_f64().unwrap_or(0.0)));
    }
    if let Some(r) = o.info.get("reference") {
        s.push_str(&format!(
            "  reference {}: {} signals, worst '{}' ({:.1} % outside the band, max deviation {:.3e} at t = {})\n",
            r["model"].as_str().unwrap_or(""),
            r["signals"],
            r["worst_signal"].as_str().unwrap_or(""),
            100.0 * r["outlier_fraction"].as_f64().unwrap_or(0.0),
            r["max_deviation"].as_f64().unwrap_or(0.0),
            r["max_deviation_time"]
        ));
    }
    let (mut pass, mut fail, mut skip) = (0, 0, 0);
    for (rule, _) in RULES {
        match status(o, rule) {
            Status::Pass => {
                pass += 1;
                s.push_str(&format!("  PASS {rule}\n"));
            }
            Status::Skip(why) => {
                skip += 1;
                s.push_str(&format!("  SKIP {rule} ({why})\n"));
            }
            Status::Fail => {
                fail += 1;
                for f in findings_of(o, rule) {
                    s.push_str(&format!("  FAIL {rule}: {}: {}\n", f.location, f.message));
                }
            }
        }
    }
    for f in unlisted(o) {
        fail += 1;
        s.push_str(&format!("  FAIL {}: {}: {}\n", f.rule, f.location, f.message));
    }
    s.push_str(&format!(
        "{}: {pass} rules passed, {fail} failed ({} findings), {skip} skipped, {:.2} s\n",
        if o.passed() { "PASS" } else { "FAIL" },
        o.findings.len(),
        o.total_seconds
    ));
    s
}

fn xml_escape(s: &str) -> String {
    s.chars()
        .map(|c| match c {
            '&' => "&amp;".into(),
            '<' => "&lt;".into(),
            '>' => "&gt;".into(),
            '"' => "&quot;".into(),
            '\'' => "&apos;".into(),
            c if (c as u32) < 0x20 && c != '\n' && c != '\t' => " ".into(),
            c => c.to_string(),
        })
        .collect()
}

pub fn junit(o: &Outcome) -> String {
    let suite = o.fmu.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
    let mut cases = String::new();
    let (mut failures, mut skipped) = (0, 0);
    for (rule, title) in RULES {
        let secs = o.seconds.iter().find(|(r, _)| r == rule).map_or(0.0, |(_, s)| *s);
        let group = rule.split('.').next().unwrap_or("");
        cases.push_str(&format!("    <testcase classname=\"verify.{suite}.{group}\" name=\"{rule}\" time=\"{secs:.3}\">\n"));
        match status(o, rule) {
            Status::Pass => {}
            Status::Skip(why) => {
                skipped += 1;
                cases.push_str(&format!("      <skipped message=\"{}\"/>\n", xml_escape(&why)));
            }
            Status::Fail => {
                failures += 1;
                let all: Vec<String> = findings_of(o, rule).map(|f| format!("{}: {}", f.location, f.message)).collect();
                cases.push_str(&format!("      <failure message=\"{}\" type=\"{rule}\">{}\n{}</failure>\n", xml_escape(&all[0]), xml_escape(title), xml_escape(&all.join("\n"))));
            }
        }
        cases.push_str("    </testcase>\n");
    }
    for f in unlisted(o) {
        failures += 1;
        cases.push_str(&format!(
            "    <testcase classname=\"verify.{suite}\" name=\"{}\"><failure message=\"{}\"/></testcase>\n",
            xml_escape(&f.rule),
            xml_escape(&format!("{}: {}", f.location, f.message))
        ));
    }
    let tests = RULES.len() + unlisted(o).len();
    format!(
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<testsuites name=\"rotorfmu verify\" tests=\"{tests}\" failures=\"{failures}\" skipped=\"{skipped}\" time=\"{:.3}\">\n  <testsuite name=\"{}\" tests=\"{tests}\" failures=\"{failures}\" errors=\"0\" skipped=\"{skipped}\" time=\"{:.3}\">\n{cases}  </testsuite>\n</testsuites>\n",
        o.total_seconds,
        xml_escape(&o.fmu.display().to_string()),
        o.total_seconds
    )
}

pub fn json(o: &Outcome) -> String {
    let rules: Vec<Value> = RULES
        .iter()
        .map(|(rule, title)| {
            let (st, why) = match status(o, rule) {
                Status::Pass => ("pass", None),
                Status::Fail => ("fail", None),
                Status::Skip(w) => ("skip", Some(w)),
            };
            let findings: Vec<Value> = findings_of(o, rule).map(|f| json!({"location": f.location, "message": f.message})).collect();
            json!({"id": rule, "title": title, "status": st, "skip_reason": why, "findings": findings})
        })
        .collect();
    let findings: Vec<Value> = o.findings.iter().map(|f| json!({"rule": f.rule, "location": f.location, "message": f.message})).collect();
    let v = json!({"fmu": o.fmu.display().to_string(), "passed": o.passed(), "seconds": o.total_seconds, "rules": rules, "findings": findings, "info": o.info});
    serde_json::to_string_pretty(&v).unwrap_or_default() + "\n"
}
