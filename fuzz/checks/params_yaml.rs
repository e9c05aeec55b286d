//! The ROS 2 parameter file of `coplan ros <node> --ros-args --params-file FILE`
//! (`paramsfile::parse` in `crates/cli/src/paramsfile.rs`, included here as the binary has no
//! library), for the planner node in the default namespace: an accepted file gives only
//! non-map values under dotted names of non-empty parts, no more than `MAX_PARAMS`; and the
//! list written back as one flat `/**` entry parses to the same names and values, in order.
//! Shared by the `params_yaml` fuzz target and the CLI's stable replay.

#[path = "../../crates/cli/src/paramsfile.rs"]
#[allow(dead_code)]
mod paramsfile;

/// Runs one input; panics only on a broken invariant.
pub fn run(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let names = paramsfile::entry_names(None, "planner");
    let Ok(params) = paramsfile::parse(text, "fuzz.yaml", &names) else {
        return;
    };
    assert!(params.len() <= paramsfile::MAX_PARAMS);
    for p in &params {
        assert!(!p.value.is_mapping(), "{} is a map", p.name);
        assert!(
            p.name.split('.').all(|s| !s.is_empty()),
            "name {:?}",
            p.name
        );
    }
    // Written back flat. A name given twice (two entries, or `a.b` beside `a: {b}`) keeps its
    // first place and its last value, as a YAML map does.
    let mut flat = serde_yaml::Mapping::new();
    for p in &params {
        flat.insert(serde_yaml::Value::String(p.name.clone()), p.value.clone());
    }
    let expected: Vec<(String, String)> = flat
        .iter()
        .map(|(k, v)| (k.as_str().unwrap_or_default().to_string(), format!("{v:?}")))
        .collect();
    let mut params_map = serde_yaml::Mapping::new();
    params_map.insert("ros__parameters".into(), serde_yaml::Value::Mapping(flat));
    let mut doc = serde_yaml::Mapping::new();
    doc.insert("/**".into(), serde_yaml::Value::Mapping(params_map));
    let written = serde_yaml::to_string(&doc).expect("parameters write as YAML");
    let again = paramsfile::parse(&written, "again.yaml", &names)
        .unwrap_or_else(|e| panic!("the written-back file is refused: {e}\n{written}"));
    let got: Vec<(String, String)> = again
        .iter()
        .map(|p| (p.name.clone(), format!("{:?}", p.value)))
        .collect();
    assert_eq!(
        got, expected,
        "the parameters changed through YAML:\n{written}"
    );
}
